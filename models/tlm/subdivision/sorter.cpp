#include "tlm/subdivision/sorter.h"

namespace rbsim::tlm {

int sort_hits(const std::array<RayBoxHit, 4>& hits, std::array<int, 4>& order) {
  int n = 0;
  for (int digit = 0; digit < 4; ++digit) {
    if (!hits[static_cast<std::size_t>(digit)].hit) continue;
    int k = n++;
    // Strict comparison: an equal t_near stays behind the lower digit.
    while (k > 0 && hits[static_cast<std::size_t>(order[static_cast<std::size_t>(k - 1)])].t_near >
                        hits[static_cast<std::size_t>(digit)].t_near) {
      order[static_cast<std::size_t>(k)] = order[static_cast<std::size_t>(k - 1)];
      --k;
    }
    order[static_cast<std::size_t>(k)] = digit;
  }
  return n;
}

Sorter::Sorter(sc_core::sc_module_name name, const SorterParams& params,
               sc_core::sc_time clock_period)
    : sim::Unit(name, clock_period), target("target"), params_(params) {
  target.bind(*this);
}

void Sorter::b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  SortRequest& r = sim::request_of<SortRequest>(trans);
  r.count = sort_hits(r.hits, r.order);
  r.cycles = static_cast<std::int64_t>(kSortCompares) * params_.cycles_per_compare;
  account(r.cycles, delay);
  sorted_ += r.count;
  trans.set_response_status(::tlm::TLM_OK_RESPONSE);
}

}  // namespace rbsim::tlm
