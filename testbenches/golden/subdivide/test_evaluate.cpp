// Evaluation (evaluate.h) against analytic surfaces: bilinear, Bernstein, the exact
// rational circle, central differences, and normals at collapsed control rows.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "golden/evaluate.h"
#include "golden/patch.h"
#include "random_patch.h"
#include "golden/shapes.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

using testing::KnotKind;
using testing::random_patch;

void expect_near(const Vec3& a, const Vec3& b, double tol, const char* what) {
  EXPECT_LE(glm::length(a - b), tol) << what << ": (" << a.x << ", " << a.y << ", " << a.z
                                     << ") vs (" << b.x << ", " << b.y << ", " << b.z << ")";
}

// Polynomial patch (weights 1) from Cartesian rows.
RationalPatch polynomial(int k, int l, std::vector<double> ku, std::vector<double> kv,
                         const std::vector<std::vector<Vec3>>& rows) {
  std::vector<std::vector<glm::dvec4>> xyzw;
  for (const auto& row : rows) {
    xyzw.emplace_back();
    for (const Vec3& p : row) xyzw.back().emplace_back(p, 1.0);
  }
  return make_patch(k, l, std::move(ku), std::move(kv), xyzw);
}

double bernstein(int n, int i, double t) {
  if (i < 0 || i > n) return 0.0;
  double c = 1.0;
  for (int a = 1; a <= i; ++a) c = c * (n - i + a) / a;
  return c * std::pow(t, i) * std::pow(1.0 - t, n - i);
}

double bernstein_derivative(int n, int i, double t) {
  return n * (bernstein(n - 1, i - 1, t) - bernstein(n - 1, i, t));
}

TEST(FindSpan, ClampedRepeatedAndEnds) {
  const std::vector<double> knots{0, 0, 0, 1, 2, 2, 3, 3, 3};  // order 3, count 6
  EXPECT_EQ(find_span(knots, 3, 6, 0.0), 2);
  EXPECT_EQ(find_span(knots, 3, 6, 0.5), 2);
  EXPECT_EQ(find_span(knots, 3, 6, 1.0), 3);
  EXPECT_EQ(find_span(knots, 3, 6, 1.999), 3);
  EXPECT_EQ(find_span(knots, 3, 6, 2.0), 5);  // knot of multiplicity 2: span 4 is empty
  EXPECT_EQ(find_span(knots, 3, 6, 3.0), 5);  // domain end: last non-empty span
  EXPECT_EQ(find_span(knots, 3, 6, -7.0), 2);  // clamped to the domain
  EXPECT_EQ(find_span(knots, 3, 6, 9.0), 5);
}

TEST(FindSpan, SkipsEmptySpanAtDomainEnd) {
  // Order 2, count 3: domain [knots[1], knots[3]] = [0, 1]; span 2 = [1, 1) is empty.
  const std::vector<double> knots{0, 0, 1, 1, 2};
  EXPECT_EQ(find_span(knots, 2, 3, 1.0), 1);
  EXPECT_EQ(find_span(knots, 2, 3, 0.25), 1);
}

TEST(Evaluate, BilinearMatchesInterpolationOnShiftedDomain) {
  const Vec3 p00(0.1, -0.3, 0.2), p01(1.2, 0.1, -0.4), p10(-0.2, 1.1, 0.5), p11(0.9, 1.3, 0.8);
  const RationalPatch patch =
      polynomial(2, 2, {2, 2, 5, 5}, {-1, -1, 1, 1}, {{p00, p01}, {p10, p11}});
  for (double a : {0.0, 0.25, 0.6, 1.0}) {
    for (double b : {0.0, 0.4, 0.75, 1.0}) {
      const double u = 2 + 3 * a, v = -1 + 2 * b;
      const Vec3 q = (1 - a) * (1 - b) * p00 + (1 - a) * b * p01 + a * (1 - b) * p10 + a * b * p11;
      const Vec3 qu = ((1 - b) * (p10 - p00) + b * (p11 - p01)) / 3.0;
      const Vec3 qv = ((1 - a) * (p01 - p00) + a * (p11 - p10)) / 2.0;
      const SurfacePoint s = evaluate(patch, u, v);
      expect_near(s.position, q, 1e-15, "position");
      expect_near(evaluate_point(patch, u, v), q, 1e-15, "evaluate_point");
      expect_near(s.du, qu, 1e-15, "du");
      expect_near(s.dv, qv, 1e-15, "dv");
      expect_near(s.normal, glm::normalize(glm::cross(qu, qv)), 1e-14, "normal");
    }
  }
}

