// Subdivide-and-intersect: Fig. 3 (recursive) and Fig. 4 (staged) must return
// bit-identical hits for every ray, policy, leaf estimate, path length and depth; the
// staged counters must describe a consistent stack machine.
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "golden/intersect.h"
#include "ray_sampling.h"
#include "golden/shapes.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

using testing::RaySampler;
using testing::box_of_all;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

::testing::AssertionResult identical(const PatchHit& a, const PatchHit& b) {
  if (a.hit != b.hit) return ::testing::AssertionFailure() << "hit " << a.hit << " vs " << b.hit;
  if (!a.hit) return ::testing::AssertionSuccess();
  if (!same_bits(a.t, b.t) || !same_bits(a.u, b.u) || !same_bits(a.v, b.v) ||
      a.depth != b.depth || a.newton_converged != b.newton_converged ||
      a.leaf_box.lo != b.leaf_box.lo || a.leaf_box.hi != b.leaf_box.hi) {
    return ::testing::AssertionFailure()
           << "t " << a.t << " vs " << b.t << ", u " << a.u << " vs " << b.u << ", v " << a.v
           << " vs " << b.v << ", depth " << a.depth << " vs " << b.depth;
  }
  return ::testing::AssertionSuccess();
}

std::vector<RationalPatch> random_rational_patches(unsigned seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  std::uniform_real_distribution<double> weight(0.3, 3.0);
  std::uniform_int_distribution<int> order(2, 4);
  std::uniform_int_distribution<int> extra(0, 3);
  std::vector<RationalPatch> patches;
  for (int p = 0; p < count; ++p) {
    const int ku = order(rng), kv = order(rng);
    const int nu = ku + extra(rng), nv = kv + extra(rng);
    std::vector<std::vector<glm::dvec4>> net(static_cast<std::size_t>(nu));
    for (int i = 0; i < nu; ++i) {
      for (int j = 0; j < nv; ++j) {
        // A wavy height field over a grid keeps the patch a surface (not a tangle) while
        // weights make it genuinely rational.
        net[static_cast<std::size_t>(i)].emplace_back(
            (i - 0.5 * (nu - 1)) / nu * 2.0 + 0.2 * coord(rng),
            (j - 0.5 * (nv - 1)) / nv * 2.0 + 0.2 * coord(rng), 0.5 * coord(rng), weight(rng));
      }
    }
    patches.push_back(make_patch(ku, kv, clamped_uniform_knots(nu, ku),
                                 clamped_uniform_knots(nv, kv), net));
  }
  return patches;
}

struct Sweep {
  int rays = 0;
  int hits = 0;
  int configs = 0;
  std::int64_t resubdivisions_pl_gt1 = 0;
  int straight_descents = 0;
};

