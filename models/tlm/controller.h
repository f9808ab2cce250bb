// Controller (Fig. 7): the subdivision-in-stages state machine of Fig. 4. Its SC_THREAD
// runs the golden staged algorithm (intersect_scene / intersect_patch of the golden model)
// with a TimedUnits whose every call is a timed transaction to the SubdivisionUnit or
// a stack, so the control flow cannot diverge from the golden model and the results are
// bit-identical by construction. LT: delays accumulate in a tlm_quantumkeeper.
//
// The golden scene query interleaves host software (patch order, early exit) with the
// chip's algorithm, so the same thread also plays the host: for every root patch the
// HostDriver writes the patch and ray registers and starts the chip, which then reads its
// operands back from the HostInterface (checked equal to the host's patch); at the end of
// a ray the chip posts the result registers and the host reads them.
#pragma once

#include <cstdint>
#include <vector>

#include <systemc>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include "config/arch_params.h"
#include "tlm/stacks/control_point_stack.h"
#include "tlm/host_driver.h"
#include "tlm/host_interface.h"
#include "engine/trace_result.h"
#include "golden/intersect.h"
#include "tlm/stacks/path_stack.h"
#include "scene/query.h"
#include "sim/stats.h"
#include "tlm/subdivision/subdivision_unit.h"

namespace rbsim::tlm {

class SubdivisionPool;

class Controller : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(Controller);
  Controller(sc_core::sc_module_name name, const ControllerParams& params,
             sc_core::sc_time clock_period);

  // Everything the Controller reaches, it reaches through these (Fig. 7's wires).
  sim::UnitSocket<Controller> subdivision;
  sc_core::sc_port<ControlPointStackIf> cp_stack;
  sc_core::sc_port<PathStackIf> path_stack;
  sc_core::sc_port<HostDriverIf> host;            // the host software it plays (see above)
  sc_core::sc_port<ChipRegistersIf> registers;    // its bank of the HostInterface

  // The work of one simulation, given before sc_start. The stacks are sized from it, their
  // numbers in params.subdivision.arith's format (EntryNumbers::bytes_of bytes each).
  void set_job(const Scene& scene, const std::vector<Ray>& rays, const IntersectParams& params);
  const std::vector<TraceResult>& results() const { return results_; }
  // Host-side culling of the scene query (default: QueryOptions{}); set with set_job.
  void set_query_options(const QueryOptions& options) { query_ = options; }
  // Multi-batch sessions (ChipSession, chip_session.h): once enabled, the thread waits on
  // batch_event() after a job instead of ending; sc_start() returns by event starvation
  // while it waits, and set_job + batch_event().notify(SC_ZERO_TIME) + sc_start() runs the
  // next batch, so one elaboration serves every batch of a frame.
  void enable_batches() { batches_ = true; }
  sc_core::sc_event& batch_event() { return batch_event_; }
  const sim::stats::Group& stats() const { return stats_; }

  // Intersection unit `index` of `count` (before sc_start): the host sends it rays index,
  // index + count, ... of every job (round-robin, deterministic); results() holds those in
  // that order. Its registers are bank `index` of the shared HostInterface.
  void set_unit(int index, int count);
  // arch.dispatch: static deals as above; dynamic takes each next ray from the host
  // interface's shared queue when this unit is idle (results() then holds the rays it took,
  // ray_indices() which they are).
  void set_dispatch(Dispatch dispatch) { dispatch_ = dispatch; }
  // arch.subdivision.structure pool or tree: each root patch's traversal runs on its PEs
  // (the root box test still on this unit's SubdivisionUnit, PE 0); null: the stages.
  void set_pool(SubdivisionPool* pool) { pool_ = pool; }
  const std::vector<std::size_t>& ray_indices() const { return ray_indices_; }
  int unit() const { return unit_; }
  int units() const { return units_; }
  // LT synchronises at the quantum; AT after every operation (the units' processes run
  // concurrently and the Controller waits for their results).
  void set_timing(TimingMode mode) { mode_ = mode; }
  // Busy traces are recorded while this unit works on one of the session's first
  // `first_rays` rays (counted over all jobs).
  void set_traced_rays(int first_rays) { traced_rays_ = first_rays; }
  const bool* tracing() const { return &tracing_; }

 private:
  class TimedUnits;
  void run();
  void run_batch();

  ControllerParams params_;
  sc_core::sc_time clock_period_;
  tlm_utils::tlm_quantumkeeper qk_;
  const Scene* scene_ = nullptr;
  const std::vector<Ray>* rays_ = nullptr;
  IntersectParams intersect_;
  std::vector<TraceResult> results_;
  std::vector<std::size_t> ray_indices_;  // the job's ray each result answers
  Dispatch dispatch_ = Dispatch::by_index;
  SubdivisionPool* pool_ = nullptr;
  int unit_ = 0;
  int units_ = 1;
  TimingMode mode_ = TimingMode::lt;
  int traced_rays_ = 0;
  bool tracing_ = false;
  std::size_t rays_before_ = 0;  // rays of earlier jobs (trace window)
  QueryOptions query_;
  bool batches_ = false;
  sc_core::sc_event batch_event_;

  sim::stats::Group stats_;
  sim::stats::Scalar rays_done_{stats_, "rays", "count", "rays processed"};
  sim::stats::Scalar patches_{stats_, "patches", "count", "root patches sent to the chip"};
  sim::stats::Scalar host_candidates_{stats_, "host_candidates", "count",
                                 "(ray, patch) pairs the host query sent (equals patches)"};
  sim::stats::Scalar state_transitions_{stats_, "state_transitions", "count",
                                   "Fig. 4 state-machine steps (one per unit request)"};
  sim::stats::Scalar ray_cycles_{stats_, "ray_cycles", "cycle", "cycles of all rays summed (not the frame's elapsed time)"};
  sim::stats::Histogram cycles_per_ray_{stats_, "cycles_per_ray", "cycle", "cycles per ray", 1000, 50};
  sim::stats::Formula mean_cycles_{stats_, "mean_cycles_per_ray", "cycle", "ray_cycles / rays",
                                   sim::stats::per_ray_rule()};
};

}  // namespace rbsim::tlm
