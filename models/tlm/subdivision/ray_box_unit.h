// RayBoxUnit (Fig. 7 "intersect with box"): the slab test of one box with the ray's
// precomputed reciprocal direction (golden RayBoxTester), one result per box.
#pragma once

#include <cstdint>


#include "config/arch_params.h"
#include "golden/box.h"
#include "sim/resources.h"
#include "sim/target_unit.h"

namespace rbsim::tlm {

struct RayBoxRequest {
  RayBoxRequest() = default;
  RayBoxRequest(const Box* box_, const RayBoxTester* tester_) : box(box_), tester(tester_) {}
  const Box* box = nullptr;
  const RayBoxTester* tester = nullptr;
  RayBoxHit hit;            // out
  std::int64_t cycles = 0;  // out
};

// Field by field: a struct copy of a hit just computed loads 16 bytes over the separate
// stores of `hit` and `t_near`, a store-forwarding stall (perf: a third of the unit's time).
inline void assign_hit(RayBoxHit& to, const RayBoxHit& from) {
  to.hit = from.hit;
  to.t_near = from.t_near;
  to.t_far = from.t_far;
}

class RayBoxUnit : public sim::TargetUnit<RayBoxUnitParams> {
 public:
  using TargetUnit::TargetUnit;
  // The slab test of box.h: (lo - o), (hi - o) per axis, times 1/d, min/max of each slab's
  // pair, t_near = max of three, t_far = min of three, t_near <= t_far (6 + 4 + 1
  // comparators); the box, the ray's origin and reciprocal direction, t_near and t_far.
  static constexpr sim::Resources resources() { return {6, 6, 0, 11, 6 + 6 + 2, 0}; }
  std::int64_t cycles() const { return params_.cycles; }

 private:
  void b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) override;
  sim::stats::Scalar hits_{stats_, "hits", "count", "boxes the ray enters"};
  sim::stats::ArithCounts arith_{stats_};
};

}  // namespace rbsim::tlm
