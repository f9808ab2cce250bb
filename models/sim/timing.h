// How the chip model is timed, and which of its rays leave busy traces: options of a
// simulation run, not of the architecture (no YAML keys; the caller sets them).
#pragma once

#include <string>

namespace rbsim::sim {

// LT: every unit operation annotates its latency on the caller's local time (a quantum
// keeper turns it into simulated time); AT: the units run as concurrent processes.
enum class TimingMode { lt, at };
const char* to_string(TimingMode mode);

// Busy-interval traces of the units (sim/busy_trace.h) for the first rays of a session.
struct TraceOptions {
  std::string json_path;  // Chrome/Perfetto trace-event JSON; empty: none
  std::string vcd_path;   // VCD of one busy signal per unit; empty: none
  int first_rays = 0;     // the session's first rays (over all jobs) that are traced
  bool enabled() const { return first_rays > 0 && (!json_path.empty() || !vcd_path.empty()); }
};

}  // namespace rbsim::sim
