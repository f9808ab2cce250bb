// Zero holes: rays aimed at points of closed surfaces (sphere, torus,
// teapot body), a third of them exactly at patch edges and a third at patch corners (interior
// knots and patch boundaries, where neighbouring patches meet), from outside along a
// direction within 60 degrees of the outward normal: away from the silhouette, so the
// segment from the origin to the aimed point crosses the surface transversally at that
// point.
//
// The aimed point p is at t = 1. A leaf box contains its subpatch (P4; in fp32 and fixed
// the boxes are grown by format_box_margin and rounded outward), so the leaf box holding p
// is reached and the nearest hit satisfies t <= 1 (up to the rounding of the slab test):
// any t > 1 + kSlack, or a miss, is a hole. For the sphere (convex: nothing in front of p)
// the error is also bounded from below: the box estimate is the t_near of a leaf box
// holding the hit, so |t - 1|·|d| <= leaf diagonal (+ the format's margin); the bound used
// is 2 leaf diagonals + 4 margins, and the hit point of every shape must lie within that
// distance of the exact surface (implicit equations of the sphere and torus).
//
// 10^6 rays per format, split by what each format traces fastest (ray_split): fp64 400k
// sphere, 300k torus, 300k teapot; fp32 and fixed fewer sphere rays (fp32 visits ~25x the
// nodes of fp64 at the sphere's pole rows, measured: docs/bench.md).
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>

#include "golden/evaluate.h"
#include "golden/shapes.h"
#include "stress_common.h"
#include "golden/teaset.h"

namespace rbsim::stress {
namespace {

// Rounding of t in the slab test of the ray-box unit, relative (fp32 boxes are rounded
// outward but t_near itself is an fp32 quotient; 2^-20 is 16 fp32 ulps).
double t_slack(const Settings& s) {
  return s.intersect.subdivision.arith.format == NumberFormat::fp32 ? std::ldexp(1.0, -20)
                                                                    : 1e-9;
}

// Distinct knot values inside a knot vector's domain (patch edges and interior knots).
std::vector<double> edge_values(const std::vector<double>& knots, int order, int count) {
  std::vector<double> out;
  for (int i = order - 1; i <= count; ++i) {
    if (out.empty() || knots[static_cast<std::size_t>(i)] != out.back()) {
      out.push_back(knots[static_cast<std::size_t>(i)]);
    }
  }
  return out;
}

// Distance of a point from the exact surface, or a negative value when unknown.
using SurfaceDistance = std::function<double(const Vec3&)>;

struct HoleReport {
  std::atomic<long> rays{0}, holes{0}, non_finite{0}, off_surface{0}, t_error{0};
  std::atomic<long> nodes{0}, leaves{0};
  std::mutex mutex;
  std::string first_failure;
  double worst_distance = 0.0;

  void fail(std::atomic<long>& counter, const std::string& what) {
    if (counter.fetch_add(1) == 0) {
      std::lock_guard<std::mutex> lock(mutex);
      if (first_failure.empty()) first_failure = what;
    }
  }
};

std::string describe(const Ray& r, const SceneHit& h) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "ray o=(%.17g,%.17g,%.17g) d=(%.17g,%.17g,%.17g): hit=%d t=%.17g patch=%d",
                r.origin.x, r.origin.y, r.origin.z, r.direction.x, r.direction.y,
                r.direction.z, h.hit ? 1 : 0, h.t, h.patch);
  return buf;
}

