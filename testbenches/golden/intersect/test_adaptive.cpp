// skip.adaptive_depth (ray cones) and the early-exit counters in intersect_patch: a ray
// without a cone is untouched, a cone stops the traversal above max_depth with a hit that
// Newton still puts on the exact surface, both algorithms agree bit for bit, and a box
// that holds the ray's origin never stops.
#include <cmath>
#include <cstring>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "golden/intersect.h"
#include "golden/shapes.h"

namespace rbsim {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The counters both algorithms share (bisections and stack traffic differ by design: the
// staged one restores popped subpatches).
bool same_counters(const RayCounters& a, const RayCounters& b) {
  return a.nodes == b.nodes && a.leaves == b.leaves && a.box_tests == b.box_tests &&
         a.adaptive_stops == b.adaptive_stops &&
         a.adaptive_levels_skipped == b.adaptive_levels_skipped &&
         a.adaptive_declined == b.adaptive_declined && a.early_exits == b.early_exits &&
         a.early_exit_entries == b.early_exit_entries && a.newton_fallbacks == b.newton_fallbacks;
}

// Rays from (0, -5, z) towards the unit sphere's front, over a small fan of directions.
std::vector<Ray> fan(double cone_width, double cone_spread) {
  std::vector<Ray> rays;
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      Ray r;
      r.origin = Vec3(0.0, -5.0, 0.0);
      r.direction = glm::normalize(Vec3(-0.15 + 0.0375 * i, 1.0, -0.15 + 0.0375 * j));
      r.cone_width = cone_width;
      r.cone_spread = cone_spread;
      rays.push_back(r);
    }
  }
  return rays;
}

struct Totals {
  RayCounters counters;
  std::vector<PatchHit> hits;  // nearest over the sphere's patches, per ray
};

Totals trace(const std::vector<RationalPatch>& patches, const std::vector<Ray>& rays,
             const IntersectParams& params) {
  Totals out;
  for (const Ray& ray : rays) out.hits.push_back(nearest_patch_hit(patches, ray, params, out.counters));
  return out;
}

TEST(AdaptiveDepth, RaysWithoutAConeAreBitIdenticalWithTheSwitchOnOrOff) {
  const std::vector<RationalPatch> sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams on, off;
  on.max_depth = off.max_depth = 10;
  off.adaptive_depth = false;
  const Totals a = trace(sphere, fan(0.0, 0.0), on);
  const Totals b = trace(sphere, fan(0.0, 0.0), off);
  ASSERT_EQ(a.hits.size(), b.hits.size());
  for (std::size_t i = 0; i < a.hits.size(); ++i) {
    ASSERT_EQ(a.hits[i].hit, b.hits[i].hit);
    EXPECT_TRUE(same_bits(a.hits[i].t, b.hits[i].t)) << i;
  }
  EXPECT_TRUE(same_counters(a.counters, b.counters));
  EXPECT_EQ(a.counters.adaptive_stops, 0);
}

TEST(AdaptiveDepth, AConeStopsAboveMaxDepthAndNewtonKeepsTheHitExact) {
  const std::vector<RationalPatch> sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  params.max_depth = 12;
  // A 320x240 frame's pixel at 40° field of view: 2·tan(20°)/240 rad.
  const double spread = 2.0 * std::tan(20.0 * 3.14159265358979323846 / 180.0) / 240.0;
  const Totals full = trace(sphere, fan(0.0, 0.0), params);
  const Totals cone = trace(sphere, fan(0.0, spread), params);
  int hits = 0;
  ASSERT_EQ(full.hits.size(), cone.hits.size());
  for (std::size_t i = 0; i < full.hits.size(); ++i) {
    ASSERT_EQ(full.hits[i].hit, cone.hits[i].hit) << i;
    if (!full.hits[i].hit) continue;
    ++hits;
    // Both are converged Newton solutions of the same crossing.
    EXPECT_NEAR(cone.hits[i].t, full.hits[i].t, 1e-9) << i;
    EXPECT_LT(cone.hits[i].depth, params.max_depth) << i;
  }
  EXPECT_GT(hits, 70);  // the fan's corners pass beside the sphere
  EXPECT_GT(cone.counters.adaptive_stops, hits / 2);
  EXPECT_GE(cone.counters.adaptive_levels_skipped, cone.counters.adaptive_stops);
  // Measured: 1066 of 1296 nodes (the footprint is ~0.01 at the sphere, 2^-7 of a patch).
  EXPECT_LT(cone.counters.nodes, full.counters.nodes * 9 / 10);
}