TEST(Evaluate, ClampsParametersToTheDomain) {
  std::mt19937_64 rng(7);
  const RationalPatch patch = random_patch(rng, 3, 4, KnotKind::unclamped, 2, 1);
  expect_near(evaluate_point(patch, patch.u_min() - 5, patch.v_max() + 3),
              evaluate_point(patch, patch.u_min(), patch.v_max()), 0.0, "clamped corner");
}

TEST(Evaluate, PolynomialBezierMatchesBernstein) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coord(-1, 1);
  std::vector<std::vector<Vec3>> rows(4, std::vector<Vec3>(3));
  for (auto& row : rows)
    for (Vec3& p : row) p = Vec3(coord(rng), coord(rng), coord(rng));
  const RationalPatch patch = polynomial(4, 3, bezier_knots(4), bezier_knots(3), rows);
  for (double u : {0.0, 0.13, 0.5, 0.77, 1.0}) {
    for (double v : {0.0, 0.31, 0.62, 1.0}) {
      Vec3 q(0), qu(0), qv(0);
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 3; ++j) {
          q += bernstein(3, i, u) * bernstein(2, j, v) * rows[i][j];
          qu += bernstein_derivative(3, i, u) * bernstein(2, j, v) * rows[i][j];
          qv += bernstein(3, i, u) * bernstein_derivative(2, j, v) * rows[i][j];
        }
      }
      const SurfacePoint s = evaluate(patch, u, v);
      expect_near(s.position, q, 1e-14, "position");
      expect_near(s.du, qu, 1e-13, "du");
      expect_near(s.dv, qv, 1e-13, "dv");
    }
  }
}

// Quarter cylinder: the rational quadratic quarter circle (weights 1, sqrt(2)/2, 1)
// extruded along z. It is exact, so every point lies on the unit circle.
RationalPatch quarter_cylinder() {
  const double w = std::sqrt(0.5);
  const std::vector<std::vector<glm::dvec4>> xyzw{
      {{1, 0, 0, 1}, {1, 0, 1, 1}},
      {{1, 1, 0, w}, {1, 1, 1, w}},
      {{0, 1, 0, 1}, {0, 1, 1, 1}}};
  return make_patch(3, 2, bezier_knots(3), bezier_knots(2), xyzw);
}

TEST(Evaluate, RationalQuarterCircleIsExact) {
  const RationalPatch patch = quarter_cylinder();
  for (int a = 0; a <= 20; ++a) {
    for (double v : {0.0, 0.5, 1.0}) {
      const double u = a / 20.0;
      const SurfacePoint s = evaluate(patch, u, v);
      const Vec3 radial(s.position.x, s.position.y, 0.0);
      EXPECT_NEAR(glm::length(radial), 1.0, 1e-15) << u;
      EXPECT_NEAR(s.position.z, v, 1e-15);
      EXPECT_NEAR(glm::dot(s.du, radial), 0.0, 1e-14) << "tangent is perpendicular to radius";
      expect_near(s.dv, Vec3(0, 0, 1), 1e-15, "dv");
      expect_near(s.normal, radial, 1e-14, "outward normal");
    }
  }
  // End derivative of a rational Bézier: k-1 times w1/w0 times (P1 - P0).
  expect_near(evaluate(patch, 0.0, 0.0).du, Vec3(0, 2 * std::sqrt(0.5), 0), 1e-15, "du(0)");
}

