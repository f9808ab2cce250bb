// SubdivisionUnit (Fig. 8 with the box and ray-box blocks of Fig. 7): three bisecting
// units (bisect_u, then bisect_v0 and bisect_v1 on the two u halves, in parallel), four
// box units and four ray-box units (one pair per quadrant, in parallel) and the sorter.
// arch.subdivision.box_units / ray_box_units 2 or 1 share them: quadrant q runs on unit
// q mod N, a unit's quadrants one after another in digit order (LT and AT alike).
// Every sub-unit sits behind its own socket (the arithmetic of every request runs through
// them, golden kernels), but the time of a subdivision or restore is its pipeline's:
//
// AT: concurrent processes linked by FIFOs of rows: bisect_u
// releases the rows of its halves one by one (low half first, row i at the fraction of the
// bisection's scheduled cycles its rows represent), each v unit starts on the first row of
// its half, each box unit accumulates min/max per row of its quadrant, each ray-box unit
// tests as soon as its box is complete, and the sort request waits for the four lanes.
// LT, and AT with skip.idle_units: the same rows replayed as a schedule (schedule_job)
// from the caller's (local) time, so both modes count the same cycles.
#pragma once

#include <array>
#include <cstdint>

#include <systemc>
#include <tlm_utils/simple_initiator_socket.h>

#include "config/arch_params.h"
#include "tlm/subdivision/bisecting_unit.h"
#include "tlm/subdivision/box_unit.h"
#include "tlm/subdivision/ray_box_unit.h"
#include "tlm/subdivision/sorter.h"
#include "sim/stats.h"
#include "sim/direct_target.h"

namespace rbsim::tlm {

// subdivide with lanes_elsewhere (a pool sharing its box and ray-box units): when each row
// of each u half left its v unit, in cycles from `origin` (the quadrants' rows are ready
// for the box units then).
struct BisectionSchedule {
  static constexpr std::size_t kRows = 64;  // at most kMaxKnots rows per half
  sc_core::sc_time origin;
  std::array<int, 2> rows{};  // rows of each u half (quadrants 2h, 2h + 1 have half h's)
  std::array<std::array<std::int64_t, kRows>, 2> v_row_end{};
  sc_core::sc_time row_ready(std::size_t half, int row, sc_core::sc_time clock_period) const {
    return origin + clock_period * static_cast<double>(v_row_end[half][static_cast<std::size_t>(row)]);
  }
};

struct SubdivisionRequest {
  // divide: FactorRemedy::stage_division's R / f of `patch` into `out` on bisect_u.
  // test_quad: the four box/ray-box lanes of the last subdivide in parallel, then (after
  // `sort_state`, the Controller's state transition) the sort: one request per node, the
  // same times as four box_test requests from one start and a sort request at their end.
  enum class Kind { subdivide, restore, box_test, sort, divide, test_quad };
  Kind kind = Kind::subdivide;
  const RationalPatch* patch = nullptr;  // subdivide, restore, box_test
  Quad* quad = nullptr;                  // subdivide: the four quadrants (out)
  int digit = 0;                         // restore: quadrant digit 2 * u_half + v_half
  RationalPatch* out = nullptr;          // restore, divide (out)
  int lane = 0;                          // box_test: box/ray-box pair 0..3
  const RayBoxTester* tester = nullptr;  // box_test
  RayBoxHit hit;                         // box_test (out)
  SortRequest* sort = nullptr;           // sort, test_quad (hits by digit, then the order)
  const Quad* lanes = nullptr;           // test_quad: the quadrants to test
  KernelPath path;                       // subdivide, restore (out): the input's kernel path
  sc_core::sc_time sort_state;           // test_quad: between the last lane and the sort
  // subdivide: the pool's shared units test the quadrants (arch.subdivision.unit_sharing
  // shared), so only the bisections are scheduled, and `schedule` (out) tells when their
  // rows are ready; the following sort waits for nothing but its caller.
  bool lanes_elsewhere = false;
  const BisectionSchedule* schedule = nullptr;
};

class SubdivisionUnit : public sc_core::sc_module, public sim::DirectTarget {
 public:
  static constexpr int kBisectingUnits = 3;  // bisect_u, bisect_v0, bisect_v1 (Fig. 8)
  using InitiatorSocket = sim::UnitSocket<SubdivisionUnit>;

