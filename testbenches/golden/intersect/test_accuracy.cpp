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
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "golden/evaluate.h"
#include "golden/intersect.h"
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

class Accuracy : public ::testing::TestWithParam<int> {};

TEST_P(Accuracy, MatchesAnalyticIntersections) {
  const Shape shape = shapes()[static_cast<std::size_t>(GetParam())];
  constexpr int kRays = 4000;
  constexpr int kDepth = 12;
  const Box scene = box_of_all(shape.patches);
  const double size = scene.diagonal();
  const double diag = leaf_diagonal(shape.patches, kDepth);
  const std::vector<Vec3> boundary = boundary_samples(shape.patches);
  RaySampler sampler(scene, 11 + static_cast<unsigned>(GetParam()), 0.15);
  AccuracyStats st;
  IntersectParams box_params, newton_params;
  box_params.max_depth = newton_params.max_depth = kDepth;
  box_params.hit = newton_params.hit = HitPolicy::nearest;
  box_params.leaf = LeafEstimate::box;
  newton_params.leaf = LeafEstimate::newton;
  for (int r = 0; r < kRays; ++r) {
    const Ray ray = sampler.next();
    const Reference ref = shape.reference(ray, diag);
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
    const double newton_err = std::abs(hn.t - *ref.t) * len / size;
    if (distance_to(boundary, p) <= kBoundaryLeaves * diag) {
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
    EXPECT_LE(box_err, diag) << shape.name << " ray " << r;
    st.worst_box = std::max(st.worst_box, box_err / diag);
  }
  std::printf("%s: rays %d, hits %d, skipped near silhouette %d, newton fallbacks %d, hits "
              "near a patch boundary %d (of which fell back %d), worst newton |dt||d|/size "
              "%.3g, worst box normal error / leaf diagonal %.3g (leaf diagonal %.3g)\n",
              shape.name.c_str(), st.rays, st.hits, st.skipped, st.fallbacks, st.near_boundary,
              st.boundary_fallbacks, st.worst_newton, st.worst_box, diag);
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

// intersect.newton_domain: the literal rule (Newton must stay in the leaf's cell,
// else the box estimate) against the default (anywhere in the root domain). A leaf box the
// ray enters without crossing that leaf's surface gives a box t_near that undercuts the
// true hit, so `leaf` leaves many hits off; `root` leaves none away from patch boundaries.
TEST(AccuracyNewtonDomain, LeafRuleUndercutsTheTrueHitRootRuleDoesNot) {
  const Shape shape = shapes()[0];  // sphere
  constexpr int kRays = 1500;
  constexpr int kDepth = 10;
  const Box scene = box_of_all(shape.patches);
  const double size = scene.diagonal();
  const double diag = leaf_diagonal(shape.patches, kDepth);
  const std::vector<Vec3> boundary = boundary_samples(shape.patches);
  RaySampler sampler(scene, 29, 0.15);
  IntersectParams root_params, leaf_params;
  root_params.max_depth = leaf_params.max_depth = kDepth;
  root_params.hit = leaf_params.hit = HitPolicy::nearest;
  root_params.leaf = leaf_params.leaf = LeafEstimate::newton;
  leaf_params.newton_domain = NewtonDomain::leaf;
  int hits = 0, leaf_off = 0, root_off = 0;
  for (int r = 0; r < kRays; ++r) {
    const Ray ray = sampler.next();
    const Reference ref = shape.reference(ray, diag);
    if (ref.near_silhouette || !ref.t) continue;
    if (distance_to(boundary, ray.at(*ref.t)) <= kBoundaryLeaves * diag) continue;
    RayCounters c;
    const PatchHit hr = testing::nearest_over(shape.patches, ray, root_params, c);
    const PatchHit hl = testing::nearest_over(shape.patches, ray, leaf_params, c);
    ASSERT_TRUE(hr.hit && hl.hit) << "ray " << r;
    const double len = std::sqrt(glm::dot(ray.direction, ray.direction));
    ++hits;
    root_off += std::abs(hr.t - *ref.t) * len / size > 1e-9;
    leaf_off += std::abs(hl.t - *ref.t) * len / size > 1e-9;
  }
  std::printf("sphere depth %d: %d hits; |dt||d|/size > 1e-9: leaf rule %d, root rule %d\n",
              kDepth, hits, leaf_off, root_off);
  RecordProperty("leaf_rule_off", leaf_off);
  EXPECT_GT(hits, kRays / 6);
  EXPECT_EQ(root_off, 0);
  EXPECT_GT(leaf_off, hits / 10);  // measured: 252 of 569 at depth 10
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

}  // namespace
}  // namespace rbsim
