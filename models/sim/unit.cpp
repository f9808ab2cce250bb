#include "sim/unit.h"

namespace rbsim::sim {

const char* to_string(TimingMode mode) { return mode == TimingMode::lt ? "lt" : "at"; }

PayloadPool PayloadPool::pool_;

::tlm::tlm_generic_payload* PayloadPool::grow() {
  owned_.push_back(std::make_unique<::tlm::tlm_generic_payload>());
  return owned_.back().get();
}

Unit::Unit(sc_core::sc_module_name name, sc_core::sc_time clock_period)
    : sc_core::sc_module(name), clock_period_(clock_period), stats_(this->name()) {
  for (std::size_t i = 0; i < cycle_times_.size(); ++i)
    cycle_times_[i] = clock_period_ * static_cast<double>(i);
  // Utilization's denominator: the simulated cycles at this unit's clock (the chip's units
  // share one clock, so whichever unit sets it last sets the same function).
  const sc_core::sc_time period = clock_period_;
  stats::Registry::global().set_clock([period] { return sc_core::sc_time_stamp() / period; });
}

void Unit::attach_trace(BusyTrace* trace, int pid, const bool* gate) {
  trace_ = trace;
  gate_ = gate;
  track_ = trace ? trace->add_track(name(), pid) : -1;
}

}  // namespace rbsim::sim
