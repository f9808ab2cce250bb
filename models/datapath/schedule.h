// Schedule of the bisecting unit's datapath (paper §5, Figs. 9-12, Tables 1 and 2).
//
// The numbers of steps and cycles per new control point are not looked up from the
// paper's tables: they emerge from list-scheduling the operations of the modified Oslo
// algorithm (Fig. 6; classic Oslo of Fig. 5 for UnitKind::classic) on the configured
// computational units (CUs). Two accountings are produced from the same operation DAG:
//   paper  - a step is one activation of a CU: each functional unit fires at most once,
//            ops chain combinationally only along the CU's wiring, all ops of a step
//            belong to the CU's current (R_i, f_i) computation (Table 1's S, Table 2).
//   cycles - real cycles with the configured latencies and pipelining, ops of different
//            computations interleave freely on the CU's units.
// The library is plain C++ (no SystemC) so the timed BisectingUnit can call it.
#pragma once

#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace rbsim::datapath {

// Fig. 10 (serial: one or a few CUs share the register field) or Fig. 9 (parallel: CU_i
// owns R_i, f_i; k CUs).
enum class BisectionAlgorithm { serial, parallel };
// Fig. 12 (serial: 2 multipliers, 2 adders), Fig. 11 (parallel: 6 multipliers, 2 adders)
// or the classic Oslo CU of Table 2 (2 multipliers, 2 adders, 1 divider).
enum class UnitKind { serial, parallel, classic };
// How a new control point's R_i := P_i, f_i := 1 (round 0 of Fig. 6) enters the register
// field. through_cu: the CU's output is the register field's only write port (Figs. 9,
// 10), so a load runs the CU's update sequence with identity coefficients (a = 1, b = 0,
// c = 1, R_{i-1} = 0, f_{i-1} = 1); this is the paper's accounting, where a load costs as
// much as an update. direct: a separate register-write port moves P_i in move_cycles.
enum class LoadPath { through_cu, direct };
enum class Accounting { paper, cycles };

// The chip's clock unless an architecture sets arch.clock_mhz (ArchParams uses it too).
inline constexpr double kDefaultClockMhz = 20.0;  // a 1987 2-um CMOS process

// A CU computes 1..4 coordinates of R = (x, y, z, w) per pass (DatapathParams::lanes).
inline constexpr int kMaxLanes = 4;

// Resources and timing of one bisecting unit. Latencies are in clock cycles.
struct DatapathParams {
  BisectionAlgorithm algorithm = BisectionAlgorithm::serial;
  UnitKind unit = UnitKind::parallel;
  int cus = 0;  // computational units; 0 = resolved: 1 for serial, k for parallel
  int mul_latency = 3;
  int add_latency = 1;
  int div_latency = 12;
  int cmp_latency = 1;  // knot-interval search (tau_mu <= t_j < tau_mu+1)
  bool pipelined = true;  // initiation interval 1 (else the unit is busy for its latency)
  double clock_mhz = kDefaultClockMhz;
  int lanes = kMaxLanes;  // coordinates of R = (x, y, z, w) one unit processes per pass, 1..4
  // Coordinates of R the unit computes: 4 = (w·x, w·y, w·z, w); 3 = skip.polynomial (all
  // weights equal: the w lane is known and not computed). With lanes >= coords both take
  // one pass per op; with fewer lanes the 3-coordinate point needs fewer passes.
  int coords = 4;
  // Fig. 6 (*): skip d_j = R_mu / f_mu and carry f_mu into the next subdivision. True here
  // (the paper's Table 1 schedule), unlike the run's intersect.postpone_division (false,
  // subdivide.h): the chip's BisectingUnit sets it from the run's arithmetic.
  bool postponed_division = true;
  // A bisection inserts a fixed midpoint, so a, b, c come from a small table; false means
  // the three knot differences per update are subtracted on the CU's adders and mu is
  // searched on the comparator for every new point.
  bool precomputed_knots = true;
  LoadPath load_path = LoadPath::through_cu;
  int move_cycles = 1;  // register move (copied control point, direct load); 0..1000
  // Register fields of k slots (Fig. 6: one). With more, consecutive new points use
  // different fields, so a point need not wait for its predecessor to free the slots.
  int register_fields = 1;
};