void run_hole_test(const std::vector<RationalPatch>& patches, ShapeKind kind, long full_rays,
                   unsigned seed, const Settings& s, bool convex,
                   const SurfaceDistance& distance, std::vector<std::size_t> aimed = {}) {
  if (aimed.empty()) {
    for (std::size_t k = 0; k < patches.size(); ++k) aimed.push_back(k);
  }
  const long n_rays = scaled_ray_count(full_rays);
  Scene scene;
  scene.add_shape(kind, patches);
  const double leaf = leaf_diagonal(patches, s.intersect.max_depth);
  double margin = 0.0;
  for (const RationalPatch& p : patches) {
    margin = std::max(margin, format_box_margin(p, s.intersect.subdivision, s.intersect.max_depth));
  }
  const double bound = 2.0 * leaf + 4.0 * margin;
  const double slack = t_slack(s);
  const double reach = 3.0 * scene.bounds.diagonal();
  HoleReport report;

  parallel_rays(n_rays, seed, [&](long i, std::mt19937_64& rng) {
    const std::size_t pi = aimed[static_cast<std::size_t>(rng() % aimed.size())];
    const RationalPatch& patch = patches[pi];
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double u = patch.u_min() + unit(rng) * (patch.u_max() - patch.u_min());
    double v = patch.v_min() + unit(rng) * (patch.v_max() - patch.v_min());
    // A third at an edge in u or v, a third at a corner (knot x knot).
    const long kind_of_point = i % 3;
    if (kind_of_point >= 1) {
      const auto eu = edge_values(patch.knots_u, patch.order_u, patch.count_u);
      const auto ev = edge_values(patch.knots_v, patch.order_v, patch.count_v);
      const bool corner = kind_of_point == 2;
      const bool along_u = rng() % 2 == 0;
      if (corner || along_u) u = eu[rng() % eu.size()];
      if (corner || !along_u) v = ev[rng() % ev.size()];
    }
    const SurfacePoint sp = evaluate(patch, u, v);
    // Direction within 60 degrees of the outward normal (cos >= 0.5).
    Vec3 w;
    do {
      w = unit_vector(rng);
    } while (glm::dot(w, sp.normal) < 0.5);
    Ray ray;
    ray.origin = sp.position + reach * w;
    ray.direction = -reach * w;  // p at t = 1
    RayCounters counters;
    const SceneHit h = intersect_scene(scene, ray, s.intersect, counters);
    report.rays.fetch_add(1);
    report.nodes.fetch_add(counters.nodes);
    report.leaves.fetch_add(counters.leaves);
    if (!finite_hit(h)) {
      report.fail(report.non_finite, "non-finite: " + describe(ray, h));
      return;
    }
    if (!h.hit || h.t > 1.0 + slack) {
      report.fail(report.holes, "hole: " + describe(ray, h));
      return;
    }
    const double d_len = reach;
    if (convex && (1.0 - h.t) * d_len > bound) {
      report.fail(report.t_error, "t error " + std::to_string((1.0 - h.t) * d_len) + " > " +
                                      std::to_string(bound) + ": " + describe(ray, h));
    }
    if (distance) {
      const double dist = distance(h.point);
      if (dist > bound) {
        report.fail(report.off_surface, "hit point " + std::to_string(dist) +
                                             " off the surface: " + describe(ray, h));
      }
      std::lock_guard<std::mutex> lock(report.mutex);
      report.worst_distance = std::max(report.worst_distance, dist);
    }
  });

  const double per_ray = 1.0 / static_cast<double>(std::max(1L, report.rays.load()));
  std::printf(
      "rays %ld, bound %.3g (leaf %.3g, margin %.3g), worst surface distance %.3g, "
      "nodes/ray %.1f, leaves/ray %.2f\n",
      report.rays.load(), bound, leaf, margin, report.worst_distance,
      static_cast<double>(report.nodes.load()) * per_ray,
      static_cast<double>(report.leaves.load()) * per_ray);
  EXPECT_EQ(report.rays.load(), n_rays);
  EXPECT_EQ(n_rays, full_rays) << "RBSIM_STRESS_FRACTION is set: a partial run";
  EXPECT_EQ(report.holes.load(), 0) << report.first_failure;
  EXPECT_EQ(report.non_finite.load(), 0) << report.first_failure;
  EXPECT_EQ(report.t_error.load(), 0) << report.first_failure;
  EXPECT_EQ(report.off_surface.load(), 0) << report.first_failure;
}

struct RaySplit {
  long sphere, torus, teapot;  // sum 10^6
};
RaySplit ray_split(const std::string& format) {
  if (format == "fp64") return {400000, 300000, 300000};
  if (format == "fixed_both") return {100000, 600000, 300000};
  return {50000, 600000, 350000};
}

// Nearest hit: the policy for which "t <= 1" is a theorem (see the file comment).
Settings hole_settings() {
  Settings s = fast_settings();
  s.intersect.hit = HitPolicy::nearest;
  return s;
}

