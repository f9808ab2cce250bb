// Accuracy of the subdivide-and-intersect golden model against analytic intersections.
//
// A leaf box contains its subpatch (P4), so a ray that hits the surface always reaches a
// leaf; a false hit needs the ray to pass within one leaf box of the surface without
// crossing it, i.e. near a silhouette (or a boundary rim). Rays whose closest approach to
// a tangency is within one leaf diagonal are therefore skipped for hit/miss agreement and
// counted; every other ray must agree exactly.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "golden/evaluate.h"
#include "golden/intersect.h"
#include "golden/leaf.h"
#include "ray_sampling.h"
#include "golden/shapes.h"
#include "golden/subdivide.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

using testing::RaySampler;
using testing::box_of_all;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Largest leaf-box diagonal at `max_depth`: measured over every subpatch at a coarse depth
// and scaled by 2^-levels (subpatch size halves per level for these smooth patches), with
// a factor 2 of margin for the not yet linear coarse level.
double leaf_diagonal(const std::vector<RationalPatch>& patches, int max_depth) {
  constexpr int kMeasureDepth = 5;
  double worst = 0.0;
  std::vector<RationalPatch> level = patches, next;
  SubdivisionOptions options;
  for (int d = 0; d < kMeasureDepth; ++d) {
    next.clear();
    for (const RationalPatch& p : level) {
      Quad q;
      subpatches_of(p, q, options);
      for (RationalPatch& s : q) next.push_back(std::move(s));
    }
    level.swap(next);
  }
  for (const RationalPatch& p : level) worst = std::max(worst, box_of(p).diagonal());
  return 2.0 * worst * std::ldexp(1.0, kMeasureDepth - max_depth);
}

struct Reference {
  std::optional<double> t;  // nearest analytic hit with t >= t_min
  bool near_silhouette = false;
  Vec3 normal{0.0};         // unit surface normal at the hit
};

// Distance of the line o + t·d from point c.
double line_distance(const Ray& ray, const Vec3& c, const Vec3& axis_or_zero) {
  Vec3 oc = c - ray.origin;
  Vec3 d = ray.direction;
  if (axis_or_zero != Vec3(0.0)) {  // measure in the plane orthogonal to the axis
    oc -= glm::dot(oc, axis_or_zero) * axis_or_zero;
    d -= glm::dot(d, axis_or_zero) * axis_or_zero;
  }
  const double dd = glm::dot(d, d);
  if (dd == 0.0) return std::sqrt(glm::dot(oc, oc));
  const Vec3 perp = oc - (glm::dot(oc, d) / dd) * d;
  return std::sqrt(glm::dot(perp, perp));
}

// Smallest root >= t_min of a t^2 + b t + c (stable form).
std::vector<double> quadratic_roots(double a, double b, double c) {
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0 || a == 0.0) return {};
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  std::vector<double> r{q / a, c / q};
  std::sort(r.begin(), r.end());
  return r;
}

Reference sphere_reference(const Ray& ray, Vec3 c, double radius, double diag) {
  Reference ref;
  const Vec3 oc = ray.origin - c;
  for (double t : quadratic_roots(glm::dot(ray.direction, ray.direction),
                                  2.0 * glm::dot(oc, ray.direction),
                                  glm::dot(oc, oc) - radius * radius)) {
    if (t >= ray.t_min && t <= ray.t_max) {
      ref.t = t;
      ref.normal = glm::normalize(ray.at(t) - c);
      break;
    }
  }
  ref.near_silhouette = std::abs(line_distance(ray, c, Vec3(0.0)) - radius) <= diag;
  return ref;
}

// Minimum over the ray of f(x(t)), by dense sampling and golden-section refinement around
// the best sample, on t in [t0, t1].
double ray_minimum(const Ray& ray, double t0, double t1, const std::function<double(Vec3)>& f) {
  constexpr int kSamples = 4000;
  int best = 0;
  double best_v = kInf;
  const double h = (t1 - t0) / kSamples;
  for (int i = 0; i <= kSamples; ++i) {
    const double v = f(ray.at(t0 + i * h));
    if (v < best_v) best_v = v, best = i;
  }
  double a = t0 + std::max(0, best - 1) * h, b = t0 + std::min(kSamples, best + 1) * h;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 80; ++it) {
    const double m1 = b - g * (b - a), m2 = a + g * (b - a);
    if (f(ray.at(m1)) < f(ray.at(m2))) b = m2; else a = m1;
  }
  return std::min(best_v, f(ray.at(0.5 * (a + b))));
}

// Range of t where the ray is inside a ball (c, radius); empty when it misses.
bool ball_range(const Ray& ray, Vec3 c, double radius, double& t0, double& t1) {
  const Vec3 oc = ray.origin - c;
  const auto r = quadratic_roots(glm::dot(ray.direction, ray.direction),
                                 2.0 * glm::dot(oc, ray.direction),
                                 glm::dot(oc, oc) - radius * radius);
  if (r.empty()) return false;
  t0 = std::max(r[0], ray.t_min);
  t1 = r[1];
  return t1 > t0;
}

