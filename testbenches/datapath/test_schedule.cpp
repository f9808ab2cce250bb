// Invariants of the operation DAG and of both schedules, and how the cycle count reacts
// to the resources.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "datapath/schedule.h"

namespace rbsim::datapath {
namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

std::vector<DatapathParams> configurations() {
  std::vector<DatapathParams> out;
  for (BisectionAlgorithm alg : {BisectionAlgorithm::serial, BisectionAlgorithm::parallel})
    for (UnitKind unit : {UnitKind::serial, UnitKind::parallel, UnitKind::classic})
      for (int lanes : {1, 3, 4})
        for (bool pipelined : {true, false})
          for (bool knots : {true, false})
            for (bool postponed : {true, false})
              for (LoadPath load : {LoadPath::through_cu, LoadPath::direct}) {
                DatapathParams p;
                p.algorithm = alg;
                p.unit = unit;
                p.lanes = lanes;
                p.pipelined = pipelined;
                p.precomputed_knots = knots;
                p.postponed_division = postponed;
                p.load_path = load;
                out.push_back(p);
              }
  DatapathParams two_cus;
  two_cus.cus = 2;
  out.push_back(two_cus);
  two_cus.register_fields = 2;
  out.push_back(two_cus);
  DatapathParams free_moves;
  free_moves.load_path = LoadPath::direct;
  free_moves.move_cycles = 0;
  free_moves.pipelined = false;
  out.push_back(free_moves);
  return out;
}

std::string describe(const DatapathParams& p) {
  return to_string(p.algorithm) + "/" + to_string(p.unit) + " lanes=" + std::to_string(p.lanes) +
         " pipelined=" + std::to_string(p.pipelined) + " knots=" + std::to_string(p.precomputed_knots) +
         " postponed=" + std::to_string(p.postponed_division) + " load=" + to_string(p.load_path) +
         " cus=" + std::to_string(p.cus) + " fields=" + std::to_string(p.register_fields);
}

int cu_of(const OpDag& dag, const Op& op) { return op.update < 0 ? -1 : dag.updates[at(op.update)].cu; }

void check_cycles(const OpDag& dag, const Schedule& s, const std::string& what) {
  std::map<std::pair<int, long>, int> issues;  // (pool, cycle) -> ops issued
  std::map<std::pair<int, int>, std::vector<std::pair<long, long>>> busy;  // (pool, unit)
  for (std::size_t i = 0; i < dag.ops.size(); ++i) {
    const Op& op = dag.ops[i];
    const Placement& pl = s.placement[i];
    ASSERT_GE(pl.start, 0) << what << " op " << i << " unscheduled";
    const FuPool& pool = s.pools[at(pl.pool)];
    EXPECT_EQ(pool.kind, fu_of(op.kind)) << what;
    EXPECT_EQ(pool.cu, cu_of(dag, op)) << what << ": an op runs on its computation's CU";
    EXPECT_EQ(pl.finish - pl.start, pool.latency) << what;
    EXPECT_LE(pl.finish, s.length) << what;
    for (int p : op.preds) EXPECT_GE(pl.start, s.placement[at(p)].finish) << what << " " << op.label;
    for (int a : op.anti) EXPECT_GE(pl.start, s.placement[at(a)].start) << what << " " << op.label;
    ++issues[{pl.pool, pl.start}];
    busy[{pl.pool, pl.unit}].emplace_back(pl.start, pool.pipelined ? pl.start + 1
                                                                    : std::max(pl.finish, pl.start + 1));
  }
  for (const auto& [key, n] : issues) EXPECT_LE(n, s.pools[at(key.first)].count) << what;
  // A unit holds one op per initiation interval: 1 cycle pipelined, its latency if not.
  for (auto& [key, intervals] : busy) {
    std::sort(intervals.begin(), intervals.end());
    for (std::size_t i = 1; i < intervals.size(); ++i)
      EXPECT_GE(intervals[i].first, intervals[i - 1].second) << what << " pool " << key.first;
  }
}

void check_paper(const OpDag& dag, const Schedule& s, const DatapathParams& p, const std::string& what) {
  std::map<std::pair<int, long>, int> firings;
  std::map<std::pair<int, long>, std::set<int>> updates_in_step;  // (cu, step)
  std::map<std::pair<int, long>, std::set<Phase>> phases_in_step;
  for (std::size_t i = 0; i < dag.ops.size(); ++i) {
    const Op& op = dag.ops[i];
    const Placement& pl = s.placement[i];
    ASSERT_GE(pl.start, 0) << what;
    EXPECT_EQ(s.pools[at(pl.pool)].kind, fu_of(op.kind)) << what;
    for (int q : op.preds) {
      const Placement& pq = s.placement[at(q)];
      if (pq.start == pl.start) {
        // Chaining within a step: same computation, strictly later wiring stage.
        EXPECT_EQ(dag.ops[at(q)].update, op.update) << what;
        EXPECT_GE(op.update, 0) << what;
        EXPECT_GT(pl.stage, pq.stage) << what;
      } else {
        EXPECT_GT(pl.start, pq.start) << what;
      }
    }
    for (int a : op.anti) EXPECT_GE(pl.start, s.placement[at(a)].start) << what;
    ++firings[{pl.pool, pl.start}];
    const int cu = cu_of(dag, op);
    if (cu >= 0) {
      updates_in_step[{cu, pl.start}].insert(op.update);
      phases_in_step[{cu, pl.start}].insert(op.phase);
    }
  }
  for (const auto& [key, n] : firings) EXPECT_LE(n, s.pools[at(key.first)].count) << what;
  for (const auto& [key, u] : updates_in_step) EXPECT_EQ(u.size(), 1U) << what << ": one computation per activation";
  if (p.unit == UnitKind::serial) {
    for (const auto& [key, ph] : phases_in_step) EXPECT_EQ(ph.size(), 1U) << what << ": R and f phases apart";
  }
}

TEST(Schedule, InvariantsHoldForAllConfigurations) {
  for (const DatapathParams& p : configurations()) {
    for (long points : {1L, 6L}) {
      const DatapathSchedule d = schedule_points(p, 3, points);
      const std::string what = describe(p) + " points=" + std::to_string(points);
      check_cycles(d.dag, d.cycles, what);
      check_paper(d.dag, d.paper, d.params, what);
      EXPECT_GT(d.cycles.utilization, 0.0) << what;
      EXPECT_LE(d.cycles.utilization, 1.0) << what;
      EXPECT_GT(d.paper.utilization, 0.0) << what;
      EXPECT_LE(d.paper.utilization, 1.0) << what;
    }
  }
}

// Fig. 6: round r updates i = mu downto mu-k+1+r from R_i, R_{i-1} (and f) of round r-1.
TEST(Dag, RoundsReadThePreviousRound) {
  DatapathParams p;
  const int k = 4;
  const OpDag dag = build_dag(p, k, 1);
  std::map<std::pair<int, int>, int> update_of;  // (round, slot)
  int loads = 0, updates = 0;
  for (std::size_t u = 0; u < dag.updates.size(); ++u) {
    update_of[{dag.updates[u].round, dag.updates[u].slot}] = static_cast<int>(u);
    (dag.updates[u].load ? loads : updates)++;
  }
  EXPECT_EQ(loads, k);
  EXPECT_EQ(updates, k * (k - 1) / 2);
  for (int r = 1; r < k; ++r) {
    for (int s = r; s < k; ++s) {
      const Update& u = dag.updates[at(update_of.at({r, s}))];
      std::set<int> sources;
      for (int id : u.ops)
        for (int q : dag.ops[at(id)].preds)
          if (dag.ops[at(q)].update != update_of.at({r, s})) sources.insert(dag.ops[at(q)].update);
      EXPECT_TRUE(sources.count(update_of.at({r - 1, s}))) << "R_i^r needs R_i^(r-1), r=" << r;
      EXPECT_TRUE(sources.count(update_of.at({r - 1, s - 1}))) << "R_i^r needs R_(i-1)^(r-1)";
    }
  }
}

TEST(Dag, OperationCountsFollowFig6) {
  DatapathParams p;
  p.postponed_division = false;
  const int k = 3;
  const DatapathSchedule d = schedule_control_point(p, k);
  // Every computation (k loads + k(k-1)/2 updates): T1, T2, U1, U2, G, f and the sum.
  const long computations = k + k * (k - 1) / 2;
  EXPECT_EQ(d.op_counts.at("mul"), 6 * computations);
  EXPECT_EQ(d.op_counts.at("add"), computations);
  EXPECT_EQ(d.op_counts.at("div"), 1);  // d_j = R_mu / f_mu, R as one 4-lane operand
  p.lanes = 1;
  const DatapathSchedule one = schedule_control_point(p, k);
  EXPECT_EQ(one.op_counts.at("mul"), (4 + 2 * 4) * computations);
  EXPECT_EQ(one.op_counts.at("div"), 4);
}

TEST(Schedule, CyclesGrowWithLatency) {
  for (UnitKind unit : {UnitKind::serial, UnitKind::parallel, UnitKind::classic}) {
    for (bool pipelined : {true, false}) {
      DatapathParams p;
      p.unit = unit;
      p.pipelined = pipelined;
      long previous = 0;
      for (int lat = 1; lat <= 6; ++lat) {
        p.mul_latency = lat;
        const long cycles = schedule_control_point(p, 4).cycles.length;
        EXPECT_GE(cycles, previous) << to_string(unit) << " mul=" << lat;
        previous = cycles;
      }
      p.mul_latency = 1;
      const long fast = schedule_control_point(p, 4).cycles.length;
      p.mul_latency = 6;
      EXPECT_GT(schedule_control_point(p, 4).cycles.length, fast) << to_string(unit);
    }
  }
  DatapathParams p;
  p.unit = UnitKind::classic;
  const long d12 = schedule_control_point(p, 4).cycles.length;
  p.div_latency = 20;
  EXPECT_GT(schedule_control_point(p, 4).cycles.length, d12);
}

TEST(Schedule, NonPipelinedUnitsAreSlower) {
  DatapathParams p;
  const long pipelined = schedule_points(p, 4, 8).cycles.length;
  p.pipelined = false;
  EXPECT_GT(schedule_points(p, 4, 8).cycles.length, pipelined);
}

TEST(Schedule, OneLaneCostsMoreThanFour) {
  for (UnitKind unit : {UnitKind::serial, UnitKind::parallel, UnitKind::classic}) {
    DatapathParams p;
    p.unit = unit;
    const DatapathSchedule four = schedule_control_point(p, 4);
    p.lanes = 1;
    const DatapathSchedule one = schedule_control_point(p, 4);
    EXPECT_GT(one.paper.length, four.paper.length) << to_string(unit);
    EXPECT_GT(one.cycles.length, four.cycles.length) << to_string(unit);
  }
}

TEST(Schedule, KnotDifferencesOnTheAddersCostSteps) {
  DatapathParams p;
  const DatapathSchedule table = schedule_control_point(p, 4);
  p.precomputed_knots = false;
  const DatapathSchedule adders = schedule_control_point(p, 4);
  EXPECT_EQ(adders.units.comparators, 1);
  EXPECT_GT(adders.op_counts.at("sub"), 0);
  EXPECT_GT(adders.paper.length, table.paper.length);
  EXPECT_GT(adders.cycles.length, table.cycles.length);
}

TEST(Schedule, FinalDivisionCostsADividerAndTime) {
  DatapathParams p;
  const DatapathSchedule postponed = schedule_control_point(p, 4);
  p.postponed_division = false;
  const DatapathSchedule divided = schedule_control_point(p, 4);
  EXPECT_EQ(divided.units.dividers, 1);
  EXPECT_EQ(divided.paper.length, postponed.paper.length + 1);
  EXPECT_EQ(divided.cycles.length, postponed.cycles.length + p.div_latency);
}

// The cycle schedule overlaps computations on pipelined units; each paper step lasts its
// longest chain, so the steps cost more cycles than the real schedule.
TEST(Schedule, CyclesBeatThePaperSteps) {
  for (UnitKind unit : {UnitKind::serial, UnitKind::parallel, UnitKind::classic}) {
    DatapathParams p;
    p.unit = unit;
    const DatapathSchedule d = schedule_points(p, 4, 8);
    EXPECT_LT(d.cycles.length, d.paper_time.cycles) << to_string(unit);
  }
}

TEST(Schedule, MoreCusAreFasterForTheSerialAlgorithm) {
  DatapathParams p;
  long previous = -1;
  for (int cus = 1; cus <= 4; ++cus) {
    p.cus = cus;
    const long steps = schedule_points(p, 4, 8).paper.length;
    if (previous >= 0) {
      EXPECT_LE(steps, previous) << "cus=" << cus;
    }
    previous = steps;
  }
  p.cus = 1;
  const long one = schedule_points(p, 4, 8).paper.length;
  p.cus = 2;
  EXPECT_LT(schedule_points(p, 4, 8).paper.length, one);
}

TEST(Bisection, CopiesAreRegisterMovesAndPointsOverlap) {
  DatapathParams p;
  p.move_cycles = 2;
  const int k = 4;
  const BisectionTiming t = time_bisection(p, k, 2 * k - 2, 2);
  EXPECT_EQ(t.copy_cycles, 4);
  EXPECT_EQ(t.cycles, t.compute_cycles + t.copy_cycles);
  EXPECT_DOUBLE_EQ(t.microseconds, static_cast<double>(t.cycles) / p.clock_mhz);
  const long single = schedule_control_point(p, k).cycles.length;
  EXPECT_LT(t.compute_cycles, (2 * k - 2) * single) << "consecutive points overlap";
  EXPECT_GT(t.compute_cycles, single);
  p.move_cycles = 0;
  EXPECT_EQ(time_bisection(p, k, 2 * k - 2, 2).copy_cycles, 0) << "copies wired through";
  p.move_cycles = 2;
  const BisectionTiming none = time_bisection(p, k, 0, 3);
  EXPECT_EQ(none.compute_cycles, 0);
  EXPECT_EQ(none.cycles, 6);
}

// With one field of k slots a point waits for its predecessor's last write of each slot;
// a second field lets consecutive points overlap further (the steps cannot: one CU).
TEST(Bisection, SecondRegisterFieldShortensABisection) {
  DatapathParams p;
  const BisectionTiming one = time_bisection(p, 4, 8, 0);
  p.register_fields = 2;
  const BisectionTiming two = time_bisection(p, 4, 8, 0);
  EXPECT_LT(two.cycles, one.cycles);
  EXPECT_EQ(two.paper_steps, one.paper_steps);
  EXPECT_EQ(schedule_control_point(p, 4).cycles.length, 25) << "one point uses one field";
}

TEST(Bisection, TimerMemoizesTheSameTiming) {
  DatapathParams p;
  p.unit = UnitKind::serial;
  BisectionTimer timer(p, 3);
  const BisectionTiming& a = timer.timing(6, 0);
  const BisectionTiming direct = time_bisection(p, 3, 6, 0);
  EXPECT_EQ(a.cycles, direct.cycles);
  EXPECT_EQ(a.paper_steps, direct.paper_steps);
  EXPECT_EQ(&timer.timing(6, 0), &a);
  EXPECT_EQ(timer.params().cus, 1);
}

TEST(Params, BadValuesAreRejected) {
  const auto bad = [](auto mutate, int order = 4) {
    DatapathParams p;
    mutate(p);
    EXPECT_THROW(validate(p, order), std::invalid_argument);
  };
  bad([](DatapathParams&) {}, 1);
  bad([](DatapathParams&) {}, 17);
  bad([](DatapathParams& p) { p.lanes = 0; });
  bad([](DatapathParams& p) { p.lanes = 5; });
  bad([](DatapathParams& p) { p.cus = 5; });
  bad([](DatapathParams& p) { p.algorithm = BisectionAlgorithm::parallel; p.cus = 2; });
  bad([](DatapathParams& p) { p.mul_latency = 0; });
  bad([](DatapathParams& p) { p.clock_mhz = 0.0; });
  bad([](DatapathParams& p) { p.register_fields = 0; });
  bad([](DatapathParams& p) { p.move_cycles = -1; });
  DatapathParams ok;
  EXPECT_NO_THROW(validate(ok, 4));
  EXPECT_EQ(resolve(ok, 4).cus, 1);
  ok.algorithm = BisectionAlgorithm::parallel;
  EXPECT_EQ(resolve(ok, 4).cus, 4);
  EXPECT_THROW(build_dag(ok, 4, 0), std::invalid_argument);
  EXPECT_THROW(time_bisection(ok, 4, -1, 0), std::invalid_argument);
}

}  // namespace
}  // namespace rbsim::datapath

