// A bus or memory port that serves one access at a time (the host bus, the off-chip memory
// port of the stacks).
#pragma once

#include <algorithm>

#include <systemc>

#include "sim/timing.h"

namespace rbsim::sim {

class SerialPort {
 public:
  void set_timing(TimingMode mode) { mode_ = mode; }

  // One access of `duration`. LT: it adds to the caller's local time `delay`. AT: arriving
  // at now + delay, it starts then or when the previous access ends, whichever is later,
  // and `delay` becomes its end relative to now.
  void serve(sc_core::sc_time duration, sc_core::sc_time& delay) {
    if (mode_ == TimingMode::lt) {
      delay += duration;
      return;
    }
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    free_ = std::max(now + delay, free_) + duration;
    delay = free_ - now;
  }
  // An access granted now by an arbiter (either mode): its absolute end.
  sc_core::sc_time grant(sc_core::sc_time duration) {
    free_ = std::max(sc_core::sc_time_stamp(), free_) + duration;
    return free_;
  }

 private:
  TimingMode mode_ = TimingMode::lt;
  sc_core::sc_time free_;  // AT: when the last access ends
};

}  // namespace rbsim::sim