Reference cylinder_reference(const Ray& ray, Vec3 base, Vec3 axis, double radius,
                             double height, double diag) {
  Reference ref;
  const Vec3 a = glm::normalize(axis);
  const Vec3 ob = ray.origin - base;
  const Vec3 d_perp = ray.direction - glm::dot(ray.direction, a) * a;
  const Vec3 o_perp = ob - glm::dot(ob, a) * a;
  for (double t : quadratic_roots(glm::dot(d_perp, d_perp), 2.0 * glm::dot(o_perp, d_perp),
                                  glm::dot(o_perp, o_perp) - radius * radius)) {
    const double h = glm::dot(ray.at(t) - base, a);
    if (t >= ray.t_min && t <= ray.t_max && h >= 0.0 && h <= height) {
      ref.t = t;
      const Vec3 x = ray.at(t) - base;
      ref.normal = glm::normalize(x - glm::dot(x, a) * a);
      break;
    }
  }
  // Tangent to the side, or passing near a rim circle (the open surface's boundary).
  ref.near_silhouette = std::abs(line_distance(ray, base, a) - radius) <= diag;
  double t0 = 0.0, t1 = 0.0;
  if (!ref.near_silhouette &&
      ball_range(ray, base + 0.5 * height * a, std::hypot(radius, 0.5 * height) + 2.0 * diag, t0, t1)) {
    for (double rim_h : {0.0, height}) {
      const Vec3 centre = base + rim_h * a;
      const double dist = ray_minimum(ray, t0, t1, [&](Vec3 x) {
        const Vec3 xc = x - centre;
        const double h = glm::dot(xc, a);
        const double rho = std::sqrt(std::max(0.0, glm::dot(xc, xc) - h * h));
        return std::hypot(rho - radius, h);
      });
      if (dist <= diag) ref.near_silhouette = true;
    }
  }
  return ref;
}

Reference torus_reference(const Ray& ray, Vec3 c, Vec3 axis, double major, double minor,
                          double diag) {
  Reference ref;
  const Vec3 a = glm::normalize(axis);
  double t0 = 0.0, t1 = 0.0;
  if (!ball_range(ray, c, major + minor + 2.0 * diag, t0, t1)) return ref;
  // Implicit quartic: (|x|^2 + R^2 - r^2)^2 - 4 R^2 (|x|^2 - h^2), same sign as the
  // signed distance (the second factor of its factorization is positive for R > r).
  auto quartic = [&](double t) {
    const Vec3 x = ray.at(t) - c;
    const double xx = glm::dot(x, x), h = glm::dot(x, a);
    const double k = xx + major * major - minor * minor;
    return k * k - 4.0 * major * major * (xx - h * h);
  };
  auto signed_distance = [&](double t) {
    const Vec3 x = ray.at(t) - c;
    const double h = glm::dot(x, a);
    const double rho = std::sqrt(std::max(0.0, glm::dot(x, x) - h * h));
    return std::hypot(rho - major, h) - minor;
  };
  constexpr int kSamples = 20000;
  const double step = (t1 - t0) / kSamples;
  double prev_s = signed_distance(t0), prev_prev_s = kInf;
  double prev_f = quartic(t0);
  for (int i = 1; i <= kSamples; ++i) {
    const double t = t0 + i * step;
    const double s = signed_distance(t);
    const double f = quartic(t);
    // A local extremum of the signed distance near zero is a near-tangency.
    if (i >= 2 && ((prev_s <= prev_prev_s && prev_s <= s) || (prev_s >= prev_prev_s && prev_s >= s)) &&
        std::abs(prev_s) <= diag) {
      ref.near_silhouette = true;
    }
    if (!ref.t && (prev_f > 0.0) != (f > 0.0)) {
      double lo = t - step, hi = t;  // bisection on the quartic to full precision
      const bool lo_positive = prev_f > 0.0;
      for (int it = 0; it < 200 && lo < hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        if ((quartic(mid) > 0.0) == lo_positive) lo = mid; else hi = mid;
      }
      ref.t = 0.5 * (lo + hi);
      const Vec3 x = ray.at(*ref.t) - c;
      const double h = glm::dot(x, a);
      const Vec3 radial = glm::normalize(x - h * a);
      ref.normal = glm::normalize(x - major * radial);
    }
    prev_prev_s = prev_s;
    prev_s = s;
    prev_f = f;
  }
  return ref;
}

