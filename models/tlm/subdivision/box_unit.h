// BoxUnit (Fig. 7 "bounding box"): the axis-aligned box of a subpatch's Cartesian control
// points (golden box_of in the run's number format). Each point needs P = p.xyz / p.w on
// the divider, then a min/max compare per axis; with a pipelined divider one point enters
// per cycle. skip.polynomial: a patch whose weights are all 1 bypasses the divider (x / 1
// = x), so its points go straight to the comparator, one per cycle.
#pragma once

#include <cstdint>


#include "config/arch_params.h"
#include "golden/box.h"
#include "sim/resources.h"
#include "sim/target_unit.h"

namespace rbsim::tlm {

struct BoxRequest {
  BoxRequest() = default;
  explicit BoxRequest(const RationalPatch* patch_) : patch(patch_) {}
  const RationalPatch* patch = nullptr;
  Box box;                  // out
  std::int64_t cycles = 0;  // out
};

class BoxUnit : public sim::TargetUnit<BoxUnitParams> {
 public:
  using TargetUnit::TargetUnit;
  // P = p.xyz / p.w (three dividers: one point per cycle), min and max per axis (six
  // comparators), the point in and the box out (4 + 6 register numbers).
  static constexpr sim::Resources resources() { return {0, 0, 3, 6, 4 + 6, 0}; }
  // The run's number format and skip.polynomial (box_of(patch, format, polynomial)).
  void configure(const ArithFormat& format, bool polynomial);
  // Whether this patch passes the divider (box_divides).
  bool divides(const RationalPatch& patch) const { return box_divides(patch, polynomial_); }
  std::int64_t cycles_for(std::int64_t points, bool divides = true) const;
  // AT, per row of `points`: the first row fills the divider pipeline (one register read
  // without it); the rows of a box plus compare_cycles() add up to cycles_for(all points).
  std::int64_t row_cycles(std::int64_t points, bool first_row, bool divides = true) const;
  std::int64_t compare_cycles() const { return params_.compare_cycles; }

 private:
  void b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) override;
  ArithFormat format_;
  bool polynomial_ = false;
  sim::stats::Scalar points_{stats_, "points", "count", "control points boxed"};
  sim::stats::Scalar undivided_{stats_, "undivided_boxes", "count",
                           "boxes of weight-1 patches that bypassed the divider (skip.polynomial)"};
  sim::stats::Scalar saved_{stats_, "division_cycles_saved", "cycle",
                       "cycles the divider would have added to those boxes"};
  sim::stats::ArithCounts arith_{stats_};
};

}  // namespace rbsim::tlm
