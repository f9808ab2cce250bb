// The leaf step against an independent truth at growing max_depth (the generated 16x16 net
// and the IGES lens): per depth, Newton's failures, the leaves decided as misses, and the
// error of the hits on rays that clearly hit (a crossing away from the net's boundary at a
// stated incidence, so neither a silhouette nor a rim decides the answer).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "golden/intersect.h"
#include "golden/leaf.h"
#include "golden/patch.h"
#include "golden/ray.h"

namespace rbsim::testing {

struct SweepTruth {
  bool hit = false;
  double t = 0.0;      // nearest crossing, t in units of |d|
  bool clear = false;  // a clear hit (see the file comment); the error is measured there
};

struct SweepRow {
  int depth = 0;
  long rays = 0, hits = 0;
  long fallback_leaves = 0, fallback_rays = 0;  // leaves where Newton failed, their rays
  long rejected_leaves = 0;                     // of those, decided as misses
  long clear = 0;                               // clear hits
  long clear_unconverged = 0;                   // clear hits not answered by Newton
  long clear_off_1e9 = 0, clear_off_1e12 = 0;   // clear hits off by more than x · size
  long clear_lost = 0;                          // clear hits answered as misses
  long false_hits = 0;                          // hits where the truth has none
  double worst_clear = 0.0;                     // max |Δ point| / size over clear hits
  double worst_distance = 0.0;                  // max distance of a hit from the surface / size
  long far_hits = 0;                            // hits farther than leaf_hit_tolerance
};

// Distance of a hit point from the exact surface, or an upper bound: its distance from the
// surface point of patch `patch` at the hit's (u, v), evaluated independently.
using SurfaceDistance = std::function<double(const Vec3&, std::size_t patch, double u, double v)>;

inline SweepRow sweep_depth(const std::vector<RationalPatch>& patches,
                            const std::vector<Ray>& rays, const std::vector<SweepTruth>& truth,
                            int depth, double size, const SurfaceDistance& distance) {
  IntersectParams params;
  params.max_depth = depth;
  params.hit = HitPolicy::nearest;
  params.leaf = LeafEstimate::newton;
  SweepRow row;
  row.depth = depth;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    const Ray& ray = rays[r];
    RayCounters c;
    PatchHit best;
    std::size_t best_patch = 0;
    for (std::size_t k = 0; k < patches.size(); ++k) {
      const PatchHit h = intersect_patch(patches[k], ray, params, c);
      if (h.hit && (!best.hit || h.t < best.t)) best = h, best_patch = k;
    }
    ++row.rays;
    row.hits += best.hit;
    row.fallback_leaves += c.newton_fallbacks;
    row.fallback_rays += c.newton_fallbacks > 0;
    row.rejected_leaves += c.newton_rejections;
    const SweepTruth& tr = truth[r];
    if (best.hit && !tr.hit) ++row.false_hits;
    if (best.hit) {
      const Vec3 x = ray.at(best.t);
      const double d = distance(x, best_patch, best.u, best.v);
      row.worst_distance = std::max(row.worst_distance, d / size);
      row.far_hits += d > leaf_hit_tolerance(params, best.leaf_box.diagonal(), ray, best.t, x) +
                              8.0 * std::numeric_limits<double>::epsilon() * glm::length(x);
    }
    if (!tr.clear) continue;
    ++row.clear;
    if (!best.hit) {
      ++row.clear_lost;
      continue;
    }
    row.clear_unconverged += !best.newton_converged;
    const double err =
        std::abs(best.t - tr.t) * std::sqrt(glm::dot(ray.direction, ray.direction)) / size;
    row.worst_clear = std::max(row.worst_clear, err);
    row.clear_off_1e9 += err > 1e-9;
    row.clear_off_1e12 += err > 1e-12;
  }
  return row;
}

inline std::string sweep_header() {
  return "| max_depth | hits | newton_fallbacks (rays) | newton_rejections | clearly-hit rays "
         "answered by a fallback | clearly-hit off by > 1e-9 / > 1e-12 of the size | worst "
         "hit-point error / size | worst hit distance from the surface / size | hits farther "
         "than the tolerance |\n|---|---|---|---|---|---|---|---|---|\n";
}

inline std::string sweep_line(const SweepRow& r) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "| %d | %ld | %ld (%ld) | %ld | %ld | %ld / %ld (of %ld) | %.2g | %.2g | %ld |\n",
                r.depth, r.hits, r.fallback_leaves, r.fallback_rays, r.rejected_leaves,
                r.clear_unconverged, r.clear_off_1e9, r.clear_off_1e12, r.clear, r.worst_clear,
                r.worst_distance, r.far_hits);
  return buf;
}

// Sweeps max_depth from `first` to `last` by `step`, checking at every depth what the leaf
// step promises: each clear hit found, answered by a converged Newton and within 1e-12 of
// the size of the truth; no hit where the truth has none, none farther than
// leaf_hit_tolerance from the surface. Returns the table (sweep_header, sweep_line).
inline std::string expect_exact_at_any_depth(const std::vector<RationalPatch>& patches,
                                             const std::vector<Ray>& rays,
                                             const std::vector<SweepTruth>& truth, double size,
                                             const SurfaceDistance& distance, int first,
                                             int last, int step) {
  std::string table = sweep_header();
  for (int depth = first; depth <= last; depth += step) {
    const SweepRow row = sweep_depth(patches, rays, truth, depth, size, distance);
    table += sweep_line(row);
    EXPECT_EQ(row.clear_unconverged, 0) << "depth " << depth;
    EXPECT_EQ(row.clear_lost, 0) << "depth " << depth;
    EXPECT_LE(row.worst_clear, 1e-12) << "depth " << depth;
    EXPECT_EQ(row.false_hits, 0) << "depth " << depth;
    EXPECT_EQ(row.far_hits, 0) << "depth " << depth;
  }
  return table;
}

}  // namespace rbsim::testing