TEST(Evaluate, FactorsDivideThePoints) {
  std::mt19937_64 rng(5);
  const RationalPatch plain = random_patch(rng, 3, 3, KnotKind::clamped, 2, 2);
  RationalPatch carried = plain;
  std::uniform_real_distribution<double> f(0.01, 100.0);
  for (HPoint& p : carried.points) {
    const double x = f(rng);
    p *= x;
    carried.factors.push_back(x);
  }
  for (double u : {0.0, 0.3, 0.9}) {
    for (double v : {0.1, 0.5, 1.0}) {
      expect_near(evaluate_point(carried, u, v), evaluate_point(plain, u, v), 1e-14, "point");
      expect_near(evaluate(carried, u, v).du, evaluate(plain, u, v).du, 1e-12, "du");
    }
  }
}

TEST(Evaluate, PartialsMatchCentralDifferences) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  int checked = 0;
  for (int k = 2; k <= 6; ++k) {
    for (int l = 2; l <= 6; ++l) {
      for (KnotKind kind : {KnotKind::clamped, KnotKind::unclamped}) {
        const RationalPatch p = random_patch(rng, k, l, kind, 2, 3);
        const double h = 1e-6;
        for (int n = 0; n < 8; ++n) {
          const double u = p.u_min() + (p.u_max() - p.u_min()) * (0.05 + 0.9 * unit(rng));
          const double v = p.v_min() + (p.v_max() - p.v_min()) * (0.05 + 0.9 * unit(rng));
          // Order 2 has kinks at knots: keep the difference stencil inside one span.
          if (find_span(p.knots_u, k, p.count_u, u - h) != find_span(p.knots_u, k, p.count_u, u + h) ||
              find_span(p.knots_v, l, p.count_v, v - h) != find_span(p.knots_v, l, p.count_v, v + h))
            continue;
          const SurfacePoint s = evaluate(p, u, v);
          const Vec3 fu = (evaluate_point(p, u + h, v) - evaluate_point(p, u - h, v)) / (2 * h);
          const Vec3 fv = (evaluate_point(p, u, v + h) - evaluate_point(p, u, v - h)) / (2 * h);
          const double tol_u = 1e-6 * (1.0 + glm::length(s.du));
          const double tol_v = 1e-6 * (1.0 + glm::length(s.dv));
          expect_near(s.du, fu, tol_u, "du vs difference");
          expect_near(s.dv, fv, tol_v, "dv vs difference");
          expect_near(s.position, evaluate_point(p, u, v), 0.0, "same position");
          EXPECT_NEAR(glm::length(s.normal), 1.0, 1e-14);
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 300);
}

// Cone with its apex as a collapsed control row: Q(u, v) = A + g(u) D(v), D quadratic in v.
// Along a ruling the normal is constant: normalize(D x D') when g increases with u.
struct Cone {
  Vec3 apex{0.2, -0.1, 1.0};
  Vec3 d[3] = {Vec3(1, 0, -1), Vec3(0.7, 0.9, -1.2), Vec3(-0.4, 1.0, -0.8)};
  Vec3 D(double v) const {
    return (1 - v) * (1 - v) * d[0] + 2 * v * (1 - v) * d[1] + v * v * d[2];
  }
  Vec3 Dp(double v) const { return 2 * (1 - v) * (d[1] - d[0]) + 2 * v * (d[2] - d[1]); }
  Vec3 expected(double v) const { return glm::normalize(glm::cross(D(v), Dp(v))); }
};

TEST(EvaluateNormal, CollapsedRowAtUMinIsTheLimitFromInside) {
  const Cone c;
  const RationalPatch patch =
      polynomial(2, 3, bezier_knots(2), bezier_knots(3),
                 {{c.apex, c.apex, c.apex}, {c.apex + c.d[0], c.apex + c.d[1], c.apex + c.d[2]}});
  for (double v : {0.0, 0.3, 0.7, 1.0}) {
    const SurfacePoint apex = evaluate(patch, 0.0, v);
    expect_near(apex.dv, Vec3(0.0), 1e-15, "dv vanishes at the apex");
    EXPECT_TRUE(std::isfinite(apex.normal.x) && std::isfinite(apex.normal.y) &&
                std::isfinite(apex.normal.z));
    EXPECT_NEAR(glm::length(apex.normal), 1.0, 1e-14);
    expect_near(apex.normal, c.expected(v), 1e-13, "limit normal");
    expect_near(evaluate(patch, 0.01, v).normal, c.expected(v), 1e-13, "interior normal");
  }
}

TEST(EvaluateNormal, CollapsedRowAtUMaxKeepsTheOrientation) {
  const Cone c;
  const RationalPatch patch =
      polynomial(2, 3, bezier_knots(2), bezier_knots(3),
                 {{c.apex + c.d[0], c.apex + c.d[1], c.apex + c.d[2]}, {c.apex, c.apex, c.apex}});
  for (double v : {0.0, 0.45, 1.0}) {
    // Q = A + (1-u) D(v): du x dv = -(1-u) D x D', so the normal is -expected.
    expect_near(evaluate(patch, 1.0, v).normal, -c.expected(v), 1e-13, "limit at u_max");
    expect_near(evaluate(patch, 0.99, v).normal, -c.expected(v), 1e-13, "interior");
  }
}

TEST(EvaluateNormal, CollapsedColumnAtVMin) {
  const Cone c;
  // Q(u, v) = A + v D(u): du x dv = v D' x D.
  const RationalPatch patch = polynomial(
      3, 2, bezier_knots(3), bezier_knots(2),
      {{c.apex, c.apex + c.d[0]}, {c.apex, c.apex + c.d[1]}, {c.apex, c.apex + c.d[2]}});
  for (double u : {0.0, 0.6, 1.0}) {
    expect_near(evaluate(patch, u, 0.0).normal, -c.expected(u), 1e-13, "limit at v_min");
    expect_near(evaluate(patch, u, 0.02).normal, -c.expected(u), 1e-13, "interior");
  }
}

// Sphere octant as a surface of revolution: profile quarter circle in u (equator to the
// pole), longitude quarter circle in v; the pole row collapses to (0, 0, 1). `noise`
// perturbs the pole row as cos/sin rounding would.
RationalPatch sphere_octant(double noise) {
  const double w = std::sqrt(0.5);
  const double r[3] = {1, 1, 0}, z[3] = {0, 1, 1}, wu[3] = {1, w, 1};
  const double cx[3] = {1, 1, 0}, cy[3] = {0, 1, 1}, wv[3] = {1, w, 1};
  std::vector<std::vector<glm::dvec4>> xyzw(3);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double e = i == 2 ? noise * (j + 1) : 0.0;
      xyzw[i].emplace_back(r[i] * cx[j] + e, r[i] * cy[j] - e, z[i], wu[i] * wv[j]);
    }
  }
  return make_patch(3, 3, bezier_knots(3), bezier_knots(3), xyzw);
}

