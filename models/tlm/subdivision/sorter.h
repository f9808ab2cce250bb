// Sorter (Fig. 4 sort_subpatches): orders the hit subpatches of one subdivision by box
// entry t_near, nearest first, ties in quadrant-digit order: the golden model's
// sort_hit_quadrants (intersect.h). A 4-input sorting network has 5 compare-exchange
// stages' worth of comparators; the unit is timed as 5 compares whatever the hit count.
#pragma once

#include <array>
#include <cstdint>


#include "config/arch_params.h"
#include "golden/box.h"
#include "golden/intersect.h"
#include "sim/resources.h"
#include "sim/target_unit.h"

namespace rbsim::tlm {

struct SortRequest {
  RayBoxHit hits[4];              // by quadrant digit
  std::array<int, 4> order{};     // out: digits of the hits, nearest first
  int count = 0;                  // out: number of hits
  std::int64_t cycles = 0;        // out
};

inline constexpr int kSortCompares = 5;

class Sorter : public sim::TargetUnit<SorterParams> {
 public:
  using TargetUnit::TargetUnit;
  // The 4-input network's five compare-exchanges on t_near, four keys with their 2-bit
  // quadrant digits.
  static constexpr sim::Resources resources() { return {0, 0, 0, kSortCompares, 4, 4 * 2}; }

 private:
  void b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) override;
  sim::stats::Scalar sorted_{stats_, "sorted", "count", "hit subpatches ordered"};
};

}  // namespace rbsim::tlm