class Holes : public ::testing::TestWithParam<FormatCase> {};

TEST_P(Holes, SphereEdgesAndCornersHaveNoHoles) {
  RBSIM_STRESS_SETTINGS(s, hole_settings());
  const Vec3 c(0.3, -0.2, 0.1);
  const double radius = 1.5;
  run_hole_test(make_sphere(c, radius), ShapeKind::sphere,
                ray_split(GetParam().name).sphere, 11, s, true,
                [&](const Vec3& p) { return std::fabs(glm::length(p - c) - radius); });
}

TEST_P(Holes, TorusEdgesAndCornersHaveNoHoles) {
  RBSIM_STRESS_SETTINGS(s, hole_settings());
  const double major = 1.3, minor = 0.5;
  run_hole_test(make_torus(Vec3(0.0), Vec3(0.0, 0.0, 1.0), major, minor), ShapeKind::torus,
                ray_split(GetParam().name).torus, 12, s, false, [&](const Vec3& p) {
                  const double rho = std::sqrt(p.x * p.x + p.y * p.y) - major;
                  return std::fabs(std::sqrt(rho * rho + p.z * p.z) - minor);
                });
}

TEST_P(Holes, TeapotEdgesAndCornersHaveNoHoles) {
  RBSIM_STRESS_SETTINGS(s, hole_settings());
  s.intersect.subdivision.skip_bezier = true;
  // Aimed at the body (patches 4..11) and the bottom (28..31), a closed surface together
  // with the rim; the whole teapot is traced. The rest has open boundaries: the lid's lower
  // edge (r 1.3) and the rim's inner edge (r 1.4) leave a gap at z = 2.4, the spout tip is
  // open, and a ray aimed exactly at an open boundary may pass beside it (a silhouette;
  // 37 of 300k fp64 rays did when all 32 patches were aimed at).
  std::vector<std::size_t> body;
  for (std::size_t k = 4; k <= 11; ++k) body.push_back(k);
  for (std::size_t k = 28; k <= 31; ++k) body.push_back(k);
  run_hole_test(teapot(), ShapeKind::teapot, ray_split(GetParam().name).teapot, 13, s, false,
                nullptr, body);
}

// The newton leaf (leaf.h) decides a leaf whose Newton fails by the surface, and may call it
// a miss: at seams and poles of closed surfaces that must never open a hole. fp64, nearest,
// the renderer's depth; hit points must also lie on the surface within the bound.
Settings newton_hole_settings() {
  Settings s = hole_settings();
  s.intersect.leaf = LeafEstimate::newton;
  s.intersect.max_depth = 12;
  return s;
}

TEST(HolesNewton, SphereEdgesAndCornersHaveNoHoles) {
  const Vec3 c(0.3, -0.2, 0.1);
  const double radius = 1.5;
  run_hole_test(make_sphere(c, radius), ShapeKind::sphere, 200000, 31, newton_hole_settings(),
                true, [&](const Vec3& p) { return std::fabs(glm::length(p - c) - radius); });
}

TEST(HolesNewton, TorusEdgesAndCornersHaveNoHoles) {
  const double major = 1.3, minor = 0.5;
  run_hole_test(make_torus(Vec3(0.0), Vec3(0.0, 0.0, 1.0), major, minor), ShapeKind::torus,
                200000, 32, newton_hole_settings(), false, [&](const Vec3& p) {
                  const double rho = std::sqrt(p.x * p.x + p.y * p.y) - major;
                  return std::fabs(std::sqrt(rho * rho + p.z * p.z) - minor);
                });
}