// Samples of the patches' boundary curves (u or v at a domain end): seams of closed shapes
// and rims of open ones.
std::vector<Vec3> boundary_samples(const std::vector<RationalPatch>& patches) {
  constexpr int kSamples = 4000;
  std::vector<Vec3> out;
  for (const RationalPatch& p : patches) {
    for (int i = 0; i <= kSamples; ++i) {
      const double a = static_cast<double>(i) / kSamples;
      const double u = p.u_min() + a * (p.u_max() - p.u_min());
      const double v = p.v_min() + a * (p.v_max() - p.v_min());
      out.push_back(evaluate_point(p, u, p.v_min()));
      out.push_back(evaluate_point(p, u, p.v_max()));
      out.push_back(evaluate_point(p, p.u_min(), v));
      out.push_back(evaluate_point(p, p.u_max(), v));
    }
  }
  return out;
}

double distance_to(const std::vector<Vec3>& samples, const Vec3& p) {
  double best = kInf;
  for (const Vec3& s : samples) best = std::min(best, glm::dot(s - p, s - p));
  return std::sqrt(best);
}

struct Shape {
  std::string name;
  std::vector<RationalPatch> patches;
  std::function<Reference(const Ray&, double diag)> reference;
};

// What a shape's hits at subdivision depth `depth` are measured against: its box (rays are
// sampled there; errors are relative to its diagonal), the leaf diagonal and samples of
// the patch boundaries.
struct Yardstick {
  Yardstick(const Shape& shape, int depth)
      : scene(box_of_all(shape.patches)),
        size(scene.diagonal()),
        diag(leaf_diagonal(shape.patches, depth)),
        boundary(boundary_samples(shape.patches)) {}
  // Within kBoundaryLeaves leaf diagonals of a patch boundary.
  bool near_boundary(const Vec3& p) const;

  Box scene;
  double size;
  double diag;
  std::vector<Vec3> boundary;
};

std::vector<Shape> shapes() {
  const Vec3 sc(0.2, -0.1, 0.3);
  const Vec3 cb(-0.3, 0.2, -1.0), ca(0.2, -0.3, 1.0);
  const Vec3 tc(0.1, 0.2, -0.1), ta(0.3, 0.5, 1.0);
  return {
      {"sphere", make_sphere(sc, 1.3),
       [=](const Ray& r, double d) { return sphere_reference(r, sc, 1.3, d); }},
      {"cylinder", make_cylinder(cb, ca, 0.8, 2.0),
       [=](const Ray& r, double d) { return cylinder_reference(r, cb, ca, 0.8, 2.0, d); }},
      {"torus", make_torus(tc, ta, 1.5, 0.4),
       [=](const Ray& r, double d) { return torus_reference(r, tc, ta, 1.5, 0.4, d); }},
  };
}

struct AccuracyStats {
  int rays = 0, hits = 0, skipped = 0;
  double worst_newton = 0.0;       // max |t - t_exact|·|d| / scene size
  double worst_box = 0.0;          // max |x - p| · sin(angle) / leaf diagonal
  int fallbacks = 0;
  int near_boundary = 0;   // hits within kBoundaryLeaves leaf diagonals of a patch boundary
  int boundary_fallbacks = 0;
};

// Newton's iterates must stay in the root domain (evaluate clamps there), so a leaf at a
// patch boundary whose box the ray enters while the hit lies across the boundary (a closed
// shape's seam, or the neighbouring patch) falls back to its box estimate; that t_near may
// undercut the true hit under `nearest`. Such hits are exempt from the 1e-9 Newton bound
// (they must still meet the box bound) and are counted.
constexpr double kBoundaryLeaves = 2.0;

bool Yardstick::near_boundary(const Vec3& p) const {
  return distance_to(boundary, p) <= kBoundaryLeaves * diag;
}

class Accuracy : public ::testing::TestWithParam<int> {};

