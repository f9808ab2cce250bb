// Exact shapes (Piegl & Tiller ch. 7-8): each is sampled densely with evaluate_point and
// must satisfy its implicit equation to 1e-12, with outward unit normals.
#include <cmath>
#include <functional>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "golden/evaluate.h"
#include "testing.h"
#include "golden/shapes.h"

namespace rbsim {
namespace {

using test::for_grid;
using test::geometry_error_of;

constexpr double kTol = 1e-12;
constexpr int kGrid = 40;
const double kHalfSqrt2 = std::sqrt(0.5);
constexpr double kPi = 3.14159265358979323846;

// Signed distance along the unit axis and distance from the axis line.
struct AxisCoords {
  double height;
  double radial;
};
AxisCoords axis_coords(Vec3 p, Vec3 base, Vec3 unit_axis) {
  const double h = glm::dot(p - base, unit_axis);
  return {h, glm::length(p - base - h * unit_axis)};
}

// A curve as a patch (order 2 along v with the curve repeated) so evaluate_point applies.
RationalPatch curve_as_patch(const RationalCurve& c) {
  RationalPatch p;
  p.order_u = c.order;
  p.order_v = 2;
  p.count_u = static_cast<int>(c.points.size());
  p.count_v = 2;
  p.knots_u = c.knots;
  p.knots_v = bezier_knots(2);
  for (const HPoint& q : c.points) {
    p.points.push_back(q);
    p.points.push_back(q);
  }
  validate(p);
  return p;
}

TEST(Shapes, CircleLayout) {
  const RationalCurve c = make_circle(Vec3(1, 2, 3), Vec3(0, 0, 5), 2.0);
  EXPECT_EQ(c.order, 3);
  EXPECT_EQ(c.knots, (std::vector<double>{0, 0, 0, .25, .25, .5, .5, .75, .75, 1, 1, 1}));
  ASSERT_EQ(c.points.size(), 9u);
  // Counter-clockwise about +z from +x; corners of the square carry weight √2/2.
  const Vec3 expected[9] = {{3, 2, 3}, {3, 4, 3}, {1, 4, 3}, {-1, 4, 3}, {-1, 2, 3},
                            {-1, 0, 3}, {1, 0, 3}, {3, 0, 3}, {3, 2, 3}};
  for (int k = 0; k < 9; ++k) {
    const double w = k % 2 ? kHalfSqrt2 : 1.0;
    EXPECT_EQ(c.points[k].w, w) << k;
    EXPECT_NEAR(glm::distance(Vec3(c.points[k]) / c.points[k].w, expected[k]), 0.0, 1e-15) << k;
  }
}

TEST(Shapes, CircleOnArbitraryAxis) {
  const Vec3 center(0.5, -1, 2), axis = glm::normalize(Vec3(1, -2, 0.5));
  const RationalPatch p = curve_as_patch(make_circle(center, Vec3(2, -4, 1), 1.5));
  for_grid(p, 200, [&](double u, double v) {
    const Vec3 q = evaluate_point(p, u, v);
    EXPECT_NEAR(glm::length(q - center), 1.5, kTol);
    EXPECT_NEAR(glm::dot(q - center, axis), 0.0, kTol);
  });
}

TEST(Shapes, SphereNet) {
  const RationalPatch s = make_sphere(Vec3(0), 1.0).at(0);
  EXPECT_EQ(s.count_u, 9);
  EXPECT_EQ(s.count_v, 5);
  EXPECT_EQ(s.order_u, 3);
  EXPECT_EQ(s.order_v, 3);
  EXPECT_EQ(s.knots_v, (std::vector<double>{0, 0, 0, .5, .5, 1, 1, 1}));
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(s.cartesian(i, 0), Vec3(0, 0, -1)) << i;  // collapsed south pole row
    EXPECT_EQ(s.cartesian(i, 4), Vec3(0, 0, 1)) << i;   // collapsed north pole row
    for (int j = 0; j < 5; ++j) {
      // A8.1: weight = profile weight x arc weight.
      const double wu = i % 2 ? kHalfSqrt2 : 1.0, wv = j % 2 ? kHalfSqrt2 : 1.0;
      EXPECT_DOUBLE_EQ(s.at(i, j).w, wu * wv);
    }
  }
}

TEST(Shapes, SphereImplicitAndOutward) {
  const Vec3 c(1, -2, 0.5);
  const double r = 2.5;
  const RationalPatch s = make_sphere(c, r).at(0);
  for_grid(s, kGrid, [&](double u, double v) {
    const SurfacePoint sp = evaluate(s, u, v);
    EXPECT_NEAR(glm::length(sp.position - c), r, kTol) << u << "," << v;
    EXPECT_NEAR(glm::length(sp.normal), 1.0, 1e-9);
    EXPECT_GT(glm::dot(sp.normal, (sp.position - c) / r), 0.999) << u << "," << v;
  });
}

TEST(Shapes, SpherePoleNormals) {
  const RationalPatch s = make_sphere(Vec3(0), 1.0).at(0);
  for (double u : {0.0, 0.1, 0.375, 0.8, 1.0}) {
    const SurfacePoint south = evaluate(s, u, 0.0), north = evaluate(s, u, 1.0);
    EXPECT_NEAR(glm::distance(south.position, Vec3(0, 0, -1)), 0.0, kTol);
    EXPECT_NEAR(glm::distance(north.position, Vec3(0, 0, 1)), 0.0, kTol);
    ASSERT_TRUE(std::isfinite(south.normal.x + south.normal.y + south.normal.z));
    ASSERT_TRUE(std::isfinite(north.normal.x + north.normal.y + north.normal.z));
    EXPECT_NEAR(glm::distance(south.normal, Vec3(0, 0, -1)), 0.0, 1e-6) << u;
    EXPECT_NEAR(glm::distance(north.normal, Vec3(0, 0, 1)), 0.0, 1e-6) << u;
  }
}

TEST(Shapes, CylinderImplicit) {
  const Vec3 base(0.5, 1, -1), axis(1, 1, 2);
  const Vec3 a = glm::normalize(axis);
  const double r = 0.75, h = 3.0;
  const RationalPatch p = make_cylinder(base, axis, r, h).at(0);
  EXPECT_EQ(p.order_v, 2);
  EXPECT_EQ(p.count_u, 9);
  for_grid(p, kGrid, [&](double u, double v) {
    const SurfacePoint sp = evaluate(p, u, v);
    const AxisCoords ac = axis_coords(sp.position, base, a);
    EXPECT_NEAR(ac.radial, r, kTol);
    EXPECT_NEAR(ac.height, h * (v - p.v_min()) / (p.v_max() - p.v_min()), kTol);
    const Vec3 outward = (sp.position - base - ac.height * a) / r;
    EXPECT_GT(glm::dot(sp.normal, outward), 0.999);
  });
}

TEST(Shapes, ConeImplicitAndApex) {
  const Vec3 base(0, 0, 1), axis(0, 1, 0);
  const double r = 2.0, h = 4.0;
  const RationalPatch p = make_cone(base, axis, r, h).at(0);
  for (int i = 0; i < p.count_u; ++i)
    EXPECT_NEAR(glm::distance(p.cartesian(i, 1), Vec3(0, 4, 1)), 0.0, 1e-15);  // apex row
  for_grid(p, kGrid, [&](double u, double v) {
    const SurfacePoint sp = evaluate(p, u, v);
    const AxisCoords ac = axis_coords(sp.position, base, axis);
    EXPECT_GE(ac.height, -kTol);
    EXPECT_LE(ac.height, h + kTol);
    EXPECT_NEAR(ac.radial, r * (1.0 - ac.height / h), kTol);  // linear radius
    if (v < 1.0) {
      // Outward: the normal of a cone makes the half-angle with the radial direction.
      const Vec3 radial = glm::normalize(sp.position - base - ac.height * axis);
      const Vec3 n_true = glm::normalize(h * radial + r * axis);
      EXPECT_GT(glm::dot(sp.normal, n_true), 0.999);
    }
  });
}

TEST(Shapes, TorusImplicit) {
  const Vec3 c(1, 2, 3), axis(-1, 0.5, 2);
  const Vec3 a = glm::normalize(axis);
  const double R = 2.0, r = 0.5;
  const RationalPatch p = make_torus(c, axis, R, r).at(0);
  EXPECT_EQ(p.count_u, 9);
  EXPECT_EQ(p.count_v, 9);
  for_grid(p, kGrid, [&](double u, double v) {
    const SurfacePoint sp = evaluate(p, u, v);
    const AxisCoords ac = axis_coords(sp.position, c, a);
    // (sqrt(x² + y²) - R)² + z² = r² in the torus frame.
    EXPECT_NEAR(std::hypot(ac.radial - R, ac.height), r, kTol);
    const Vec3 ring = c + R * glm::normalize(sp.position - c - ac.height * a);
    EXPECT_GT(glm::dot(sp.normal, (sp.position - ring) / r), 0.999);
  });
}

TEST(Shapes, PartialRevolution) {
  // Pieces of a unit sphere: A8.1 splits the angle into 1-4 equal arcs, e.g. 120° into
  // 2 arcs of 60° whose middle points have weight cos 30°.
  const double s = kHalfSqrt2;
  const RationalCurve semicircle{3,
                                 {0, 0, 0, .5, .5, 1, 1, 1},
                                 {HPoint(0, 0, -1, 1), HPoint(s, 0, -s, s), HPoint(1, 0, 0, 1),
                                  HPoint(s, 0, s, s), HPoint(0, 0, 1, 1)}};
  for (double degrees : {45.0, 120.0, 200.0, 300.0}) {
    const RationalPatch p = make_revolution(semicircle, Vec3(0), Vec3(0, 0, 1), degrees).at(0);
    const int arcs = degrees <= 90 ? 1 : degrees <= 180 ? 2 : degrees <= 270 ? 3 : 4;
    EXPECT_EQ(p.count_u, 2 * arcs + 1) << degrees;
    EXPECT_NEAR(p.at(1, 0).w, std::cos(degrees / arcs / 2 * kPi / 180), 1e-15);
    for_grid(p, kGrid, [&](double u, double v) {
      EXPECT_NEAR(glm::length(evaluate_point(p, u, v)), 1.0, kTol);
    });
    // The far edge u = 1 is the profile rotated by `degrees`.
    const Vec3 end = evaluate_point(p, 1.0, 0.5);
    const double t = degrees * kPi / 180;
    EXPECT_NEAR(glm::distance(end, Vec3(std::cos(t), std::sin(t), 0)), 0.0, kTol) << degrees;
  }
}

TEST(Shapes, RevolvedSegmentIsCylinder) {
  const Vec3 base(0, 0, -1);
  const RationalCurve line{2, {0, 0, 1, 1}, {HPoint(1.5, 0, -1, 1), HPoint(1.5, 0, 1, 1)}};
  const RationalPatch revolved = make_revolution(line, base, Vec3(0, 0, 1)).at(0);
  const RationalPatch cylinder = make_cylinder(base, Vec3(0, 0, 1), 1.5, 2.0).at(0);
  ASSERT_EQ(revolved.points.size(), cylinder.points.size());
  EXPECT_EQ(revolved.knots_u, cylinder.knots_u);
  EXPECT_EQ(revolved.knots_v, cylinder.knots_v);
  for (std::size_t x = 0; x < revolved.points.size(); ++x)
    EXPECT_EQ(revolved.points[x], cylinder.points[x]) << x;
  // A segment in another half-plane and with a non-unit weight gives the same surface.
  const RationalCurve slanted{2, {0, 0, 1, 1}, {HPoint(0, -3, -2, 2), HPoint(0, -1.5, 1, 1)}};
  const RationalPatch other = make_revolution(slanted, Vec3(0, 0, 7), Vec3(0, 0, -2)).at(0);
  for_grid(other, kGrid, [&](double u, double v) {
    const AxisCoords ac = axis_coords(evaluate_point(other, u, v), base, Vec3(0, 0, 1));
    EXPECT_NEAR(ac.radial, 1.5, kTol);
    EXPECT_GE(ac.height, -kTol);
    EXPECT_LE(ac.height, 2.0 + kTol);
  });
}

TEST(Shapes, Bilinear) {
  const Vec3 p00(0, 0, 0), p10(2, 0, 1), p01(0, 3, 0), p11(2, 3, 5);
  const RationalPatch p = make_bilinear(p00, p10, p01, p11).at(0);
  EXPECT_TRUE(p.is_bezier());
  EXPECT_TRUE(p.is_polynomial());
  EXPECT_EQ(evaluate_point(p, 0, 0), p00);
  EXPECT_EQ(evaluate_point(p, 1, 0), p10);
  EXPECT_EQ(evaluate_point(p, 0, 1), p01);
  EXPECT_EQ(evaluate_point(p, 1, 1), p11);
  EXPECT_NEAR(glm::distance(evaluate_point(p, 0.5, 0.5), (p00 + p10 + p01 + p11) / 4.0), 0, kTol);
  EXPECT_NEAR(glm::distance(evaluate_point(p, 0.25, 0.0), p00 + 0.25 * (p10 - p00)), 0, kTol);
}

TEST(Shapes, TransformIsExact) {
  RationalPatch s = make_sphere(Vec3(0), 1.0).at(0);
  const RationalPatch original = s;
  glm::dmat4 m = glm::translate(glm::dmat4(1.0), Vec3(3, -1, 2));
  m = glm::rotate(m, 0.7, Vec3(1, 1, 0));
  m = glm::scale(m, Vec3(2.0));
  transform_patch(s, m);
  for (std::size_t x = 0; x < s.points.size(); ++x) EXPECT_EQ(s.points[x].w, original.points[x].w);
  for_grid(s, kGrid, [&](double u, double v) {
    const Vec3 q = evaluate_point(s, u, v);
    EXPECT_NEAR(glm::length(q - Vec3(3, -1, 2)), 2.0, 1e-12 * 4);
    const Vec3 mapped = Vec3(m * glm::dvec4(evaluate_point(original, u, v), 1.0));
    EXPECT_NEAR(glm::distance(q, mapped), 0.0, 1e-12 * 4);
  });
}

TEST(Shapes, TransformRejectsNegativeWeightAndKeepsPatch) {
  RationalPatch s = make_sphere(Vec3(0), 1.0).at(0);
  const RationalPatch original = s;
  glm::dmat4 flip_w(1.0);
  flip_w[3][3] = -1.0;  // projective: w' = -w
  EXPECT_NE(geometry_error_of([&] { transform_patch(s, flip_w); }).find("weight"),
            std::string::npos);
  EXPECT_EQ(s.points, original.points);
}

TEST(Shapes, BuilderErrors) {
  EXPECT_NE(geometry_error_of([] { make_sphere(Vec3(0), 0.0); }).find("sphere radius 0"),
            std::string::npos);
  EXPECT_NE(geometry_error_of([] { make_cylinder(Vec3(0), Vec3(0), 1, 1); }).find("axis"),
            std::string::npos);
  EXPECT_NE(geometry_error_of([] { make_cone(Vec3(0), Vec3(0, 0, 1), 1, -2); })
                .find("cone height -2"),
            std::string::npos);
  EXPECT_NE(geometry_error_of([] { make_torus(Vec3(0), Vec3(0, 0, 1), 2, std::nan("")); })
                .find("torus minor radius"),
            std::string::npos);
  const RationalCurve line{2, {0, 0, 1, 1}, {HPoint(1, 0, 0, 1), HPoint(1, 0, 1, 1)}};
  EXPECT_NE(geometry_error_of([&] { make_revolution(line, Vec3(0), Vec3(0, 0, 1), 400); })
                .find("revolution angle 400 degrees, expected in (0, 360]"),
            std::string::npos);
  EXPECT_NE(geometry_error_of([&] { make_revolution(line, Vec3(0), Vec3(0, 0, 1), 0); })
                .find("revolution angle 0"),
            std::string::npos);
  const RationalCurve short_knots{2, {0, 0, 1}, line.points};
  EXPECT_NE(geometry_error_of([&] { make_revolution(short_knots, Vec3(0), Vec3(0, 0, 1)); })
                .find("profile: 3 knots for 2 points of order 2, expected 4"),
            std::string::npos);
}

}  // namespace
}  // namespace rbsim