TEST(EvaluateNormal, SpherePoleIsRadial) {
  for (double noise : {0.0, 1e-17}) {
    const RationalPatch patch = sphere_octant(noise);
    for (double v : {0.0, 0.5, 1.0}) {
      const SurfacePoint inner = evaluate(patch, 0.9, v);
      // Interior normals are radial; their orientation fixes the expected pole normal.
      const double side = glm::dot(inner.normal, inner.position) > 0 ? 1.0 : -1.0;
      expect_near(inner.normal, side * inner.position, 1e-13, "interior radial");
      const SurfacePoint pole = evaluate(patch, 1.0, v);
      expect_near(pole.position, Vec3(0, 0, 1), 1e-15, "pole position");
      expect_near(pole.normal, Vec3(0, 0, side), 1e-12, "pole normal");
    }
  }
}

TEST(EvaluateNormal, PointPatchStillGivesAUnitNormal) {
  const Vec3 a(1, 2, 3);
  const RationalPatch patch =
      polynomial(2, 2, bezier_knots(2), bezier_knots(2), {{a, a}, {a, a}});
  const Vec3 n = evaluate(patch, 0.5, 0.5).normal;
  EXPECT_NEAR(glm::length(n), 1.0, 1e-15);
}

// make_sphere orients du x dv away from the axis, so the normal is radial everywhere,
// including the pole rows that collapse to one point.
TEST(EvaluateNormal, SphereNormalIsRadialIncludingPoles) {
  const Vec3 c(0.5, -1.0, 2.0);
  const double r = 1.5;
  for (const RationalPatch& patch : make_sphere(c, r)) {
    for (int a = 0; a <= 8; ++a) {
      for (int b = 0; b <= 8; ++b) {
        const double u = patch.u_min() + (patch.u_max() - patch.u_min()) * a / 8;
        const double v = patch.v_min() + (patch.v_max() - patch.v_min()) * b / 8;
        const SurfacePoint s = evaluate(patch, u, v);
        EXPECT_NEAR(glm::length(s.position - c), r, 1e-14 * r);
        expect_near(s.normal, (s.position - c) / r, 1e-12, "radial normal");
      }
    }
  }
}