TEST_P(Accuracy, MatchesAnalyticIntersections) {
  const Shape shape = shapes()[static_cast<std::size_t>(GetParam())];
  constexpr int kRays = 4000;
  constexpr int kDepth = 12;
  const Yardstick y(shape, kDepth);
  RaySampler sampler(y.scene, 11 + static_cast<unsigned>(GetParam()), 0.15);
  AccuracyStats st;
  IntersectParams box_params, newton_params;
  box_params.max_depth = newton_params.max_depth = kDepth;
  box_params.hit = newton_params.hit = HitPolicy::nearest;
  box_params.leaf = LeafEstimate::box;
  newton_params.leaf = LeafEstimate::newton;
  for (int r = 0; r < kRays; ++r) {
    const Ray ray = sampler.next();
    const Reference ref = shape.reference(ray, y.diag);
    ++st.rays;
    if (ref.near_silhouette) {
      ++st.skipped;
      continue;
    }
    RayCounters c;
    const PatchHit hb = testing::nearest_over(shape.patches, ray, box_params, c);
    const PatchHit hn = testing::nearest_over(shape.patches, ray, newton_params, c);
    st.fallbacks += static_cast<int>(c.newton_fallbacks);
    ASSERT_EQ(hb.hit, ref.t.has_value()) << shape.name << " ray " << r;
    ASSERT_EQ(hn.hit, ref.t.has_value()) << shape.name << " ray " << r;
    if (!ref.t) continue;
    ++st.hits;
    const double len = std::sqrt(glm::dot(ray.direction, ray.direction));
    const Vec3 p = ray.at(*ref.t);
    const double newton_err = std::abs(hn.t - *ref.t) * len / y.size;
    if (y.near_boundary(p)) {
      ++st.near_boundary;
      st.boundary_fallbacks += !hn.newton_converged;
    } else {
      EXPECT_LE(newton_err, 1e-9) << shape.name << " ray " << r << " converged "
                                  << hn.newton_converged;
      st.worst_newton = std::max(st.worst_newton, newton_err);
    }
    // The box estimate's point lies in a leaf box the ray enters; that box holds surface
    // within one diagonal, so along the normal the error is at most one leaf diagonal
    // (along the ray it grows as 1 / sin of the incidence angle).
    const double sin_angle = std::abs(glm::dot(ray.direction, ref.normal)) / len;
    const double box_err = std::sqrt(glm::dot(ray.at(hb.t) - p, ray.at(hb.t) - p)) * sin_angle;
    EXPECT_LE(box_err, y.diag) << shape.name << " ray " << r;
    st.worst_box = std::max(st.worst_box, box_err / y.diag);
  }
  std::printf("%s: rays %d, hits %d, skipped near silhouette %d, newton fallbacks %d, hits "
              "near a patch boundary %d (of which fell back %d), worst newton |dt||d|/size "
              "%.3g, worst box normal error / leaf diagonal %.3g (leaf diagonal %.3g)\n",
              shape.name.c_str(), st.rays, st.hits, st.skipped, st.fallbacks, st.near_boundary,
              st.boundary_fallbacks, st.worst_newton, st.worst_box, y.diag);
  RecordProperty("skipped", st.skipped);
  RecordProperty("hits", st.hits);
  RecordProperty("near_boundary", st.near_boundary);
  RecordProperty("boundary_fallbacks", st.boundary_fallbacks);
  EXPECT_LT(st.near_boundary, st.hits / 20);
  EXPECT_LT(st.skipped, st.rays / 5);  // the skip rule must not hide the test
  EXPECT_GT(st.hits, st.rays / 6);
}

INSTANTIATE_TEST_SUITE_P(Shapes, Accuracy, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& param) {
                           return shapes()[static_cast<std::size_t>(param.param)].name;
                         });

// intersect.newton_domain: Newton confined to the leaf's cell against the default (anywhere
// in the root domain). A leaf box the ray enters without crossing that leaf's surface used
// to answer its box t_near, which undercut the true hit (252 of 569 sphere hits off at
// depth 10 with `leaf`); decided by the surface (leaf.h) such a leaf is a miss, so both
// rules find the true hit, and `leaf` only costs more closest-approach decisions.
TEST(AccuracyNewtonDomain, BothRulesFindTheTrueHit) {
  const Shape shape = shapes()[0];  // sphere
  constexpr int kRays = 1500;
  constexpr int kDepth = 10;
  const Yardstick y(shape, kDepth);
  RaySampler sampler(y.scene, 29, 0.15);
  IntersectParams root_params, leaf_params;
  root_params.max_depth = leaf_params.max_depth = kDepth;
  root_params.hit = leaf_params.hit = HitPolicy::nearest;
  root_params.leaf = leaf_params.leaf = LeafEstimate::newton;
  leaf_params.newton_domain = NewtonDomain::leaf;
  int hits = 0, leaf_off = 0, root_off = 0;
  RayCounters root_c, leaf_c;
  for (int r = 0; r < kRays; ++r) {
    const Ray ray = sampler.next();
    const Reference ref = shape.reference(ray, y.diag);
    if (ref.near_silhouette || !ref.t) continue;
    if (y.near_boundary(ray.at(*ref.t))) continue;
    const PatchHit hr = testing::nearest_over(shape.patches, ray, root_params, root_c);
    const PatchHit hl = testing::nearest_over(shape.patches, ray, leaf_params, leaf_c);
    ASSERT_TRUE(hr.hit && hl.hit) << "ray " << r;
    const double len = std::sqrt(glm::dot(ray.direction, ray.direction));
    ++hits;
    root_off += std::abs(hr.t - *ref.t) * len / y.size > 1e-9;
    leaf_off += std::abs(hl.t - *ref.t) * len / y.size > 1e-9;
  }
  std::printf("sphere depth %d: %d hits; |dt||d|/size > 1e-9: leaf rule %d, root rule %d; "
              "newton_fallbacks: leaf rule %lld, root rule %lld\n",
              kDepth, hits, leaf_off, root_off, static_cast<long long>(leaf_c.newton_fallbacks),
              static_cast<long long>(root_c.newton_fallbacks));
  EXPECT_GT(hits, kRays / 6);
  EXPECT_EQ(root_off, 0);
  EXPECT_EQ(leaf_off, 0);
  EXPECT_GT(leaf_c.newton_fallbacks, root_c.newton_fallbacks);
}