  SC_HAS_PROCESS(SubdivisionUnit);
  SubdivisionUnit(sc_core::sc_module_name name, const SubdivisionUnitParams& params,
                  sc_core::sc_time clock_period);

  sim::DirectTargetSocket target;  // from the Controller

  BisectingUnit bisect_u;
  BisectingUnit bisect_v0;
  BisectingUnit bisect_v1;
  sc_core::sc_vector<BoxUnit> box_units;
  sc_core::sc_vector<RayBoxUnit> ray_box_units;
  Sorter sorter;

  // Arithmetic of the run for all three bisecting units (see BisectingUnit::configure).
  void configure(const SubdivisionOptions& options);
  // Before sc_start: the timing mode of this unit and its sub-units.
  void set_timing(TimingMode mode);
  // Every sub-unit gets a trace track (see sim::Unit::attach_trace).
  void attach_trace(sim::BusyTrace* trace, int pid, const bool* gate);
  // AT, skip.idle_units (default): the pipeline below is timed from its schedule when a job
  // starts, so a unit waiting for its rows, or idle, costs no kernel events (the caller
  // waits once for the job's end). false: one SystemC process per unit linked by FIFOs of
  // rows (the reference; the same cycles, tested side by side).
  void set_event_free(bool on) { event_free_ = on; }
  const sim::stats::Group& stats() const { return stats_; }

 private:
  void b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) override;
  void subdivide(SubdivisionRequest& r, sc_core::sc_time& delay);
  void restore(SubdivisionRequest& r, sc_core::sc_time& delay);
  void box_test(SubdivisionRequest& r, sc_core::sc_time& delay);
  void test_quad(SubdivisionRequest& r, sc_core::sc_time& delay);
  void sort(SortRequest& s, sc_core::sc_time& delay);
  // Box unit then ray-box unit of `lane` (units lane mod N, lane mod M) on `patch` into
  // `hit` (their latency added to `delay`; `boxed`, when given, receives `delay` between
  // the two).
  void lane_test(std::size_t lane, const RationalPatch& patch, const RayBoxTester& tester,
                 sc_core::sc_time& delay, RayBoxHit& hit, sc_core::sc_time* boxed = nullptr);

  InitiatorSocket to_bisect_u;
  InitiatorSocket to_bisect_v0;
  InitiatorSocket to_bisect_v1;
  sc_core::sc_vector<InitiatorSocket> to_box;
  sc_core::sc_vector<InitiatorSocket> to_ray_box;
  InitiatorSocket to_sorter;

  RationalPatch low_u_, high_u_;  // bisect_u's output registers

