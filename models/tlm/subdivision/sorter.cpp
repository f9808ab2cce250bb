#include "tlm/subdivision/sorter.h"

namespace rbsim::tlm {

void Sorter::b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  SortRequest& r = sim::request_of<SortRequest>(trans);
  r.count = sort_hit_quadrants(r.hits, r.order);
  r.cycles = static_cast<std::int64_t>(kSortCompares) * params_.cycles_per_compare;
  account(r.cycles, delay);
  sorted_ += r.count;
  trans.set_response_status(::tlm::TLM_OK_RESPONSE);
}

}  // namespace rbsim::tlm
