// SubdivisionPool (issue 22, arch.subdivision.structure pool): the paper's §6 "structure
// that pays attention to the fact that usually not all subpatches are hit by the ray".
// P subdivision PEs of one intersection unit (PE 0 its own SubdivisionUnit, PEs 1..P-1 the
// pool's) share one work queue holding only hit subpatches (those whose box the ray
// entered). An idle PE takes the nearest pending subpatch (pool_order nearest) or the
// deepest, nearest first (depth_first; with P = 1 that is the staged depth-first order);
// one that `nearest` has bounded (t_near at or beyond the best hit) is dropped, counted.
// A PE subdivides it and tests the four quadrants on its own units (the same requests and
// timing as the stages), then queues the quadrants the ray entered. The decisions are the
// golden search's (golden/pool_search.h), so the hits are the golden model's.
//
// The queue lives in the stacks' storage: pool_queue_entries entries on chip; a push
// beyond them spills one entry to the off-chip memory and a take with entries off chip
// fills one back, each a burst of the off-chip latency plus entry bytes / bandwidth on the
// unit's one memory bus, which the PEs wait for in turn (timing only: the entries' bytes
// are not round-tripped through the memory model as the stages' stacks are). A full queue
// therefore never blocks a PE: it waits for the bus.
//
// Time: each PE is a process waiting its requests' delays (LT and AT alike), so both modes
// count the same cycles; the Controller waits for the pool's end of each root patch.
//
// arch.subdivision.unit_sharing shared: the PEs have no box or ray-box units of their own;
// the pool's box_units N and ray_box_units M serve every PE's four quadrant lanes through
// two round-robin arbiters (unit_arbiter.h). A lane asks for a box unit when its
// quadrant's first row leaves its v unit, streams the rows through the granted unit as
// they come (the stages' row timing), releases it and asks for a ray-box unit; the sort
// follows the last lane. A PE whose lanes end later than with a unit free for each
// counts the difference as idle_unit_cycles. per_pe (the default) is the pool above.
//
// arch.subdivision.structure tree (the paper's §3 recursive alternative, in hardware): the
// same PEs, queue and golden decisions, arranged as tree_levels L levels. Level l has 4^l
// PEs, the four under one parent node being one subdivision unit's slices (its bisecting,
// box and ray-box lanes), so level l is 4^(l-1) subdivision units: unit 0 of level 1 is the
// intersection unit's own, the rest the module's. A node taken from the queue feeds level
// 1, which produces its four quadrants with their boxes and ray-box tests; level 2's units
// then subdivide every quadrant the search still needs in parallel, and so on to level L,
// whose hit quadrants go back to the queue (deeper levels re-feed the tree). A unit whose
// parent quadrant was unhit, decided as a leaf or pruned idles while its level runs (§3:
// "rarely all nodes of the tree contribute to the result"; it is clock-gated, so it costs
// leakage, not operations); its idle PE-cycles are counted per level. A level that no
// quadrant needs ends the feed. Between levels the coordinator (the Controller's process)
// takes the search's decisions in zero time, nearest quadrant first.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <systemc>

#include "config/arch_params.h"
#include "golden/pool_search.h"
#include "sim/stats.h"
#include "tlm/subdivision/subdivision_unit.h"
#include "tlm/subdivision/unit_arbiter.h"

namespace rbsim::tlm {

// The SubdivisionUnit of one PE: a pool sharing its box and ray-box units gives its PEs
// one lane each (used only by PE 0's root box test, which runs while the pool is idle).
SubdivisionUnitParams pe_unit_params(const SubdivisionUnitParams& p);

class SubdivisionPool : public sc_core::sc_module {
 public:
  using Transport = std::function<void(SubdivisionRequest&, sc_core::sc_time&)>;
  SC_HAS_PROCESS(SubdivisionPool);
  SubdivisionPool(sc_core::sc_module_name name, const ArchParams& params,
                  sc_core::sc_time clock_period);
  ~SubdivisionPool() override;

  // PEs 1..P-1 (PE 0 is the unit's own); tree: its subdivision units 1.. (level by level)
  sc_core::sc_vector<SubdivisionUnit> units;
  // unit_sharing shared: the pool's box and ray-box units (none under per_pe).
  sc_core::sc_vector<BoxUnit> shared_box_units;
  sc_core::sc_vector<RayBoxUnit> shared_ray_box_units;


