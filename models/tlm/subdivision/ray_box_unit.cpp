#include "tlm/subdivision/ray_box_unit.h"

namespace rbsim::tlm {

void RayBoxUnit::b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  RayBoxRequest& r = sim::request_of<RayBoxRequest>(trans);
  arith_.watch(r.tester->format);  // the ray's tester carries the run's format
  arith_.begin();
  assign_hit(r.hit, r.tester->test(*r.box));
  arith_.add();
  r.cycles = params_.cycles;
  account(r.cycles, delay);
  if (r.hit.hit) ++hits_;
  trans.set_response_status(::tlm::TLM_OK_RESPONSE);
}

}  // namespace rbsim::tlm