// Every policy x leaf estimate x path length 1..6 x max depth 0..max_depth, a few rays
// each (different rays per configuration), recursive vs staged.
Sweep sweep(const std::vector<RationalPatch>& patches, unsigned seed, int rays_per_config,
            int max_depth, SubdivisionOptions options = {}) {
  // One sampler per patch, aimed at that patch's box: small patches (the teapot's) would
  // otherwise see mostly misses.
  std::vector<RaySampler> samplers;
  for (std::size_t i = 0; i < patches.size(); ++i) {
    samplers.emplace_back(box_of(patches[i]), seed + 1000u * static_cast<unsigned>(i));
  }
  Sweep s;
  for (HitPolicy hit : {HitPolicy::first, HitPolicy::nearest, HitPolicy::any}) {
    for (LeafEstimate leaf : {LeafEstimate::box, LeafEstimate::newton}) {
      for (int depth = 0; depth <= max_depth; ++depth) {
        for (int pl = 1; pl <= 6; ++pl) {
          ++s.configs;
          IntersectParams params;
          params.hit = hit;
          params.leaf = leaf;
          params.max_depth = depth;
          params.path_length = pl;
          params.subdivision = options;
          for (int r = 0; r < rays_per_config; ++r) {
            const std::size_t pi = static_cast<std::size_t>(s.rays) % patches.size();
            const Ray ray = samplers[pi].next();
            const RationalPatch& patch = patches[pi];
            RayCounters rc, sc;
            params.algorithm = Traversal::recursive;
            const PatchHit a = intersect_patch(patch, ray, params, rc);
            params.algorithm = Traversal::staged;
            const PatchHit b = intersect_patch(patch, ray, params, sc);
            ++s.rays;
            s.hits += a.hit;
            EXPECT_TRUE(identical(a, b)) << "policy " << static_cast<int>(hit) << " leaf "
                                         << static_cast<int>(leaf) << " depth " << depth
                                         << " pl " << pl << " patch " << pi;
            // Same visit order: same nodes, leaves, box tests and Newton outcomes.
            EXPECT_EQ(rc.nodes, sc.nodes);
            EXPECT_EQ(rc.leaves, sc.leaves);
            EXPECT_EQ(rc.box_tests, sc.box_tests);
            EXPECT_EQ(rc.newton_fallbacks, sc.newton_fallbacks);
            EXPECT_EQ(rc.bisections, 3 * rc.nodes);
            EXPECT_EQ(sc.bisections, 3 * sc.nodes + 2 * sc.resubdivisions);
            EXPECT_EQ(rc.resubdivisions, 0);
            EXPECT_EQ(rc.cp_pushes + rc.path_pushes, 0);
            // Every subdivided node tests four boxes, plus the root box.
            EXPECT_EQ(sc.box_tests, 1 + 4 * sc.nodes);
            EXPECT_LE(sc.cp_max_depth, depth / pl + 1);
            EXPECT_LE(sc.path_max_depth, 3 * depth + 1);
            if (hit == HitPolicy::nearest) {
              EXPECT_EQ(sc.path_pushes, sc.path_pops);
              EXPECT_EQ(sc.cp_pushes, sc.cp_pops);
            }
            EXPECT_EQ(rc.newton_rejections, sc.newton_rejections);
            // first/any end at the first leaf that is a hit (leaves decided as misses by
            // the surface do not end them).
            if (hit != HitPolicy::nearest && a.hit) {
              EXPECT_EQ(rc.leaves, 1 + rc.newton_rejections);
            }
            // A straight descent never backtracks: every popped child is still in the
            // subdivision unit's output registers, so nothing is resubdivided.
            if (a.hit && sc.nodes == depth && hit != HitPolicy::nearest) {
              EXPECT_EQ(sc.resubdivisions, 0);
              ++s.straight_descents;
            }
            if (pl > 1) s.resubdivisions_pl_gt1 += sc.resubdivisions;
          }
        }
      }
    }
  }
  return s;
}

TEST(IntersectStaged, MatchesRecursiveOnTeapot) {
  const Sweep s = sweep(teapot(), 1, 12, 12);
  EXPECT_GT(s.hits, s.rays / 10);
  EXPECT_GT(s.resubdivisions_pl_gt1, 0);
  EXPECT_GT(s.straight_descents, 100);
  std::printf("teapot: %d configs, %d rays, %d hits, %d straight descents\n", s.configs, s.rays,
              s.hits, s.straight_descents);
}

TEST(IntersectStaged, MatchesRecursiveOnSphere) {
  const Sweep s = sweep(make_sphere(Vec3(0.1, -0.2, 0.3), 1.5), 2, 8, 12);
  EXPECT_GT(s.hits, s.rays / 4);
  EXPECT_GT(s.resubdivisions_pl_gt1, 0);
}

TEST(IntersectStaged, MatchesRecursiveOnTorus) {
  const Sweep s = sweep(make_torus(Vec3(0.0), Vec3(0.3, 0.2, 1.0), 2.0, 0.5), 3, 8, 12);
  EXPECT_GT(s.hits, s.rays / 10);
  EXPECT_GT(s.resubdivisions_pl_gt1, 0);
}

TEST(IntersectStaged, MatchesRecursiveOnRandomRationalPatches) {
  const Sweep s = sweep(random_rational_patches(4, 8), 4, 8, 12);
  EXPECT_GT(s.hits, s.rays / 10);
  EXPECT_GT(s.resubdivisions_pl_gt1, 0);
}

