// Tables 1 and 2 of the paper, reproduced from the schedule of the modified Oslo
// algorithm's operations (the expected values below are the paper's formulas; the
// library never sees them).
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "datapath/schedule.h"

namespace rbsim::datapath {
namespace {

struct Table1Entry {
  BisectionAlgorithm algorithm;
  UnitKind unit;
  long m, a, s;  // paper's M, A, S for the given k
};

Table1Entry paper_table1(BisectionAlgorithm alg, UnitKind unit, long k) {
  if (alg == BisectionAlgorithm::serial && unit == UnitKind::serial) return {alg, unit, 2, 2, 2 * k * (k + 1)};
  if (alg == BisectionAlgorithm::serial) return {alg, unit, 6, 2, k * (k + 1) / 2};
  if (unit == UnitKind::serial) return {alg, unit, 2 * k, 2 * k, 4 * k};
  return {alg, unit, 6 * k, 2 * k, k};
}

class Table1 : public ::testing::TestWithParam<std::tuple<BisectionAlgorithm, UnitKind, int>> {};

TEST_P(Table1, MultipliersAddersStepsAndProduct) {
  const auto [alg, unit, k] = GetParam();
  DatapathParams p;
  p.algorithm = alg;
  p.unit = unit;
  const DatapathSchedule d = schedule_control_point(p, k);
  const Table1Entry want = paper_table1(alg, unit, k);
  EXPECT_EQ(d.units.multipliers, want.m);
  EXPECT_EQ(d.units.adders, want.a);
  EXPECT_EQ(d.units.dividers, 0);
  EXPECT_EQ(d.paper.length, want.s);
  EXPECT_EQ(d.units.multipliers * d.paper.length, want.m * want.s);
  // M·S column: 4k(k+1), 3k(k+1), 8k², 6k².
  const long kk = k;
  const long ms = alg == BisectionAlgorithm::serial ? (unit == UnitKind::serial ? 4 : 3) * kk * (kk + 1)
                                           : (unit == UnitKind::serial ? 8 : 6) * kk * kk;
  EXPECT_EQ(d.units.multipliers * d.paper.length, ms);
}

INSTANTIATE_TEST_SUITE_P(
    Paper, Table1,
    ::testing::Combine(::testing::Values(BisectionAlgorithm::serial, BisectionAlgorithm::parallel),
                       ::testing::Values(UnitKind::serial, UnitKind::parallel),
                       ::testing::Values(2, 3, 4, 5)),
    [](const auto& test) {
      return to_string(std::get<0>(test.param)) + "Algorithm_" + to_string(std::get<1>(test.param)) +
             "Cu_k" + std::to_string(std::get<2>(test.param));
    });

// The paper's step counts do not depend on how fast the units are.
TEST(Table1, StepsIndependentOfLatencies) {
  for (UnitKind unit : {UnitKind::serial, UnitKind::parallel}) {
    DatapathParams fast, slow;
    fast.unit = slow.unit = unit;
    fast.mul_latency = 1;
    slow.mul_latency = 9;
    slow.add_latency = 4;
    slow.pipelined = false;
    EXPECT_EQ(schedule_control_point(fast, 4).paper.length, schedule_control_point(slow, 4).paper.length);
  }
}

// The paper's choice: one parallel CU minimises M·S among the four alternatives.
TEST(Table1, OneParallelCuHasTheSmallestProduct) {
  for (int k = 2; k <= 5; ++k) {
    long best = -1;
    std::string best_name;
    for (BisectionAlgorithm alg : {BisectionAlgorithm::serial, BisectionAlgorithm::parallel}) {
      for (UnitKind unit : {UnitKind::serial, UnitKind::parallel}) {
        DatapathParams p;
        p.algorithm = alg;
        p.unit = unit;
        const DatapathSchedule d = schedule_control_point(p, k);
        const long ms = d.units.multipliers * d.paper.length;
        if (best < 0 || ms < best) {
          best = ms;
          best_name = to_string(alg) + "/" + to_string(unit);
        }
      }
    }
    EXPECT_EQ(best_name, "serial/parallel") << "k=" << k;
  }
}

struct Table2Column {
  UnitKind unit;
  int m, a, d;
  const char* time;
};

TEST(Table2, UnitsAndTimePerUpdate) {
  const Table2Column columns[] = {{UnitKind::classic, 2, 2, 1, "1D + 1M"},
                                  {UnitKind::serial, 2, 2, 0, "4M"},
                                  {UnitKind::parallel, 6, 2, 0, "2M"}};
  for (const Table2Column& c : columns) {
    for (int k = 2; k <= 5; ++k) {
      DatapathParams p;
      p.unit = c.unit;
      const DatapathSchedule d = schedule_control_point(p, k);
      EXPECT_EQ(d.units.multipliers, c.m) << to_string(c.unit);
      EXPECT_EQ(d.units.adders, c.a) << to_string(c.unit);
      EXPECT_EQ(d.units.dividers, c.d) << to_string(c.unit);
      EXPECT_EQ(to_string(d.time_per_update), c.time) << to_string(c.unit) << " k=" << k;
      EXPECT_EQ(d.time_per_update.add, 1) << "the one sum of R_i is on the path";
    }
  }
}

// The estimate is the latency sum along the schedule's steps, so the symbolic count holds
// for any latencies that keep the same chains longest.
TEST(Table2, EstimateIsALatencySum) {
  DatapathParams p;
  p.unit = UnitKind::serial;
  p.mul_latency = 5;
  const DatapathSchedule d = schedule_control_point(p, 3);
  EXPECT_EQ(to_string(d.time_per_update), "4M");
  EXPECT_EQ(d.time_per_update.cycles, 4 * 5);
  p.unit = UnitKind::classic;
  p.div_latency = 7;
  const DatapathSchedule c = schedule_control_point(p, 3);
  EXPECT_EQ(c.time_per_update.cycles, 5 + 7);
}

TEST(Table2, ModifiedSerialSlowerParallelFasterThanClassic) {
  // "Either it is only a little bit slower but needs less silicon or it needs more chip
  // area but is faster": with a divider as slow as two multiplications.
  DatapathParams p;
  p.mul_latency = 3;
  p.div_latency = 6;
  const auto per_update = [&p](UnitKind u) {
    p.unit = u;
    return schedule_control_point(p, 4).time_per_update.cycles;
  };
  const long classic = per_update(UnitKind::classic);
  EXPECT_GT(per_update(UnitKind::serial), classic);
  EXPECT_LT(per_update(UnitKind::parallel), classic);
}

}  // namespace
}  // namespace rbsim::datapath