class AccuracyTeapot : public ::testing::TestWithParam<LeafEstimate> {};

TEST_P(AccuracyTeapot, NearestNeverFartherThanFirst) {
  const auto patches = teapot();
  constexpr int kRays = 20000;
  RaySampler sampler(box_of_all(patches), 12);
  IntersectParams first, nearest;
  first.max_depth = nearest.max_depth = 8;
  first.leaf = nearest.leaf = GetParam();
  first.hit = HitPolicy::first;
  nearest.hit = HitPolicy::nearest;
  int hits = 0, first_farther = 0;
  for (int r = 0; r < kRays; ++r) {
    const Ray ray = sampler.next();
    RayCounters c;
    const PatchHit f = testing::nearest_over(patches, ray, first, c);
    const PatchHit n = testing::nearest_over(patches, ray, nearest, c);
    ASSERT_EQ(f.hit, n.hit) << "ray " << r;
    if (!f.hit) continue;
    ++hits;
    ASSERT_LE(n.t, f.t) << "ray " << r;
    first_farther += n.t < f.t;
  }
  std::printf("teapot, leaf=%s, depth 8: %d rays, %d hits, first farther than nearest on %d "
              "(%.2f%% of hits)\n",
              GetParam() == LeafEstimate::box ? "box" : "newton", kRays, hits, first_farther,
              100.0 * first_farther / std::max(1, hits));
  RecordProperty("rays", kRays);
  RecordProperty("hits", hits);
  RecordProperty("first_not_nearest", first_farther);
  EXPECT_GT(hits, kRays / 10);
}

INSTANTIATE_TEST_SUITE_P(Leaf, AccuracyTeapot,
                         ::testing::Values(LeafEstimate::box, LeafEstimate::newton),
                         [](const ::testing::TestParamInfo<LeafEstimate>& param) {
                           return std::string(param.param == LeafEstimate::box ? "box" : "newton");
                         });

// Open boundaries (leaf.h): a leaf box the ray enters near a rim without crossing the
// surface there. The box estimate answers a false hit at its t_near, which under `nearest`
// hides the true hit behind it; with `newton` such a leaf is decided by the surface.
struct OpenShape {
  std::string name;
  std::vector<RationalPatch> patches;
  std::function<std::optional<double>(const Ray&)> truth;  // nearest crossing, t >= 0
  std::function<double(const Vec3&)> distance;              // from the exact surface
  // A random rim point, the unit direction leaving the surface across the rim there (in
  // the tangent plane) and the unit normal.
  std::function<void(std::mt19937_64&, Vec3&, Vec3&, Vec3&)> rim;
};

double cylinder_distance(const Vec3& x, Vec3 base, Vec3 a, double radius, double height) {
  const double h = glm::dot(x - base, a);
  const Vec3 perp = x - base - h * a;
  const double rho = std::sqrt(glm::dot(perp, perp));
  if (h >= 0.0 && h <= height) return std::abs(rho - radius);
  return std::hypot(rho - radius, h < 0.0 ? h : h - height);
}

// Cone side: base circle of `radius` at `base`, apex at base + height·a.
std::optional<double> cone_truth(const Ray& ray, Vec3 base, Vec3 a, double radius, double height) {
  const double k = radius / height;
  const Vec3 ob = ray.origin - base;
  const double h0 = glm::dot(ob, a), hd = glm::dot(ray.direction, a);
  const Vec3 o_perp = ob - h0 * a, d_perp = ray.direction - hd * a;
  for (double t : quadratic_roots(glm::dot(d_perp, d_perp) - k * k * hd * hd,
                                  2.0 * (glm::dot(o_perp, d_perp) + k * k * (height - h0) * hd),
                                  glm::dot(o_perp, o_perp) - k * k * (height - h0) * (height - h0))) {
    const double h = h0 + t * hd;
    if (t >= 0.0 && h >= 0.0 && h <= height) return t;
  }
  return std::nullopt;
}

double cone_distance(const Vec3& x, Vec3 base, Vec3 a, double radius, double height) {
  const double h = glm::dot(x - base, a);
  const Vec3 perp = x - base - h * a;
  const double rho = std::sqrt(glm::dot(perp, perp));
  // Distance in the (rho, h) half-plane to the segment (radius, 0) - (0, height).
  const double ex = -radius, ey = height;
  const double s = std::clamp(((rho - radius) * ex + h * ey) / (ex * ex + ey * ey), 0.0, 1.0);
  return std::hypot(rho - (radius + s * ex), h - s * ey);
}