TEST(AdaptiveDepth, RecursiveAndStagedAgreeBitForBit) {
  const std::vector<RationalPatch> sphere = make_sphere(Vec3(0.0), 1.0);
  for (HitPolicy policy : {HitPolicy::nearest, HitPolicy::first, HitPolicy::any}) {
    for (LeafEstimate leaf : {LeafEstimate::newton, LeafEstimate::box}) {
      IntersectParams rec, staged;
      rec.max_depth = staged.max_depth = 11;
      rec.hit = staged.hit = policy;
      rec.leaf = staged.leaf = leaf;
      rec.algorithm = Traversal::recursive;
      staged.algorithm = Traversal::staged;
      staged.path_length = 3;
      const Totals a = trace(sphere, fan(0.01, 0.004), rec);
      const Totals b = trace(sphere, fan(0.01, 0.004), staged);
      for (std::size_t i = 0; i < a.hits.size(); ++i) {
        ASSERT_EQ(a.hits[i].hit, b.hits[i].hit);
        EXPECT_TRUE(same_bits(a.hits[i].t, b.hits[i].t)) << i;
        EXPECT_EQ(a.hits[i].depth, b.hits[i].depth) << i;
      }
      EXPECT_TRUE(same_counters(a.counters, b.counters))
          << "policy " << static_cast<int>(policy) << " leaf " << static_cast<int>(leaf);
      EXPECT_GT(a.counters.adaptive_stops, 0);
      if (policy != HitPolicy::nearest) {
        // A hit ends the traversal with siblings still pending.
        EXPECT_GT(a.counters.early_exits, 0);
        EXPECT_GE(a.counters.early_exit_entries, a.counters.early_exits);
      } else {
        EXPECT_EQ(a.counters.early_exits, 0);
      }
    }
  }
}

TEST(AdaptiveDepth, BoxEstimateStopsWithinTheFootprint) {
  const std::vector<RationalPatch> sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  params.max_depth = 12;
  params.leaf = LeafEstimate::box;
  const double width = 0.02;
  const Totals full = trace(sphere, fan(0.0, 0.0), params);
  const Totals cone = trace(sphere, fan(width, 0.0), params);
  for (std::size_t i = 0; i < full.hits.size(); ++i) {
    ASSERT_EQ(full.hits[i].hit, cone.hits[i].hit) << i;
    if (!full.hits[i].hit) continue;
    // The leaf box's diagonal is below the cone width, and the box t_near underestimates
    // the crossing by at most that diagonal (|d| = 1).
    EXPECT_LT(cone.hits[i].leaf_box.diagonal(), width);
    EXPECT_NEAR(cone.hits[i].t, full.hits[i].t, width) << i;
  }
  EXPECT_GT(cone.counters.adaptive_stops, 0);
  EXPECT_LT(cone.counters.nodes, full.counters.nodes);
}