// At a collapsed row the limit normal must agree with the normals just inside the domain
// (for the cone exactly: its normal is constant along a ruling).
TEST(EvaluateNormal, ConeApexNormalIsTheRulingNormal) {
  for (const RationalPatch& patch : make_cone(Vec3(0.0), Vec3(0, 0, 1), 1.0, 2.0)) {
    for (int a = 0; a <= 8; ++a) {
      const double u = patch.u_min() + (patch.u_max() - patch.u_min()) * a / 8;
      for (double v : {patch.v_min(), patch.v_max()}) {
        const double inside = v == patch.v_min() ? v + 1e-3 : v - 1e-3;
        const SurfacePoint edge = evaluate(patch, u, v);
        expect_near(edge.normal, evaluate(patch, u, inside).normal, 1e-12, "ruling normal");
      }
    }
  }
}

// The teapot's lid and bottom have collapsed rows; every edge normal must be finite, unit
// and the limit of the normals approaching it.
TEST(EvaluateNormal, TeapotEdgeNormalsAreLimitsFromInside) {
  int degenerate = 0;
  for (const RationalPatch& patch : teapot()) {
    for (int a = 0; a <= 6; ++a) {
      for (int b = 0; b <= 6; ++b) {
        if (a != 0 && a != 6 && b != 0 && b != 6) continue;  // the edges
        const double u = a / 6.0, v = b / 6.0;
        const SurfacePoint s = evaluate(patch, u, v);
        EXPECT_NEAR(glm::length(s.normal), 1.0, 1e-14);
        const double h = 1e-5;
        const double ui = a == 0 ? u + h : a == 6 ? u - h : u;
        const double vi = b == 0 ? v + h : b == 6 ? v - h : v;
        EXPECT_GT(glm::dot(s.normal, evaluate(patch, ui, vi).normal), 1.0 - 1e-6)
            << "u=" << u << " v=" << v;
        const double cross = glm::length(glm::cross(s.du, s.dv));
        degenerate += cross <= 1e-9 * glm::length(s.du) * glm::length(s.dv) ||
                      glm::length(s.du) < 1e-12 || glm::length(s.dv) < 1e-12;
      }
    }
  }
  EXPECT_GT(degenerate, 0) << "the teapot has collapsed rows; the test must meet some";
}

}  // namespace
}  // namespace rbsim