  // AT pipeline. One job at a time: the Controller waits for its end (sort, restore).
  struct Job {
    bool restore = false;
    std::array<int, 2> rows{};                // rows of each u half (0: half not needed)
    std::int64_t u_cycles = 0;                // bisect_u over all its rows
    std::array<std::int64_t, 2> v_cycles{};   // bisect_v0 / bisect_v1 over their rows
    std::array<int, 4> row_points{};          // control points per row of each quadrant
    std::array<bool, 4> divides{};            // each quadrant's box passes the divider
    bool operator==(const Job& o) const {
      return restore == o.restore && rows == o.rows && u_cycles == o.u_cycles &&
             v_cycles == o.v_cycles && row_points == o.row_points && divides == o.divides;
    }
  };
  // LT, and AT with skip.idle_units: the processes' schedule for job_ starting at `now`
  // (LT: the caller's local time), in cycles from then; traces every unit's busy intervals
  // and returns when the job ends (restore: its last v row; subdivide: the last ray-box
  // test).
  std::int64_t schedule_job(const sc_core::sc_time& now);
  void u_process();
  void v_process(int half);
  void box_process(int quadrant);
  void ray_box_process(int quadrant);
  // The calling process keeps `unit` busy for `cycles` (one wait, one trace interval).
  void busy_for(sim::Unit& unit, std::int64_t cycles);
  // Cycles of rows [0, row) when `total` cycles are spread evenly over `rows` rows.
  static std::int64_t share(std::int64_t total, int row, int rows) {
    return rows > 0 ? total * row / rows : 0;
  }
  // share(total, i + 1, rows) - share(total, i, rows) for i = 0, 1, ... in turn, without two
  // divisions per row (perf: schedule_job's idivs): total = q rows + r, and row i takes q,
  // plus one where the running remainder r·i mod rows wraps.
  struct EvenSplit {
    std::int64_t q, r, rows, acc = 0;
    EvenSplit(std::int64_t total, int n)
        : q(n > 0 ? total / n : 0), r(n > 0 ? total % n : 0), rows(n) {}
    std::int64_t next() {
      if (rows <= 0) return 0;  // as share(): no rows, no cycles
      acc += r;
      if (acc < rows) return q;
      acc -= rows;
      return q + 1;
    }
  };

  TimingMode mode_ = TimingMode::lt;
  sc_core::sc_time clock_period_;
  Job job_;
  bool event_free_ = true;
  sc_core::sc_time job_end_;  // LT, event-free AT: when the last subdivide's lanes are done
  std::array<std::array<std::int64_t, 64>, 2> u_row_end_{};  // schedule_job's scratch
  BisectionSchedule bisection_;  // the last subdivide's rows (v_row_end: schedule_job's)
  // schedule_job's results by job (perf: the schedule was ~6 % of an lt frame, and a
  // traversal repeats a few job shapes: a Bézier node's subdivide, its restores). A job's
  // schedule depends on the job, lanes_elsewhere_ and the units' parameters only (configure
  // clears the memo), so a hit gives the same end, event count and v rows' ends; it is
  // taken only when no unit traces (a trace needs every row's times).
  struct ScheduleMemo {
    bool valid = false;
    Job job;
    bool lanes_elsewhere = false;
    std::int64_t end = 0, events = 0;
    std::array<std::array<std::int64_t, BisectionSchedule::kRows>, 2> v_row_end{};
  };
  std::array<ScheduleMemo, 4> schedule_memo_{};
  std::size_t schedule_memo_next_ = 0;  // the entry replaced next (round robin)
  bool any_unit_tracing() const;
  bool lanes_elsewhere_ = false;  // the last subdivide's
  sc_core::sc_fifo<int> u_start_;
  sc_core::sc_vector<sc_core::sc_fifo<int>> to_v_;       // row indices per u half
  sc_core::sc_vector<sc_core::sc_fifo<int>> to_box_rows_;  // row indices per quadrant
  sc_core::sc_vector<sc_core::sc_fifo<int>> to_ray_box_;   // complete boxes
  sc_core::sc_fifo<int> lanes_done_;
  sc_core::sc_fifo<int> restore_done_;
  sim::stats::Group stats_;
  // Kernel events the AT pipeline costs: process waits and FIFO writes (process
  // pipeline), or the caller's one wait per job (event-free); 0 in LT.
  sim::stats::Scalar pipeline_events_{stats_, "pipeline_events", "count",
                                 "AT pipeline kernel events (waits and FIFO writes)"};
  sim::stats::Scalar jobs_{stats_, "jobs", "count", "AT pipeline jobs (subdivisions, restores)"};
  sim::stats::Scalar process_events_{stats_, "process_events_replayed", "count",
                                "events the process pipeline would have cost (skip.idle_units)"};
};

}  // namespace rbsim::tlm