// Every field of DatapathParams, for keys and comparisons (shared_timer): a new field goes
// here too, or units that differ in it would share one schedule.
inline auto fields(const DatapathParams& p) {
  return std::make_tuple(p.algorithm, p.unit, p.cus, p.mul_latency, p.add_latency, p.div_latency,
                         p.cmp_latency, p.pipelined, p.clock_mhz, p.lanes, p.coords,
                         p.postponed_division, p.precomputed_knots, p.load_path, p.move_cycles,
                         p.register_fields);
}

// Throws std::invalid_argument naming the bad field. order is the B-spline order k.
void validate(const DatapathParams& p, int order);
// cus filled in from the algorithm; validates first.
DatapathParams resolve(const DatapathParams& p, int order);

std::string to_string(BisectionAlgorithm a);
std::string to_string(UnitKind u);
std::string to_string(LoadPath l);
std::string to_string(Accounting a);

// ---- operation DAG -------------------------------------------------------------------

enum class OpKind { sub, mul, add, div, cmp, load };
// Functional-unit kinds; sub and add share the adder/subtractor.
enum class FuKind { multiplier, adder, divider, comparator, port };
inline constexpr int kFuKinds = 5;
FuKind fu_of(OpKind k);
std::string to_string(OpKind k);
std::string to_string(FuKind k);

// Serial-CU phases (Fig. 12): the R_i computation, then the f_i computation.
enum class Phase { r, f };

struct Op {
  OpKind kind = OpKind::mul;
  std::string label;  // role in Fig. 6, e.g. "T1", "U2.g1" (lane group 1), "f"
  long point = 0;  // new control point j within the batch
  int round = 0;  // Fig. 6's r; 0 = load
  int slot = -1;  // register index i - (mu - k + 1), -1 for unit-level ops
  int update = -1;  // index into OpDag::updates, -1 for bisecting-unit ops (cmp, div)
  Phase phase = Phase::r;
  int coords = 1;  // coordinates this op processes (1 for scalars)
  std::vector<int> preds;  // true and output dependencies: start >= pred's finish
  // Readers of the register value this op overwrites: start >= reader's start (a
  // register is read when an op issues and written when it completes).
  std::vector<int> anti;
};

// One (R_i, f_i) computation (an update, or a load of round 0): the unit of work a CU
// activation belongs to in the paper accounting.
struct Update {
  long point = 0;
  int round = 0;
  int slot = 0;
  bool load = false;
  int cu = 0;  // static binding: slot mod cus (Fig. 9: CU_i owns slot i)
  std::vector<int> ops;  // topological order
};

struct OpDag {
  int order = 0;
  long points = 0;
  int lane_groups = 1;
  std::vector<Op> ops;  // topological order
  std::vector<Update> updates;
};

// Ops of `points` consecutive new control points of one curve of order `order`, sharing
// one register field of k slots (Fig. 6 stores all P_ij in one field of length k).
OpDag build_dag(const DatapathParams& p, int order, long points);

// ---- resources -----------------------------------------------------------------------

struct FuPool {
  FuKind kind = FuKind::multiplier;
  int cu = -1;  // -1: belongs to the bisecting unit (final divider, comparator)
  int count = 0;
  int latency = 1;
  bool pipelined = true;
};

// Wiring of one CU in the paper accounting: a combinational path visits the stages in
// increasing order (Fig. 11: knot subtract -> 3 mult -> 3 mult -> add).
struct CuStage {
  FuKind kind = FuKind::multiplier;
  int count = 0;
};
std::vector<CuStage> cu_wiring(const DatapathParams& p);

struct UnitCounts {
  int multipliers = 0;
  int adders = 0;
  int dividers = 0;
  int comparators = 0;
  int ports = 0;
};
UnitCounts unit_counts(const DatapathParams& resolved);
std::vector<FuPool> fu_pools(const DatapathParams& resolved);

// ---- schedules -----------------------------------------------------------------------

struct Placement {
  long start = -1;  // step (paper) or cycle (cycles)
  long finish = -1;  // paper: == start; cycles: start + latency
  int pool = -1;  // index into Schedule::pools
  int unit = -1;  // unit within the pool
  int stage = -1;  // paper: wiring stage of the CU
};

// Latency sum of a combinational chain, by unit kind: the symbolic "2M" of Table 2.
struct ChainCost {
  int mul = 0;
  int add = 0;
  int div = 0;
  int cmp = 0;
  int moves = 0;
  long cycles = 0;  // weighted with the latencies the chain was chosen with
};
// "1D + 1M", "4M"; adders (and moves, comparators) are listed only when counted.
std::string to_string(const ChainCost& c, bool with_adders = false);