TEST(IntersectStaged, MatchesRecursiveWithClassicOsloAndPostponedDivision) {
  SubdivisionOptions classic;
  classic.oslo = OsloVariant::classic;
  SubdivisionOptions postponed;
  postponed.oslo = OsloVariant::modified;
  postponed.postpone_division = true;
  const auto patches = random_rational_patches(5, 4);
  EXPECT_GT(sweep(patches, 5, 2, 8, classic).hits, 0);
  EXPECT_GT(sweep(patches, 6, 2, 8, postponed).hits, 0);
}

Ray ray_from(Vec3 origin, Vec3 direction = Vec3(0.0, 0.0, 1.0)) {
  Ray ray;
  ray.origin = origin;
  ray.direction = direction;
  return ray;
}

struct PolicyRun {
  PatchHit first, nearest, any;
  RayCounters first_c, nearest_c, any_c;
};

PolicyRun run_policies(const RationalPatch& patch, const Ray& ray, IntersectParams params) {
  PolicyRun r;
  params.hit = HitPolicy::first;
  r.first = intersect_patch(patch, ray, params, r.first_c);
  params.hit = HitPolicy::nearest;
  r.nearest = intersect_patch(patch, ray, params, r.nearest_c);
  params.hit = HitPolicy::any;
  r.any = intersect_patch(patch, ray, params, r.any_c);
  return r;
}

TEST(IntersectPolicies, NearestNeverFartherThanFirstAndAnyMatchesFirst) {
  const auto patches = teapot();
  RaySampler sampler(box_of_all(patches), 7);
  int first_not_nearest = 0, hits = 0;
  for (int r = 0; r < 400; ++r) {
    const Ray ray = sampler.next();
    for (const RationalPatch& patch : patches) {
      IntersectParams params;
      params.max_depth = 8;
      params.leaf = r % 2 ? LeafEstimate::box : LeafEstimate::newton;
      const PolicyRun run = run_policies(patch, ray, params);
      ASSERT_EQ(run.first.hit, run.nearest.hit);
      ASSERT_EQ(run.first.hit, run.any.hit);
      if (!run.first.hit) continue;
      ++hits;
      EXPECT_LE(run.nearest.t, run.first.t);
      EXPECT_TRUE(identical(run.first, run.any));  // same traversal today
      EXPECT_GE(run.nearest_c.leaves, run.first_c.leaves);
      first_not_nearest += run.nearest.t < run.first.t;
    }
  }
  EXPECT_GT(hits, 100);
  std::printf("teapot patch hits %d, first farther than nearest %d\n", hits, first_not_nearest);
}

TEST(IntersectPolicies, OcclusionIsAny) {
  // skip.any_hit's shadow rays: the same traversal and leaf decisions as `any` (hit or
  // miss, t, u, v, counters); only the scene query leaves the normal out.
  const auto patches = teapot();
  RaySampler sampler(box_of_all(patches), 11);
  int hits = 0;
  for (int r = 0; r < 200; ++r) {
    const Ray ray = sampler.next();
    for (const RationalPatch& patch : patches) {
      IntersectParams params;
      params.max_depth = 8;
      params.hit = HitPolicy::any;
      RayCounters any_c, occ_c;
      const PatchHit any = intersect_patch(patch, ray, params, any_c);
      params.hit = HitPolicy::occlusion;
      const PatchHit occ = intersect_patch(patch, ray, params, occ_c);
      EXPECT_TRUE(identical(any, occ));
      EXPECT_EQ(occ_c.nodes, any_c.nodes);
      EXPECT_EQ(occ_c.box_tests, any_c.box_tests);
      EXPECT_EQ(occ_c.path_pops, any_c.path_pops);
      EXPECT_EQ(occ_c.newton_fallbacks, any_c.newton_fallbacks);
      hits += occ.hit;
    }
  }
  EXPECT_GT(hits, 50);
}

TEST(IntersectPolicies, NearestFindsBothSidesOfASphere) {
  // From inside the sphere the only hit is the exit; from outside, the near side: the
  // sorted traversal and pruning must never return the far side.
  const auto sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  params.max_depth = 10;
  Ray ray = ray_from(Vec3(0.05, 0.02, -3.0));
  RayCounters c;
  PatchHit h = intersect_patch(sphere[0], ray, params, c);
  ASSERT_TRUE(h.hit);
  EXPECT_TRUE(h.newton_converged);
  EXPECT_NEAR(h.t, 3.0 - std::sqrt(1.0 - 0.05 * 0.05 - 0.02 * 0.02), 1e-12);
  ray.origin = Vec3(0.05, 0.02, 0.0);
  h = intersect_patch(sphere[0], ray, params, c);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, std::sqrt(1.0 - 0.05 * 0.05 - 0.02 * 0.02), 1e-12);
}