 private:
  sc_core::sc_vector<sim::UnitSocket<SubdivisionPool>> sockets_;  // to PEs 1..P-1
  sc_core::sc_vector<sim::UnitSocket<SubdivisionPool>> to_shared_box_;
  sc_core::sc_vector<sim::UnitSocket<SubdivisionPool>> to_shared_ray_box_;

 public:

  // PE 0's requests go to the intersection unit's SubdivisionUnit through `pe0` (the
  // Controller's socket, idle while the pool runs). Before sc_start.
  void set_pe0(Transport pe0) { pe0_ = std::move(pe0); }
  void configure(const SubdivisionOptions& options);
  void set_timing(TimingMode mode);
  void set_event_free(bool on);
  int pes() const { return pes_; }
  bool is_tree() const { return tree_levels_ > 0; }

  // One root patch: runs the traversal from the calling process (the Controller's), which
  // waits until the queue is empty and every PE idle (or the search is done).
  // `entry_bytes`: one queue entry (a control-point entry of this patch and format).
  void traverse(PoolSearch& search, const RationalPatch& root, double root_t_near,
                const SubdivisionOptions& options, std::size_t entry_bytes);

 private:
  class PeUnits;
  struct Node {
    RationalPatch patch;
    int depth = 0;
    double t_near = 0.0;
    bool declined = false;
    DfsKey key{};  // its place in the golden order (ties of `nearest`, pool_search.h)
  };
  struct PeStats {
    explicit PeStats(const std::string& path);
    sim::stats::Group group;
    sim::stats::Scalar busy{group, "busy_cycles", "cycle", "cycles subdividing and testing"};
    sim::stats::Formula utilization{group, "utilization", "", "busy_cycles / simulated cycles",
                                    sim::stats::utilization_rule()};
    sim::stats::Scalar no_work{group, "idle_no_work_cycles", "cycle",
                               "idle during a traversal: the queue was empty"};
    sim::stats::Scalar unit_wait{group, "idle_unit_cycles", "cycle",
                                 "waiting for shared box/ray-box units: its quadrant tests' "
                                 "end past a free unit each's (0 under unit_sharing per_pe)"};
    sim::stats::Scalar bus_wait{group, "idle_bus_cycles", "cycle",
                                "waiting for the off-chip bus (queue spills and fills)"};
    sim::stats::Scalar taken{group, "subpatches", "count", "subpatches taken from the queue"};
  };

  // tree: per level, PE-cycles summed over the level's 4^l PEs (busy + idle_level + bus +
  // idle_no_work = PEs x active_cycles); busy_cycles is their mean per PE, so utilization
  // is the level's busy / elapsed as for any unit.
  struct LevelStats {
    LevelStats(const std::string& path, int pes);
    sim::stats::Group group;
    sim::stats::Scalar pes{group, "pes", "count", "PEs at this level (4^l)"};
    sim::stats::Scalar busy{group, "busy_cycles", "cycle", "cycles subdividing and testing, mean per PE"};
    sim::stats::Formula utilization{group, "utilization", "", "busy_cycles / simulated cycles",
                                    sim::stats::utilization_rule()};
    sim::stats::Scalar active{group, "active_cycles", "cycle", "cycles the tree ran (its traversals)"};
    sim::stats::Formula active_utilization{group, "active_utilization", "", "busy_cycles / active_cycles",
                                           sim::stats::active_utilization_rule()};
    sim::stats::Scalar pe_busy{group, "pe_busy_cycles", "cycle", "busy PE-cycles, summed over the level's PEs"};
    sim::stats::Scalar idle_level{group, "idle_level_cycles", "cycle",
                                  "PE-cycles idle while the level ran (parent unhit, a leaf or pruned)"};
    sim::stats::Scalar no_work{group, "idle_no_work_cycles", "cycle",
                               "PE-cycles idle while other levels ran or a feed was decided"};
    sim::stats::Scalar bus_wait{group, "idle_bus_cycles", "cycle",
                                "PE-cycles waiting for the off-chip bus (queue spills and fills)"};
    sim::stats::Scalar nodes{group, "subpatches", "count", "nodes subdivided at this level"};
  };
  struct GroupJob {  // one tree unit's node of the running level
    Node node;
    Quad quad;
    RationalPatch divided;
    RayBoxHit hits[4];
    sc_core::sc_time work;
  };

