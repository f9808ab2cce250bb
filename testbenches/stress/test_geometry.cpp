// Numerical stress on hard geometry, in every format: deep subdivision, extreme weight
// ratios, knots of full multiplicity, degenerate patches, grazing and tangent rays, rays
// starting on or inside the surface, and scenes scaled from 1e-15 to 1e15.
//
// Pass criteria (docs/bench.md "Stress suite"): no NaN or Inf in any output; where the
// exact answer is known, the box leaf estimate is within 2 leaf diagonals + 4 format
// margins of it (a leaf box holding the hit has its t_near within one diagonal).
#include <cmath>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "golden/evaluate.h"
#include "golden/shapes.h"
#include "stress_common.h"
#include "golden/subdivide.h"

namespace rbsim::stress {
namespace {

class Geometry : public ::testing::TestWithParam<FormatCase> {};

// Nearest analytic sphere hit with t >= t_min (negative when none).
double sphere_t(const Ray& r, const Vec3& c, double radius) {
  const Vec3 oc = r.origin - c;
  const double a = glm::dot(r.direction, r.direction);
  const double b = 2.0 * glm::dot(oc, r.direction);
  const double cc = glm::dot(oc, oc) - radius * radius;
  const double disc = b * b - 4.0 * a * cc;
  if (disc < 0.0) return -1.0;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double t0 = q / a, t1 = cc / q;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 >= r.t_min) return t0;
  if (t1 >= r.t_min) return t1;
  return -1.0;
}

double margin_of(const std::vector<RationalPatch>& patches, const Settings& s) {
  double m = 0.0;
  for (const RationalPatch& p : patches) {
    m = std::max(m, format_box_margin(p, s.intersect.subdivision, s.intersect.max_depth));
  }
  return m;
}

// Rays from outside through random points of the inner 0.9 radius ball of a sphere:
// every one must hit within the bound of the analytic t (no silhouette nearby).
void check_sphere(const std::vector<RationalPatch>& patches, const Vec3& c, double radius,
                  const Settings& s, int n, unsigned seed) {
  Scene scene;
  scene.add_shape(ShapeKind::sphere, patches);
  const double bound = 2.0 * leaf_diagonal(patches, s.intersect.max_depth) +
                       4.0 * margin_of(patches, s);
  std::mt19937_64 rng(seed);
  int misses = 0, non_finite = 0, far = 0;
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    Ray ray;
    ray.origin = c + 3.0 * radius * unit_vector(rng);
    std::uniform_real_distribution<double> r01(0.0, 1.0);
    const Vec3 target = c + 0.9 * radius * std::cbrt(r01(rng)) * unit_vector(rng);
    ray.direction = target - ray.origin;
    RayCounters counters;
    const SceneHit h = intersect_scene(scene, ray, s.intersect, counters);
    if (!finite_hit(h)) ++non_finite;
    if (!h.hit) {
      ++misses;
      continue;
    }
    const double err = std::fabs(h.t - sphere_t(ray, c, radius)) * glm::length(ray.direction);
    worst = std::max(worst, err);
    if (err > bound) ++far;
  }
  EXPECT_EQ(non_finite, 0);
  EXPECT_EQ(misses, 0);
  EXPECT_EQ(far, 0) << "worst error " << worst << ", bound " << bound;
}

// Deep subdivision: depth 32 in fp64 (leaf boxes 2^-32 of the root), where the bound is a
// few 1e-10 of the radius; the narrower formats run at 20 (fp32's 24-bit significand has
// nothing left to resolve below that; docs/numerics.md).
TEST_P(Geometry, DeepSubdivisionStaysFiniteAndWithinBound) {
  RBSIM_STRESS_SETTINGS(s, fast_settings());
  s.intersect.hit = HitPolicy::nearest;
  s.intersect.max_depth = s.intersect.subdivision.arith.format == NumberFormat::fp64 ? 32 : 20;
  const Vec3 c(0.1, 0.2, -0.3);
  check_sphere(make_sphere(c, 1.0), c, 1.0, s, 300, 21);
}

