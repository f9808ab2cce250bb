// UnitArbiter (issue 22, arch.subdivision.unit_sharing shared): N identical units (the
// pool's box units, or its ray-box units) granted to the quadrant lanes of P PEs, one
// lane per unit at a time. Round robin over the PEs: of the lanes waiting when a unit is
// free, the first PE after the last one granted wins (its lanes in quadrant order). The
// requests and releases of one evaluation phase are served together one delta later, so
// the grants do not depend on the order in which the kernel runs the lanes (the host
// bus's DeltaArbiter rule). A grant takes `latency` cycles, the unit held meanwhile.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <systemc>

#include "sim/stats.h"

namespace rbsim::tlm {

class UnitArbiter {
 public:
  // `lanes` lanes per requester (PE); lane l of PE p is requester slot p * lanes + l.
  UnitArbiter(const std::string& path, int units, int pes, int lanes, sc_core::sc_time clock_period,
              int latency_cycles);
  // From the lane's SC_THREAD: waits for a unit and the grant's latency; returns the unit.
  int acquire(int pe, int lane);
  void release(int unit);
  // Ran by one SC_THREAD of the owner (sc_spawn'd before sc_start): serves the requests.
  void serve_process();
  const sim::stats::Group& stats() const { return stats_; }

 private:
  struct Request {
    int slot;
    int unit = -1;
    sc_core::sc_time posted;
  };
  void serve();

  int pes_, lanes_;
  sc_core::sc_time clock_period_;
  sc_core::sc_time latency_;
  std::vector<bool> busy_;
  std::vector<Request*> waiting_;
  std::vector<sc_core::sc_event> granted_;  // one per slot
  int next_pe_ = 0;  // round robin: the PE served first at the next grant
  sc_core::sc_event serve_;

  sim::stats::Group stats_;
  sim::stats::Scalar grants_{stats_, "grants", "count", "units granted to quadrant lanes"};
  sim::stats::Scalar contended_{stats_, "contended_grants", "count",
                                "grants a lane waited for (no unit free when it asked)"};
  sim::stats::Scalar wait_{stats_, "wait_cycles", "cycle",
                           "lane-cycles from request to grant, the grant's latency included"};
};

}  // namespace rbsim::tlm