TEST(IntersectPolicies, FirstVisitsNearestBoxFirst) {
  // From above, the north hemisphere's boxes are entered first although its quadrants
  // have the larger digits (v high): unsorted traversal would return the south side.
  const auto sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  params.max_depth = 10;
  params.hit = HitPolicy::first;
  for (Traversal algorithm : {Traversal::recursive, Traversal::staged}) {
    params.algorithm = algorithm;
    const Ray ray = ray_from(Vec3(0.3, 0.1, 3.0), Vec3(0.0, 0.0, -1.0));
    RayCounters c;
    const PatchHit h = intersect_patch(sphere[0], ray, params, c);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 3.0 - std::sqrt(1.0 - 0.3 * 0.3 - 0.1 * 0.1), 1e-12);
    EXPECT_EQ(c.leaves, 1);
  }
}

TEST(IntersectLeaf, BoxEstimateIsLeafCentreAndBoxEntry) {
  const auto sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  params.max_depth = 6;
  params.leaf = LeafEstimate::box;
  const Ray ray = ray_from(Vec3(0.3, 0.1, -3.0));
  RayCounters c;
  const PatchHit h = intersect_patch(sphere[0], ray, params, c);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.depth, 6);
  EXPECT_FALSE(h.newton_converged);
  const RayBoxHit entry = RayBoxTester(ray).test(h.leaf_box);
  EXPECT_EQ(h.t, entry.t_near);
  // The centre of a depth-6 cell: (u - u_min) / du * 64 is an odd multiple of 1/2.
  const double du = (sphere[0].u_max() - sphere[0].u_min()) / 64.0;
  const double cell = (h.u - sphere[0].u_min()) / du;
  EXPECT_DOUBLE_EQ(cell - std::floor(cell), 0.5);
}

TEST(IntersectLeaf, NewtonFallsBackOutsideTheRay) {
  // t_max before the surface: boxes are clipped away, so no hit at all.
  const auto sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  params.max_depth = 8;
  Ray ray = ray_from(Vec3(0.3, 0.1, -3.0));
  ray.t_max = 1.0;
  RayCounters c;
  EXPECT_FALSE(intersect_patch(sphere[0], ray, params, c).hit);
  // Zero Newton iterations: Newton never converges, so every leaf is decided by the
  // closest approach (leaf.h), which finds the crossing itself.
  ray.t_max = std::numeric_limits<double>::infinity();
  params.newton_iterations = 0;
  params.hit = HitPolicy::first;
  c = RayCounters{};
  const PatchHit h = intersect_patch(sphere[0], ray, params, c);
  ASSERT_TRUE(h.hit);
  EXPECT_FALSE(h.newton_converged);
  EXPECT_EQ(c.newton_fallbacks, c.leaves);
  EXPECT_EQ(c.newton_rejections, c.leaves - 1);
  EXPECT_NEAR(h.t, 3.0 - std::sqrt(1.0 - 0.3 * 0.3 - 0.1 * 0.1), 1e-12);
}

TEST(IntersectRoot, DepthZeroIsTheRootBox) {
  const auto sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  params.max_depth = 0;
  params.leaf = LeafEstimate::box;
  Ray ray = ray_from(Vec3(0.99, 0.99, -3.0));  // inside the root box, outside the sphere
  RayCounters c;
  const PatchHit h = intersect_patch(sphere[0], ray, params, c);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(c.box_tests, 1);
  EXPECT_EQ(c.nodes, 0);
  EXPECT_EQ(c.leaves, 1);
  EXPECT_DOUBLE_EQ(h.t, 2.0);
  ray.origin = Vec3(1.5, 0.0, -3.0);  // misses the root box: nothing else is tested
  c = RayCounters{};
  EXPECT_FALSE(intersect_patch(sphere[0], ray, params, c).hit);
  EXPECT_EQ(c.box_tests, 1);
  EXPECT_EQ(c.patches_tested, 1);
}