struct Bilinear {
  Vec3 p00, p10, p01, p11;
  Vec3 at(double u, double v) const {
    return (1 - u) * (1 - v) * p00 + u * (1 - v) * p10 + (1 - u) * v * p01 + u * v * p11;
  }
  Vec3 du(double v) const { return (1 - v) * (p10 - p00) + v * (p11 - p01); }
  Vec3 dv(double u) const { return (1 - u) * (p01 - p00) + u * (p11 - p10); }
};

// Ray against a bilinear patch: two planes through the ray give two bilinear equations in
// (u, v); eliminating u leaves a quadratic in v (long double).
std::optional<double> bilinear_truth(const Ray& ray, const Bilinear& b) {
  const Vec3 d = glm::normalize(ray.direction);
  const Vec3 helper = std::abs(d.x) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 n1 = glm::normalize(glm::cross(d, helper)), n2 = glm::cross(d, n1);
  const Vec3 e10 = b.p10 - b.p00, e01 = b.p01 - b.p00, e11 = b.p11 - b.p10 - b.p01 + b.p00;
  const long double A1 = glm::dot(n1, b.p00 - ray.origin), B1 = glm::dot(n1, e10),
                    C1 = glm::dot(n1, e01), D1 = glm::dot(n1, e11);
  const long double A2 = glm::dot(n2, b.p00 - ray.origin), B2 = glm::dot(n2, e10),
                    C2 = glm::dot(n2, e01), D2 = glm::dot(n2, e11);
  const long double qa = C2 * D1 - C1 * D2, qb = A2 * D1 + C2 * B1 - A1 * D2 - C1 * B2,
                    qc = A2 * B1 - A1 * B2;
  std::vector<long double> vs;
  if (std::fabs(qa) < 1e-18L * (std::fabs(qb) + std::fabs(qc))) {
    if (qb != 0) vs.push_back(-qc / qb);
  } else {
    const long double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const long double q = -0.5L * (qb + std::copysign(std::sqrt(disc), qb));
      vs.push_back(q / qa);
      if (q != 0) vs.push_back(qc / q);
    }
  }
  std::optional<double> best;
  for (long double v : vs) {
    if (!(v >= 0 && v <= 1)) continue;
    const long double den1 = B1 + v * D1, den2 = B2 + v * D2;
    const long double u = std::fabs(den1) >= std::fabs(den2) ? -(A1 + v * C1) / den1
                                                           : -(A2 + v * C2) / den2;
    if (!(u >= 0 && u <= 1)) continue;
    const Vec3 q = b.at(static_cast<double>(u), static_cast<double>(v));
    const double t = glm::dot(ray.direction, q - ray.origin) / glm::dot(ray.direction, ray.direction);
    if (t >= 0.0 && (!best || t < *best)) best = t;
  }
  return best;
}