struct Schedule {
  Accounting accounting = Accounting::cycles;
  long length = 0;  // steps or cycles
  std::vector<FuPool> pools;
  std::vector<Placement> placement;  // per op
  std::vector<long> busy;  // per pool: busy unit-steps / unit-cycles
  // busy / (units x length), over all units and per FuKind (-1 when the kind is absent)
  double utilization = 0.0;
  std::vector<double> utilization_by_kind;
};

Schedule schedule_paper(const OpDag& dag, const DatapathParams& resolved);
Schedule schedule_cycles(const OpDag& dag, const DatapathParams& resolved);

// Paper schedule: per step, the longest combinational chain among its ops (latencies of
// the params; adders count zero when adders_free), summed over the given steps; with
// update >= 0 only that computation's ops count.
ChainCost chain_cost(const OpDag& dag, const Schedule& paper, const DatapathParams& p,
                     bool adders_free, const std::vector<long>& steps, int update = -1);
// Steps in which an update's ops fired.
std::vector<long> steps_of_update(const OpDag& dag, const Schedule& paper, int update);

// ---- results for callers -------------------------------------------------------------

struct DatapathSchedule {
  DatapathParams params;  // resolved
  int order = 0;
  long points = 0;
  UnitCounts units;
  OpDag dag;
  Schedule paper;
  Schedule cycles;
  // Table 2: one (R_i, f_i) update of round 1, adders free.
  ChainCost time_per_update;
  // The whole paper schedule as a latency sum (configured latencies, adders counted):
  // what the paper's steps cost in cycles when each step lasts its longest chain.
  ChainCost paper_time;
  std::map<std::string, long> op_counts;  // by OpKind name
};

// One new control point d_j.
DatapathSchedule schedule_control_point(const DatapathParams& p, int order);
// `points` consecutive new control points (a Bézier bisection computes 2k).
DatapathSchedule schedule_points(const DatapathParams& p, int order, long points);

struct BisectionTiming {
  long new_points = 0;
  long copied_points = 0;
  long paper_steps = 0;  // paper accounting of the new points
  long compute_cycles = 0;  // cycle schedule of the new points (they overlap)
  long copy_cycles = 0;  // copied points are register moves, after the computation
  long cycles = 0;  // compute + copy
  double microseconds = 0.0;
  double utilization = 0.0;  // of the compute schedule
};

BisectionTiming time_bisection(const DatapathParams& p, int order, long new_points,
                               long copied_points);

// skip.bezier: a midpoint de Casteljau bisection of `curves` curves of order k (Bézier,
// single span) on the unit's adders. A curve's triangle is k(k-1)/2 midpoints in k - 1
// rows; each midpoint is one add of ceil(coords / lanes) lane passes, followed by the
// halving, an exponent decrement (fixed point: a wired shift) that costs no cycle. Row r's
// midpoint i needs midpoints i and i + 1 of row r - 1. They are list-scheduled on all
// adders of the unit's CUs (2 per CU, cu_wiring), add_latency each (pipelined: one issue
// per adder per cycle); the curves are independent and interleave. The `copied_points`
// (each curve's two end points, one per half computed) are register moves after the
// computation, as for the Oslo path. paper_steps: the same schedule with one step per add.
BisectionTiming time_casteljau(const DatapathParams& p, int order, long curves,
                               long copied_points);

// Memoizes time_bisection for one configuration: the timed BisectingUnit asks the same
// few (new, copied) pairs millions of times.
class BisectionTimer {
 public:
  BisectionTimer(const DatapathParams& p, int order);
  const BisectionTiming& timing(long new_points, long copied_points);
  // time_casteljau, memoized by (curves, copied_points).
  const BisectionTiming& casteljau(long curves, long copied_points);
  const DatapathParams& params() const { return params_; }
  int order() const { return order_; }

 private:
  DatapathParams params_;
  int order_;
  std::map<std::pair<long, long>, BisectionTiming> cache_;
  std::map<std::pair<long, long>, BisectionTiming> casteljau_cache_;
};

// The thread's one BisectionTimer for (p, order): every bisecting unit with the same
// parameters shares its schedules (a chip of N intersection units has 3N bisecting units,
// and each used to compute every shape's schedule itself: most of a sampled frame's time).
BisectionTimer& shared_timer(const DatapathParams& p, int order);

}  // namespace rbsim::datapath