namespace rbsim::datapath {
namespace {

// skip.bezier: a bicubic's de Casteljau bisection (4 curves, both halves) needs no
// multiplier and beats the Oslo schedule of the same points; k(k-1)/2 adds per curve.
TEST(Casteljau, BicubicBisectionIsAddsOnlyAndFasterThanOslo) {
  DatapathParams p;
  const BisectionTiming c = time_casteljau(p, 4, 4, 8);
  const BisectionTiming o = time_bisection(p, 4, 4 * 2 * 3, 8);
  EXPECT_GT(c.compute_cycles, 0);
  EXPECT_LT(c.cycles, o.cycles);
  EXPECT_EQ(c.copy_cycles, o.copy_cycles);
  // 2 adders (one CU), 24 adds, 3 dependent rows: at least 12 issue cycles.
  EXPECT_GE(c.compute_cycles, 12);
  // More adders (the parallel algorithm: k CUs) shorten it; the row chain bounds it below.
  DatapathParams par = p;
  par.algorithm = BisectionAlgorithm::parallel;
  const BisectionTiming cp = time_casteljau(par, 4, 4, 8);
  EXPECT_LT(cp.compute_cycles, c.compute_cycles);
  EXPECT_GE(cp.compute_cycles, 3 * p.add_latency);
  // A non-pipelined adder with latency 2 is busy for both cycles.
  DatapathParams slow = p;
  slow.add_latency = 2;
  slow.pipelined = false;
  EXPECT_GE(time_casteljau(slow, 4, 4, 0).compute_cycles, 24);
}

// skip.polynomial: 3 coordinates instead of 4. With one lane per pass the w lane's passes
// disappear; with 4 lanes a point is one pass either way.
TEST(Casteljau, ThreeCoordinatesNeedFewerPassesWhenLanesAreNarrow) {
  DatapathParams p;
  p.lanes = 1;
  DatapathParams q = p;
  q.coords = 3;
  EXPECT_LT(time_bisection(q, 4, 6, 2).cycles, time_bisection(p, 4, 6, 2).cycles);
  EXPECT_LT(time_casteljau(q, 4, 4, 8).cycles, time_casteljau(p, 4, 4, 8).cycles);
  p.lanes = q.lanes = 4;
  EXPECT_EQ(time_bisection(q, 4, 6, 2).cycles, time_bisection(p, 4, 6, 2).cycles);
  q.coords = 5;
  EXPECT_THROW(validate(q, 4), std::invalid_argument);
}

}  // namespace
}  // namespace rbsim::datapath