// Unit vectors perpendicular to a.
void basis_of(Vec3 a, Vec3& e1, Vec3& e2) {
  e1 = glm::normalize(glm::cross(a, std::abs(a.x) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
  e2 = glm::cross(a, e1);
}

std::vector<OpenShape> open_shapes() {
  const Vec3 cb(0.1, -0.2, -0.9), ca = glm::normalize(Vec3(0.2, 0.1, 1.0));
  const double cr = 0.74, ch = 1.82;
  const Vec3 kb(-0.2, 0.3, -0.7), ka = glm::normalize(Vec3(-0.3, 0.2, 1.0));
  const double kr = 0.6, kh = 1.4;
  const Bilinear bl{Vec3(-0.8, -0.7, 0.1), Vec3(0.9, -0.6, -0.3), Vec3(-0.7, 0.8, -0.2),
                    Vec3(0.8, 0.9, 0.5)};
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return {
      {"cylinder", make_cylinder(cb, ca, cr, ch),
       [=](const Ray& r) {
         const Reference ref = cylinder_reference(r, cb, ca, cr, ch, -1.0);
         return ref.t;
       },
       [=](const Vec3& x) { return cylinder_distance(x, cb, ca, cr, ch); },
       [=](std::mt19937_64& rng, Vec3& p, Vec3& out, Vec3& n) mutable {
         Vec3 e1, e2;
         basis_of(ca, e1, e2);
         const double phi = 6.283185307179586 * unit(rng);
         n = std::cos(phi) * e1 + std::sin(phi) * e2;
         const bool top = rng() % 2 == 0;
         p = cb + cr * n + (top ? ch : 0.0) * ca;
         out = top ? ca : -ca;
       }},
      {"cone", make_cone(kb, ka, kr, kh),
       [=](const Ray& r) { return cone_truth(r, kb, ka, kr, kh); },
       [=](const Vec3& x) { return cone_distance(x, kb, ka, kr, kh); },
       [=](std::mt19937_64& rng, Vec3& p, Vec3& out, Vec3& n) mutable {
         Vec3 e1, e2;
         basis_of(ka, e1, e2);
         const double phi = 6.283185307179586 * unit(rng);
         const Vec3 radial = std::cos(phi) * e1 + std::sin(phi) * e2;
         p = kb + kr * radial;
         out = glm::normalize(p - (kb + kh * ka));  // down the generator, past the base
         n = glm::normalize(kh * radial + kr * ka);
       }},
      {"bilinear", make_bilinear(bl.p00, bl.p10, bl.p01, bl.p11),
       [=](const Ray& r) { return bilinear_truth(r, bl); },
       [=](const Vec3& x) {
         // Distance to the patch by projected Newton from a grid's best point (exact enough
         // for a bound: the result is the distance to a point of the patch).
         double best = kInf, bu = 0.0, bv = 0.0;
         for (int i = 0; i <= 64; ++i) {
           for (int j = 0; j <= 64; ++j) {
             const double dd = glm::length(bl.at(i / 64.0, j / 64.0) - x);
             if (dd < best) best = dd, bu = i / 64.0, bv = j / 64.0;
           }
         }
         for (int it = 0; it < 60; ++it) {
           const Vec3 r = bl.at(bu, bv) - x, su = bl.du(bv), sv = bl.dv(bu);
           const double a11 = glm::dot(su, su), a12 = glm::dot(su, sv), a22 = glm::dot(sv, sv);
           const double g1 = glm::dot(su, r), g2 = glm::dot(sv, r), det = a11 * a22 - a12 * a12;
           if (det == 0.0) break;
           bu = std::clamp(bu - (a22 * g1 - a12 * g2) / det, 0.0, 1.0);
           bv = std::clamp(bv - (a11 * g2 - a12 * g1) / det, 0.0, 1.0);
         }
         return std::min(best, glm::length(bl.at(bu, bv) - x));
       },
       [=](std::mt19937_64& rng, Vec3& p, Vec3& out, Vec3& n) mutable {
         const int edge = static_cast<int>(rng() % 4);
         const double s = unit(rng);
         const double u = edge == 0 ? 0.0 : edge == 1 ? 1.0 : s;
         const double v = edge == 2 ? 0.0 : edge == 3 ? 1.0 : s;
         p = bl.at(u, v);
         const Vec3 su = bl.du(v), sv = bl.dv(u);
         n = glm::normalize(glm::cross(su, sv));
         // Leaving the domain: -Q_u at u = 0, +Q_u at u = 1, ..., made perpendicular to
         // the edge's tangent.
         const Vec3 across = edge == 0 ? -su : edge == 1 ? su : edge == 2 ? -sv : sv;
         const Vec3 along = edge <= 1 ? sv : su;
         out = glm::normalize(across - glm::dot(across, along) / glm::dot(along, along) * along);
       }},
  };
}

struct RimStats {
  int rays = 0, truth_hits = 0, hits = 0, wrong = 0, far = 0;
  int gross = 0;  // a hit where the truth has none, or off by more than 1e-2 of the size
  double worst = 0.0;  // |Δ hit point| / size over rays where both hit
  std::int64_t fallbacks = 0, rejections = 0;
};

RimStats trace_rims(const OpenShape& shape, const std::vector<Ray>& rays, LeafEstimate leaf,
                    int depth, double size, std::string* first_failure) {
  IntersectParams params;
  params.max_depth = depth;
  params.hit = HitPolicy::nearest;
  params.leaf = leaf;
  RimStats st;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    const Ray& ray = rays[r];
    const std::optional<double> truth = shape.truth(ray);
    RayCounters c;
    const PatchHit h = testing::nearest_over(shape.patches, ray, params, c);
    ++st.rays;
    st.truth_hits += truth.has_value();
    st.hits += h.hit;
    st.fallbacks += c.newton_fallbacks;
    st.rejections += c.newton_rejections;
    const double len = glm::length(ray.direction);
    bool wrong = h.hit != truth.has_value();
    bool gross = wrong;
    if (h.hit && truth) {
      const double err = std::abs(h.t - *truth) * len / size;
      st.worst = std::max(st.worst, err);
      wrong = err > 1e-9;
      gross = err > 1e-2;
    }
    st.gross += gross;
    bool far = false;
    if (h.hit) {
      const Vec3 x = ray.at(h.t);
      const double tol = leaf_hit_tolerance(params, h.leaf_box.diagonal(), ray, h.t, x);
      far = shape.distance(x) > tol + 8.0 * std::numeric_limits<double>::epsilon() * glm::length(x);
    }
    st.wrong += wrong;
    st.far += far;
    if ((wrong || far) && first_failure != nullptr && first_failure->empty()) {
      char buf[300];
      std::snprintf(buf, sizeof buf, "ray %zu: hit %d t %.17g truth %s%.17g distance %.3g",
                    r, h.hit ? 1 : 0, h.t, truth ? "" : "none ", truth ? *truth : 0.0,
                    h.hit ? shape.distance(ray.at(h.t)) : 0.0);
      *first_failure = buf;
    }
  }
  return st;
}

// Rays aimed at rim points from both sides of the rim (just beyond it and just inside the
// surface, 1e-10 .. 1e-2 of the size away) and from both sides of the surface, at more than
// ~12 degrees from tangent. Every `newton` hit lies within leaf_hit_tolerance of the exact
// surface and agrees with the analytic nearest crossing (a rim-passing ray hits the wall
// behind the rim, or nothing); the box estimate is printed for comparison.
class OpenRims : public ::testing::TestWithParam<int> {};

TEST_P(OpenRims, NewtonLeavesAreDecidedByTheSurface) {
  const OpenShape shape = open_shapes()[static_cast<std::size_t>(GetParam())];
  const double size = testing::box_of_all(shape.patches).diagonal();
  std::mt19937_64 rng(41 + static_cast<unsigned>(GetParam()));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Ray> rays;
  const double offsets[] = {1e-10, 1e-8, 1e-6, 1e-4, 1e-2};
  for (int r = 0; r < 1000; ++r) {
    Vec3 p, out, n;
    shape.rim(rng, p, out, n);
    const double offset = offsets[r % 5] * size * (r % 2 == 0 ? 1.0 : -1.0);
    Vec3 w;
    do {
      w = glm::normalize(Vec3(normal(rng), normal(rng), normal(rng)));
    } while (std::abs(glm::dot(w, n)) < 0.2);
    Ray ray;
    const Vec3 aim = p + offset * out;
    ray.origin = aim - 3.0 * size * w;
    ray.direction = 3.0 * size * w;  // the aimed point at t = 1
    rays.push_back(ray);
  }
  std::string failure;
  const RimStats box = trace_rims(shape, rays, LeafEstimate::box, 12, size, nullptr);
  const RimStats newton = trace_rims(shape, rays, LeafEstimate::newton, 12, size, &failure);
  std::printf("%s rims, %d rays, depth 12, %d truth hits: box %d hits, %d false or off by > "
              "1e-2 of the size (worst %.2g); newton %d hits, %d off by > 1e-9 (worst %.2g), "
              "%d farther than the tolerance, fallbacks %lld, rejected %lld\n",
              shape.name.c_str(), newton.rays, newton.truth_hits, box.hits, box.gross,
              box.worst, newton.hits, newton.wrong, newton.worst, newton.far,
              static_cast<long long>(newton.fallbacks),
              static_cast<long long>(newton.rejections));
  EXPECT_EQ(newton.far, 0) << failure;
  EXPECT_EQ(newton.wrong, 0) << failure;
  EXPECT_GT(newton.rejections, 0);  // the rule is exercised
  EXPECT_GT(box.gross, 0);          // and the paper's box estimate has the defect
}

INSTANTIATE_TEST_SUITE_P(Shapes, OpenRims, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& param) {
                           return open_shapes()[static_cast<std::size_t>(param.param)].name;
                         });