// Weights from 1e-6 to 1e6 that leave the shape unchanged: a common factor on every
// weight (homogeneous scaling, P3), and the Möbius reparametrisation w_i -> w_i c^i of a
// rational Bézier arc (a quarter cylinder with c = 1e±3: end weights 1 and 1e±6).
TEST_P(Geometry, ExtremeWeightRatiosKeepTheSurface) {
  RBSIM_STRESS_SETTINGS(s, fast_settings());
  s.intersect.hit = HitPolicy::nearest;
  const Vec3 c(0.0);
  for (double k : {1e-6, 1e6}) {
    std::vector<RationalPatch> sphere = make_sphere(c, 1.0);
    for (RationalPatch& p : sphere) {
      for (HPoint& q : p.points) q *= k;
      validate(p);
    }
    check_sphere(sphere, c, 1.0, s, 300, 22);
  }
  for (double k : {1e-3, 1e3}) {
    // Quarter circle (1,0) -> (0,1) in x, y; extruded 0..1 in z; order 3 x 2.
    const double h = std::sqrt(0.5);
    std::vector<std::vector<glm::dvec4>> net = {
        {{1, 0, 0, 1}, {1, 0, 1, 1}},
        {{1, 1, 0, h * k}, {1, 1, 1, h * k}},
        {{0, 1, 0, k * k}, {0, 1, 1, k * k}}};
    const RationalPatch arc = make_patch(3, 2, bezier_knots(3), bezier_knots(2), net);
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> r01(0.05, 0.95);
    int bad = 0;
    for (int i = 0; i < 400; ++i) {
      const double phi = 0.5 * M_PI * r01(rng), z = r01(rng);
      Ray ray;
      ray.origin = Vec3(3.0 * std::cos(phi) + 0.3, 3.0 * std::sin(phi) - 0.2, z);
      ray.direction = Vec3(std::cos(phi), std::sin(phi), z) - ray.origin;  // p at t = 1
      RayCounters counters;
      const PatchHit hit = intersect_patch(arc, ray, s.intersect, counters);
      // The parametrisation is far from uniform (speed ratio k^2 along u), so leaf boxes do
      // not halve per level: the bound uses the diagonal of the hit's own leaf box.
      const double bound = 2.0 * hit.leaf_box.diagonal() + 4.0 * margin_of({arc}, s);
      if (!finite_hit(hit) || !hit.hit ||
          std::fabs(hit.t - 1.0) * glm::length(ray.direction) > bound) {
        ++bad;
      }
    }
    EXPECT_EQ(bad, 0) << "weight ratio " << k * k;
  }
}

// Knots inserted up to full multiplicity (order) do not change the surface (Oslo
// refinement, classic, exact up to rounding): the refined sphere must answer like it.
TEST_P(Geometry, FullMultiplicityInteriorKnots) {
  RBSIM_STRESS_SETTINGS(s, fast_settings());
  s.intersect.hit = HitPolicy::nearest;
  const Vec3 c(0.0);
  std::vector<RationalPatch> refined;
  for (const RationalPatch& p : make_sphere(c, 1.0)) {
    std::vector<double> t = p.knots_u;
    for (double x : {0.1, 0.1, 0.1, 0.6, 0.6}) t.push_back(x);
    std::sort(t.begin(), t.end());
    RationalPatch q = p;
    q.count_u = static_cast<int>(t.size()) - p.order_u;
    q.knots_u = t;
    q.points.assign(static_cast<std::size_t>(q.count_u) * q.count_v, HPoint(0.0));
    SubdivisionOptions classic;
    classic.oslo = OsloVariant::classic;
    for (int j = 0; j < p.count_v; ++j) {
      std::vector<HPoint> out;
      std::vector<double> out_f;
      oslo_refine(p.order_u, p.knots_u, &p.points[static_cast<std::size_t>(j)], nullptr,
                  p.count_v, t, classic, out, out_f);
      for (int i = 0; i < q.count_u; ++i) q.at(i, j) = out[static_cast<std::size_t>(i)];
    }
    validate(q);
    refined.push_back(std::move(q));
  }
  check_sphere(refined, c, 1.0, s, 400, 24);
}

