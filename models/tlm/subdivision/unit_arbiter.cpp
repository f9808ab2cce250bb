#include "tlm/subdivision/unit_arbiter.h"

#include <algorithm>

namespace rbsim::tlm {

UnitArbiter::UnitArbiter(const std::string& path, int units, int pes, int lanes,
                         sc_core::sc_time clock_period, int latency_cycles)
    : pes_(pes),
      lanes_(lanes),
      clock_period_(clock_period),
      latency_(clock_period * static_cast<double>(latency_cycles)),
      busy_(static_cast<std::size_t>(units), false),
      granted_(static_cast<std::size_t>(pes * lanes)),
      stats_(path) {}

int UnitArbiter::acquire(int pe, int lane) {
  Request r{pe * lanes_ + lane, -1, sc_core::sc_time_stamp()};
  waiting_.push_back(&r);
  serve_.notify(sc_core::SC_ZERO_TIME);
  while (r.unit < 0) sc_core::wait(granted_[static_cast<std::size_t>(r.slot)]);
  if (latency_ > sc_core::SC_ZERO_TIME) sc_core::wait(latency_);
  wait_ += static_cast<std::int64_t>((sc_core::sc_time_stamp() - r.posted) / clock_period_ + 0.5);
  return r.unit;
}

void UnitArbiter::release(int unit) {
  busy_[static_cast<std::size_t>(unit)] = false;
  serve_.notify(sc_core::SC_ZERO_TIME);
}

void UnitArbiter::serve_process() {
  for (;;) {
    sc_core::wait(serve_);
    serve();
  }
}

void UnitArbiter::serve() {
  // Round robin from next_pe_: the waiting lane whose PE comes first after it (then the
  // lowest lane), each grant moving the pointer past its PE; units in index order.
  const auto rank = [this](const Request* r) {
    return ((r->slot / lanes_ - next_pe_ + pes_) % pes_) * lanes_ + r->slot % lanes_;
  };
  for (std::size_t u = 0; u < busy_.size() && !waiting_.empty(); ++u) {
    if (busy_[u]) continue;
    const auto first = std::min_element(waiting_.begin(), waiting_.end(),
                                        [&](const Request* a, const Request* b) { return rank(a) < rank(b); });
    Request* r = *first;
    waiting_.erase(first);
    busy_[u] = true;
    r->unit = static_cast<int>(u);
    ++grants_;
    if (r->posted < sc_core::sc_time_stamp()) ++contended_;
    next_pe_ = (r->slot / lanes_ + 1) % pes_;
    granted_[static_cast<std::size_t>(r->slot)].notify();
  }
}

}  // namespace rbsim::tlm