// The open cylinder (radius 0.74, height 1.82): 3000 rays from outside aimed into
// its box, depth 12. Printed as docs/golden.md's table (box and newton).
TEST(OpenRims, CylinderFromOutside) {
  const OpenShape shape = open_shapes()[0];
  const double size = testing::box_of_all(shape.patches).diagonal();
  testing::RaySampler sampler(testing::box_of_all(shape.patches), 43, 0.0);
  std::vector<Ray> rays;
  for (int r = 0; r < 3000; ++r) rays.push_back(sampler.next());
  std::string failure;
  const RimStats box = trace_rims(shape, rays, LeafEstimate::box, 12, size, nullptr);
  const RimStats newton = trace_rims(shape, rays, LeafEstimate::newton, 12, size, &failure);
  std::printf("| leaf | hits (truth %d) | false, or off by > 1e-2 of the size | off by > 1e-9 "
              "| worst error / size | farther than the tolerance | newton_fallbacks | "
              "newton_rejections |\n|---|---|---|---|---|---|---|---|\n"
              "| box | %d | %d | %d | %.2g | - | - | - |\n"
              "| newton | %d | %d | %d | %.2g | %d | %lld | %lld |\n",
              newton.truth_hits, box.hits, box.gross, box.wrong, box.worst, newton.hits,
              newton.gross, newton.wrong, newton.worst, newton.far,
              static_cast<long long>(newton.fallbacks), static_cast<long long>(newton.rejections));
  EXPECT_EQ(newton.far, 0) << failure;
  EXPECT_EQ(newton.wrong, 0) << failure;
}

}  // namespace
}  // namespace rbsim