// Degenerate patches: a zero-area patch (all points equal), a collapsed row and a
// collapsed column (triangles), a patch folded onto a line. Every random ray must give a
// finite answer; hits must lie on the (degenerate) surface's box.
TEST_P(Geometry, DegeneratePatchesGiveFiniteAnswers) {
  RBSIM_STRESS_SETTINGS(s, fast_settings());
  const Vec3 a(0.0), b(1.0, 0.0, 0.0), c2(0.0, 1.0, 0.0), d(1.0, 1.0, 0.2);
  std::vector<RationalPatch> patches;
  for (const auto& quad : std::vector<std::array<Vec3, 4>>{
           {a, a, a, a}, {a, a, c2, d}, {a, b, a, d}, {a, b, 0.5 * b, 2.0 * b}}) {
    for (RationalPatch& p : make_bilinear(quad[0], quad[1], quad[2], quad[3])) {
      patches.push_back(std::move(p));
    }
  }
  for (const Vec3& apex : {Vec3(0.0, 0.0, 1.0)}) {
    for (RationalPatch& p : make_cone(Vec3(0.0), apex, 1.0, 1.0)) patches.push_back(p);
  }
  int non_finite = 0, hits = 0;
  std::mt19937_64 rng(31);
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const Box box = box_of(patches[k]);
    const Vec3 mid = 0.5 * (box.lo + box.hi);
    for (int i = 0; i < 300; ++i) {
      Ray ray;
      ray.origin = mid + 4.0 * unit_vector(rng);
      ray.direction = mid + 0.3 * unit_vector(rng) - ray.origin;
      if (i == 0) ray.direction = mid - ray.origin;  // straight at the (collapsed) centre
      RayCounters counters;
      const PatchHit h = intersect_patch(patches[k], ray, s.intersect, counters);
      if (!finite_hit(h)) ++non_finite;
      if (h.hit) {
        ++hits;
        const Vec3 p = ray.at(h.t);
        const double slack = box.diagonal() + 1e-6;
        EXPECT_LE(glm::length(glm::max(box.lo - p, p - box.hi)), slack + 1.0) << "patch " << k;
      }
    }
  }
  EXPECT_EQ(non_finite, 0);
  EXPECT_GT(hits, 0);
}