  // unit_sharing shared: one PE's quadrant tests on the shared units (its four lanes).
  struct LaneJob {
    const Quad* quad = nullptr;
    const RayBoxTester* tester = nullptr;
    const BisectionSchedule* schedule = nullptr;  // the PE's last subdivide's rows
    RayBoxHit hits[4];
    int pending = 0;
    sc_core::sc_event start[4];
    sc_core::sc_event done;
    sc_core::sc_time unit_wait;  // this node's, for the PE's busy/idle split
  };
  void lane_process(int pe, int lane);
  // The four lanes of PE `pe` on `quad`, then its sort (after `sort_state` from the call,
  // as the stages' test_quad); the hits by digit.
  void test_quad_shared(int pe, const Quad& quad, const RayBoxTester& tester, RayBoxHit (&hits)[4]);
  // When `box`, starting at `start`, has boxed `patch`, a quadrant of u half `half`.
  sc_core::sc_time boxed_by(const BoxUnit& box, const RationalPatch& patch, const BisectionSchedule& rows,
                            std::size_t half, sc_core::sc_time start) const;
  // When `lane`'s ray-box test would end with every unit free at its request.
  sc_core::sc_time unshared_lane_end(const LaneJob& job, int lane) const;

  void pe_process(int pe);
  void group_process(int unit);
  // One node on `units_of_pe`: its stage division if due, its quadrants, their tests.
  static void subdivide_node(PeUnits& units_of_pe, PoolSearch& search, const Node& n, Quad& quad,
                             RationalPatch& divided, RayBoxHit (&hits)[4]);
  // The hit quadrant `digit` of `parent` as a node (its golden rank among the hit ones).
  static Node child_of(const Node& parent, const Quad& quad, const RayBoxHit (&hits)[4], int digit);
  void traverse_tree(PoolSearch& search);
  // One tree level on the `slots` (unit offsets within the level) given their nodes.
  void run_level(int level, const std::vector<std::pair<int, Node>>& slots);
  Node take();  // the next subpatch by pool_order
  sc_core::sc_time bus_transfer();  // one entry to or from off-chip memory: the wait
  void push(Node n, sc_core::sc_time& bus);  // queue `n`, spilling one entry if over capacity
  void finish_if_idle();
  void abandon(std::int64_t entries);

  int pes_;
  PoolOrder order_;
  std::size_t onchip_entries_;
  OffchipMemoryParams memory_;
  sc_core::sc_time clock_period_;
  sc_core::sc_time state_time_;
  Transport pe0_;
  std::vector<std::unique_ptr<PeUnits>> pe_units_;
  std::vector<std::unique_ptr<PeStats>> pe_stats_;
  std::vector<sc_core::sc_time> busy_in_traversal_;
  bool shared_units_ = false;
  std::vector<std::unique_ptr<LaneJob>> lane_jobs_;
  std::unique_ptr<UnitArbiter> box_arbiter_, ray_box_arbiter_;
  // tree
  int tree_levels_ = 0;  // 0: the pool
  std::vector<std::unique_ptr<LevelStats>> level_stats_;
  std::vector<GroupJob> jobs_;
  std::vector<std::unique_ptr<sc_core::sc_event>> group_start_;
  int level_pending_ = 0;
  sc_core::sc_event level_done_;
  std::vector<sc_core::sc_time> level_busy_, level_idle_;  // this traversal's, per level

  PoolSearch* search_ = nullptr;  // the running traversal
  std::vector<Node> queue_;
  int busy_pes_ = 0;
  std::size_t entry_bytes_ = 0;
  sc_core::sc_time bus_free_;
  sc_core::sc_time started_;
  sc_core::sc_event work_;  // the queue gained entries or the traversal ended
  sc_core::sc_event done_;

  sim::stats::Group stats_;
  sim::stats::Scalar traversals_{stats_, "traversals", "count", "root patches traversed"};
  sim::stats::Scalar elapsed_{stats_, "elapsed_cycles", "cycle", "cycles of all traversals"};
  sim::stats::Scalar dropped_{stats_, "dropped", "count",
                              "subpatches dropped by the nearest-hit bound"};
  sim::stats::Scalar abandoned_{stats_, "abandoned", "count",
                                "subpatches left queued at an early exit (first/any)"};
  sim::stats::Scalar spills_{stats_, "spills", "count", "queue entries spilled off chip"};
  sim::stats::Scalar fills_{stats_, "fills", "count", "queue entries filled back on chip"};
  sim::stats::Scalar offchip_bytes_{stats_, "offchip_bytes", "byte", "queue bytes moved off and on chip"};
  sim::stats::Histogram depth_{stats_, "queue_depth", "entry",
                               "queue entries when a PE takes one", 8, 16};
};

}  // namespace rbsim::tlm