TEST(AdaptiveDepth, ABoxHoldingTheOriginNeverStops) {
  // A ray starting on the sphere (a secondary ray's origin) with a huge cone: every box
  // on the way down holds the origin (t_near clamps to t_min), so the box estimate would
  // report a hit at t = 0 if such a box could stop.
  const std::vector<RationalPatch> sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams params;
  params.max_depth = 8;
  params.leaf = LeafEstimate::box;
  params.hit = HitPolicy::any;
  Ray r;
  r.origin = Vec3(0.0, -1.0, 0.0);  // on the surface
  r.direction = Vec3(0.0, -1.0, 0.0);  // leaving it along the outward normal
  r.cone_width = 100.0;
  RayCounters c;
  for (const RationalPatch& p : sphere) {
    const PatchHit h = intersect_patch(p, r, params, c);
    if (h.hit) {
      // Only full-depth leaves at the origin may answer (the boundary case the renderer's
      // offsets exist for), never a coarse box.
      EXPECT_EQ(h.depth, params.max_depth);
    }
  }
  EXPECT_EQ(c.adaptive_stops, 0);
}

TEST(AdaptiveDepth, NewtonFailureDeclinesTheStopAndTheSubtreeTriesNoMore) {
  // Rays tangent to the sphere's 45° meridian, 1e-5 .. 1e-2 outside it: the coarse boxes
  // overlap them (the control points bulge beyond the surface), but the surface is not
  // there, so Newton cannot converge, every stop is declined and the traversal is the one
  // without a cone: the same answers (misses, or at the nearest offsets the full-depth box
  // fallback's hit) and the same nodes.
  const std::vector<RationalPatch> sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams on, off;
  on.max_depth = off.max_depth = 10;
  off.adaptive_depth = false;
  const Vec3 n = glm::normalize(Vec3(-1.0, -1.0, 0.0)), t = glm::normalize(Vec3(1.0, -1.0, 0.0));
  std::vector<Ray> rays;
  for (double offset : {1e-5, 1e-4, 1e-3, 1e-2}) {
    for (int k = 0; k < 4; ++k) {
      Ray r;
      r.origin = (1.0 + offset) * n - 5.0 * t + Vec3(0.0, 0.0, 0.02 * k);
      r.direction = t;
      r.cone_spread = 0.01;
      rays.push_back(r);
    }
  }
  const Totals a = trace(sphere, rays, on);
  const Totals b = trace(sphere, rays, off);
  for (std::size_t i = 0; i < a.hits.size(); ++i) {
    ASSERT_EQ(a.hits[i].hit, b.hits[i].hit) << i;
    if (a.hits[i].hit) {
      EXPECT_TRUE(same_bits(a.hits[i].t, b.hits[i].t)) << i;
    }
  }
  EXPECT_EQ(a.counters.nodes, b.counters.nodes);
  EXPECT_GT(a.counters.adaptive_declined, 0);
  EXPECT_EQ(a.counters.adaptive_stops, 0);
}

TEST(AdaptiveDepth, FixedPointScalesTheConeWithTheScene) {
  // The fixed-point pre-scaling moves the origin to the root box entry and scales the
  // scene: the cone must scale with it, so the stops are those of fp64 at the same depth.
  const std::vector<RationalPatch> sphere = make_sphere(Vec3(0.0), 1.0);
  IntersectParams fp64, fixed;
  fp64.max_depth = fixed.max_depth = 12;
  fixed.subdivision.arith.format = NumberFormat::fixed;
  fixed.subdivision.arith.remedy = FactorRemedy::both;
  const Totals a = trace(sphere, fan(0.0, 0.003), fp64);
  const Totals b = trace(sphere, fan(0.0, 0.003), fixed);
  ASSERT_GT(a.counters.adaptive_stops, 0);
  EXPECT_GT(b.counters.adaptive_stops, 0);
  for (std::size_t i = 0; i < a.hits.size(); ++i) {
    ASSERT_EQ(a.hits[i].hit, b.hits[i].hit) << i;
    if (!a.hits[i].hit) continue;
    EXPECT_NEAR(a.hits[i].t, b.hits[i].t, 1e-6) << i;
    EXPECT_NEAR(a.hits[i].depth, b.hits[i].depth, 1) << i;
  }
}

}  // namespace
}  // namespace rbsim
