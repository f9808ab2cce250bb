// BusyTrace: an optional recorder of when each unit is busy, for the first rays of a run
// (TraceOptions::first_rays), written as Chrome/Perfetto trace-event JSON (one track per
// unit: "ph":"X" events, ts/dur in simulated microseconds, pid = intersection unit, tid =
// track, names = module paths) and as a VCD of one sc_signal<bool> busy line per unit.
//
// Units report intervals in absolute simulated time, possibly ahead of sc_time_stamp()
// (LT's local time runs ahead by up to a quantum): the signal changes are queued on an
// sc_event_queue per track and applied by one SC_METHOD per track when their time comes.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "sim/timing.h"

namespace rbsim::sim {


class BusyTrace : public sc_core::sc_module {
 public:
  BusyTrace(sc_core::sc_module_name name, const TraceOptions& options);
  ~BusyTrace() override;

  // During elaboration: one track per unit; `pid` groups tracks by intersection unit.
  int add_track(const std::string& path, int pid);
  // [start, end) in absolute simulated time; zero-length intervals are dropped.
  void busy(int track, const sc_core::sc_time& start, const sc_core::sc_time& end);
  // Writes the JSON and closes the VCD (after sc_start). Throws std::runtime_error when a
  // file cannot be written.
  void finish();
  const TraceOptions& options() const { return options_; }
  std::size_t tracks() const { return tracks_.size(); }

 private:
  struct Interval {
    double start_us, end_us;
  };
  struct Track {
    std::string path;
    int pid = 0;
    std::vector<Interval> intervals;
    std::unique_ptr<sc_core::sc_signal<bool>> signal;
    std::unique_ptr<sc_core::sc_event_queue> wake;
    std::multimap<sc_core::sc_time, bool> changes;  // pending signal changes
  };
  void start_of_simulation() override;
  void apply(Track& t);

  TraceOptions options_;
  std::vector<std::unique_ptr<Track>> tracks_;
  sc_core::sc_trace_file* vcd_ = nullptr;
  bool finished_ = false;
};

}  // namespace rbsim::sim