// Minimal reproduction of the first fixed-point hole the suite found (docs/bench.md "Known
// problems"): a ray through the sphere's u seam. fp64 reaches the leaf at u ~ 0.0005 with
// t = 0.9999985; fixed 12.40 at depth 10 loses that leaf and answers t = 1.0000023 at
// u ~ 0.9995 (depth 8 is still right).
// The cause: without unit knots the knot differences of a depth-10 subpatch are ~2^-11,
// so Fig. 6's factors keep ~18 of the 40 fraction bits, and the box margin assumed an lsb
// per step; format_box_margin now grows with 1/f in fixed point (docs/numerics.md).
TEST(HoleRepro, FixedPointKeepsTheLeafAtTheSphereSeam) {
  Settings s = hole_settings();
  const SettingRegistry& registry = settings_registry();
  if (registry.find("arith.format") == nullptr) GTEST_SKIP() << "arith.format not registered";
  registry.set(s, "arith.format", "fixed");
  registry.set(s, "arith.remedy", "stage_division");
  Scene scene;
  scene.add_shape(ShapeKind::sphere, make_sphere(Vec3(0.3, -0.2, 0.1), 1.5));
  Ray ray;
  ray.origin = Vec3(4.6491139741506053, 0.8619267641723396, -16.386325569151253);
  ray.direction = Vec3(-3.896966222088559, -1.0619267641723396, 15.056093975910063);
  RayCounters counters;
  const SceneHit h = intersect_scene(scene, ray, s.intersect, counters);
  ASSERT_TRUE(h.hit);
  EXPECT_LE(h.t, 1.0 + 1e-9) << "u " << h.u << " v " << h.v;
}

// The repro's setting over the sphere's edges and corners (the parameterised suite runs
// fixed point with remedy `both`): no holes with stage_division alone either.
TEST(HoleRepro, FixedPointStageDivisionSphereEdgesHaveNoHoles) {
  Settings s = hole_settings();
  settings_registry().set(s, "arith.format", "fixed");
  settings_registry().set(s, "arith.remedy", "stage_division");
  const Vec3 c(0.3, -0.2, 0.1);
  const double radius = 1.5;
  run_hole_test(make_sphere(c, radius), ShapeKind::sphere, 20000, 29, s, true,
                [&](const Vec3& p) { return std::fabs(glm::length(p - c) - radius); });
}

// The margin must stay a bound, not a balloon: the first 1/f margin also multiplied the u
// and v factors of unpostponed bisections, which grew the boxes past the leaves (72 s for
// 144 rays, 46 false hits on one sphere patch). Fixed + stage_division agrees with fp64.
TEST(HoleRepro, FixedPointStageDivisionAgreesWithFp64) {
  Settings fixed = hole_settings();
  fixed.intersect.leaf = LeafEstimate::newton;
  Settings fp64 = fixed;
  settings_registry().set(fixed, "arith.format", "fixed");
  settings_registry().set(fixed, "arith.remedy", "stage_division");
  Scene scene;
  scene.add_shape(ShapeKind::sphere, make_sphere(Vec3(0.3, -0.2, 0.1), 1.5));
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> jitter(-1.8, 1.8);
  int hits = 0;
  for (int i = 0; i < 400; ++i) {
    Ray ray;
    ray.origin = Vec3(0.3 + jitter(rng), -6.0, 0.1 + jitter(rng));
    ray.direction = Vec3(0.1 * jitter(rng), 1.0, 0.1 * jitter(rng));
    RayCounters c64, cfx;
    const SceneHit a = intersect_scene(scene, ray, fp64.intersect, c64);
    const SceneHit b = intersect_scene(scene, ray, fixed.intersect, cfx);
    ASSERT_EQ(a.hit, b.hit) << describe(ray, b);
    if (!a.hit) continue;
    ++hits;
    EXPECT_NEAR(a.t, b.t, 1e-6) << describe(ray, b);
    EXPECT_LE(cfx.nodes, 4 * c64.nodes + 64) << describe(ray, b);
  }
  EXPECT_GT(hits, 100);
}

// fp32 with unit knots is left out here: it answers like fp32 with stage division on these
// shapes (same nodes per ray, measured) and its 10^6 rays would double the suite's time;
// fixed with stage division alone has HoleRepro's 20 000 sphere edge and corner rays.
std::vector<FormatCase> hole_formats() {
  std::vector<FormatCase> out;
  for (const FormatCase& f : stress_formats()) {
    if (f.name != "fp32_unit" && f.name != "fixed_stage") out.push_back(f);
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Formats, Holes, ::testing::ValuesIn(hole_formats()), format_name);

}  // namespace
}  // namespace rbsim::stress