TEST(IntersectParamsCheck, RejectsBadPathLengthAndDepth) {
  const auto sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  RayCounters c;
  params.path_length = 0;
  EXPECT_THROW(intersect_patch(sphere[0], Ray{}, params, c), std::invalid_argument);
  params.path_length = 33;
  EXPECT_THROW(intersect_patch(sphere[0], Ray{}, params, c), std::invalid_argument);
  params.path_length = 4;
  params.max_depth = -1;
  EXPECT_THROW(intersect_patch(sphere[0], Ray{}, params, c), std::invalid_argument);
}

// Delegates to the golden kernels and counts every unit operation, as the SystemC
// Controller's datapath would see them.
class CountingUnits : public Units {
 public:
  KernelPath do_subdivide(const RationalPatch& p, Quad& out) override {
    ++subdivides;
    return Units::do_subdivide(p, out);
  }
  KernelPath do_restore(const RationalPatch& p, int digit, RationalPatch& out) override {
    ++restores;
    return Units::do_restore(p, digit, out);
  }
  RayBoxHit do_box_test(const RationalPatch& p, const RayBoxTester& t) override {
    ++box_tests;  // the default do_test_quad calls it per quadrant
    return Units::do_box_test(p, t);
  }
  void on_cp_push(const RationalPatch& p) override {
    ++cp_pushes;
    last_cp_points = p.points.size();
  }
  void on_cp_pop() override { ++cp_pops; }
  void on_path_push() override { ++path_pushes; }
  void on_path_pop() override { ++path_pops; }

  std::int64_t subdivides = 0, restores = 0, box_tests = 0;
  std::int64_t cp_pushes = 0, cp_pops = 0, path_pushes = 0, path_pops = 0;
  std::size_t last_cp_points = 0;
};

TEST(IntersectDatapath, HooksSeeEveryUnitOperation) {
  const auto patches = teapot();
  IntersectParams params;
  params.max_depth = 9;
  params.path_length = 3;
  int hits = 0;
  std::int64_t restores = 0;
  for (int r = 0; r < 200; ++r) {
    const RationalPatch& patch = patches[static_cast<std::size_t>(r) % patches.size()];
    const Ray ray = RaySampler(box_of(patch), 9u + static_cast<unsigned>(r)).next();
    CountingUnits dp;
    dp.options = params.subdivision;
    RayCounters c, golden_c;
    const PatchHit h = intersect_patch(patch, ray, params, c, &dp);
    const PatchHit g = intersect_patch(patch, ray, params, golden_c);
    EXPECT_TRUE(identical(h, g));
    hits += h.hit;
    EXPECT_EQ(dp.subdivides, c.nodes);
    EXPECT_EQ(dp.restores, c.resubdivisions);
    EXPECT_EQ(dp.box_tests, c.box_tests);
    EXPECT_EQ(dp.cp_pushes, c.cp_pushes);
    EXPECT_EQ(dp.cp_pops, c.cp_pops);
    EXPECT_EQ(dp.path_pushes, c.path_pushes);
    EXPECT_EQ(dp.path_pops, c.path_pops);
    EXPECT_EQ(c.patches_tested, 1);
    if (dp.cp_pushes > 0) {
      EXPECT_EQ(dp.last_cp_points, patch.points.size());
    }
    restores += dp.restores;
  }
  EXPECT_GT(hits, 10);
  EXPECT_GT(restores, 0);
}

TEST(IntersectCounters, SumAddsCountsAndKeepsMaximumDepths) {
  RayCounters a, b;
  a.nodes = 3;
  a.cp_max_depth = 4;
  a.path_max_depth = 2;
  a.patches_tested = 1;
  b.nodes = 5;
  b.cp_max_depth = 1;
  b.path_max_depth = 9;
  b.patches_tested = 1;
  a += b;
  EXPECT_EQ(a.nodes, 8);
  EXPECT_EQ(a.patches_tested, 2);
  EXPECT_EQ(a.cp_max_depth, 4);
  EXPECT_EQ(a.path_max_depth, 9);
}

}  // namespace
}  // namespace rbsim
