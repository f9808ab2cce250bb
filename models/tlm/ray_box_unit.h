// RayBoxUnit (Fig. 7 "intersect with box"): the slab test of one box with the ray's
// precomputed reciprocal direction (golden RayBoxTester), one result per box.
#pragma once

#include <cstdint>

#include <tlm_utils/simple_target_socket.h>

#include "arch_params.h"
#include "box.h"
#include "unit.h"

namespace rbsim::tlm {

struct RayBoxRequest {
  RayBoxRequest() = default;
  RayBoxRequest(const Box* box_, const RayBoxTester* tester_) : box(box_), tester(tester_) {}
  const Box* box = nullptr;
  const RayBoxTester* tester = nullptr;
  RayBoxHit hit;            // out
  std::int64_t cycles = 0;  // out
};

class RayBoxUnit : public Unit {
 public:
  RayBoxUnit(sc_core::sc_module_name name, const RayBoxUnitParams& params,
             sc_core::sc_time clock_period);
  tlm_utils::simple_target_socket<RayBoxUnit> target;
  std::int64_t cycles() const { return params_.cycles; }

 private:
  void b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
  RayBoxUnitParams params_;
  stats::Scalar hits_{stats_, "hits", "count", "boxes the ray enters"};
  stats::ArithCounts arith_{stats_};
};

}  // namespace rbsim::tlm