// Grazing and tangent rays: rays tangent to a unit sphere (impact parameter exactly 1),
// and rays within 1e-12..1e-3 of tangency on either side, and rays along a cylinder's
// ruling (in its surface). Either answer is allowed near a silhouette; it must be finite,
// and a reported hit must lie within the bound of the surface.
TEST_P(Geometry, GrazingAndTangentRaysAreFinite) {
  RBSIM_STRESS_SETTINGS(s, fast_settings());
  s.intersect.hit = HitPolicy::nearest;
  const std::vector<RationalPatch> sphere = make_sphere(Vec3(0.0), 1.0);
  const std::vector<RationalPatch> cylinder =
      make_cylinder(Vec3(0.0), Vec3(0.0, 0.0, 1.0), 1.0, 2.0);
  Scene scene;
  scene.add_shape(ShapeKind::sphere, sphere);
  const double bound = 2.0 * leaf_diagonal(sphere, s.intersect.max_depth) + 4.0 * margin_of(sphere, s);
  std::mt19937_64 rng(41);
  int non_finite = 0, off = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 n = unit_vector(rng);
    Vec3 t = glm::cross(n, unit_vector(rng));
    t /= glm::length(t);
    const double eps = i % 4 == 0 ? 0.0 : std::pow(10.0, -12.0 + 9.0 * (i % 97) / 96.0) * (i % 2 ? 1 : -1);
    Ray ray;
    ray.origin = (1.0 + eps) * n - 3.0 * t;
    ray.direction = t;
    RayCounters counters;
    const SceneHit h = intersect_scene(scene, ray, s.intersect, counters);
    if (!finite_hit(h)) ++non_finite;
    if (h.hit && std::fabs(glm::length(h.point) - 1.0) > bound) ++off;
  }
  for (int i = 0; i < 500; ++i) {
    const double phi = 2.0 * M_PI * i / 500.0;
    Ray ray;
    ray.origin = Vec3(std::cos(phi), std::sin(phi), -1.0);
    ray.direction = Vec3(0.0, 0.0, 1.0);  // along a ruling, in the surface
    RayCounters counters;
    const PatchHit h = intersect_patch(cylinder.front(), ray, s.intersect, counters);
    if (!finite_hit(h)) ++non_finite;
  }
  EXPECT_EQ(non_finite, 0);
  EXPECT_EQ(off, 0) << "bound " << bound;
}

// Secondary rays: starting on the surface (t_min = 0) or inside the sphere. From inside,
// the ray must hit the far wall (exit point) within the bound; from the surface, the
// nearest hit is the origin itself or the exit point, both on the surface.
TEST_P(Geometry, RaysStartingOnOrInsideTheSurface) {
  RBSIM_STRESS_SETTINGS(s, fast_settings());
  s.intersect.hit = HitPolicy::nearest;
  const Vec3 c(0.2, 0.1, -0.1);
  const std::vector<RationalPatch> sphere = make_sphere(c, 1.0);
  Scene scene;
  scene.add_shape(ShapeKind::sphere, sphere);
  const double bound = 2.0 * leaf_diagonal(sphere, s.intersect.max_depth) + 4.0 * margin_of(sphere, s);
  std::mt19937_64 rng(51);
  int non_finite = 0, misses = 0, off = 0;
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    Ray ray;
    const bool on_surface = i % 2 == 1;
    ray.origin = c + (on_surface ? 1.0 : 0.95 * (i % 7) / 6.0) * unit_vector(rng);
    ray.direction = unit_vector(rng);
    RayCounters counters;
    const SceneHit h = intersect_scene(scene, ray, s.intersect, counters);
    if (!finite_hit(h)) ++non_finite;
    if (!h.hit) {
      ++misses;
      continue;
    }
    const double dist = std::fabs(glm::length(h.point - c) - 1.0);
    worst = std::max(worst, dist);
    if (dist > bound) ++off;
    if (!on_surface && std::fabs(h.t - sphere_t(ray, c, 1.0)) > bound) ++off;
  }
  EXPECT_EQ(non_finite, 0);
  EXPECT_EQ(misses, 0);
  EXPECT_EQ(off, 0) << "worst " << worst << ", bound " << bound;
}

// Scenes scaled by 1e-15 .. 1e15 (and translated by 10 radii): the relative error must
// not depend on the scale; fixed point pre-scales the scene (number.h ScenePrescale).
TEST_P(Geometry, ScaledScenesFrom1e15To1e_15) {
  RBSIM_STRESS_SETTINGS(s, fast_settings());
  s.intersect.hit = HitPolicy::nearest;
  for (double scale : {1e-15, 1e-8, 1.0, 1e8, 1e15}) {
    SCOPED_TRACE("scale " + std::to_string(scale));
    const Vec3 c = Vec3(10.0, -3.0, 2.0) * scale;
    check_sphere(make_sphere(c, scale), c, scale, s, 200, 61);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, Geometry, ::testing::ValuesIn(stress_formats()), format_name);

}  // namespace
}  // namespace rbsim::stress
