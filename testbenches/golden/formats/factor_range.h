// Measurement of the Fig. 6 factor range and of the subdivision error against depth, per
// number format and remedy (docs/numerics.md): descends random quadrant paths of a root
// patch in the format under test and in the fp64 reference side by side.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "golden/intersect.h"
#include "golden/number.h"
#include "golden/patch.h"
#include "golden/subdivide.h"

namespace rbsim::testing {

struct LevelStats {
  double f_log2_min = HUGE_VAL;  // over every factor a triangle produced at this level
  double f_log2_max = -HUGE_VAL;
  long f_zero = 0;               // factors that underflowed to zero (or became non-finite)
  long events = 0;               // arith_events() at this level (overflow, underflow, invalid)
  double error = 0.0;            // max |P - P_ref| over the subpatches' Cartesian points
};

// Cartesian distance of two nets of the same shape (inf when a point is not finite).
inline double net_distance(const RationalPatch& a, const RationalPatch& b) {
  double worst = 0.0;
  for (int i = 0; i < a.count_u; ++i) {
    for (int j = 0; j < a.count_v; ++j) {
      const Vec3 d = a.cartesian(i, j) - b.cartesian(i, j);
      const double e = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
      worst = std::isfinite(e) ? std::max(worst, e) : HUGE_VAL;
    }
  }
  return worst;
}

// `paths` random quadrant paths of `depth` levels; level d (1-based) is the subdivision
// producing depth d. stage_division divides the carried factors every path_length levels,
// as intersect_patch does.
inline std::vector<LevelStats> measure_levels(const RationalPatch& root,
                                              const SubdivisionOptions& options, int depth,
                                              int paths, unsigned seed, int path_length = 4) {
  std::vector<LevelStats> stats(static_cast<std::size_t>(depth) + 1);
  SubdivisionOptions ref_options;  // fp64, modified Oslo, no postponement
  ref_options.skip_bezier = false;  // the Oslo reference for every patch
  std::mt19937 rng(seed);
  RationalPatch cur, next, ref, ref_next, scratch, divided;
  for (int p = 0; p < paths; ++p) {
    cur = root;
    ref = root;
    for (int d = 1; d <= depth; ++d) {
      const int digit = static_cast<int>(rng() % 4u);
      LevelStats& s = stats[static_cast<std::size_t>(d)];
      SubdivisionWork w;
      w.track_factors = true;
      const ArithEvents before = arith_events();
      const RationalPatch* in = &cur;
      if (uses_stage_division(options.arith.remedy) && d > 1 &&
          (d - 1) % path_length == 0) {
        divide_factors(cur, divided, options, &w);
        in = &divided;
      }
      subpatch_of(*in, digit, next, scratch, options, &w);
      subpatch_of(ref, digit, ref_next, scratch, ref_options);
      s.events += arith_events().total() - before.total();
      s.f_log2_min = std::min(s.f_log2_min, w.f_log2_min);
      s.f_log2_max = std::max(s.f_log2_max, w.f_log2_max);
      s.f_zero += w.f_zero;
      s.error = std::max(s.error, net_distance(next, ref_next));
      std::swap(cur, next);
      std::swap(ref, ref_next);
    }
  }
  return stats;
}

// First level with a range event or a zero factor, or 0 when none up to the depth.
inline int first_failure(const std::vector<LevelStats>& stats) {
  for (std::size_t d = 1; d < stats.size(); ++d) {
    if (stats[d].events > 0 || stats[d].f_zero > 0) return static_cast<int>(d);
  }
  return 0;
}

}  // namespace rbsim::testing
