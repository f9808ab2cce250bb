// The gem5-style stats framework: groups by module path, scalars, formulas evaluated at
// dump time, histograms, and the stats.json / stats.txt dump.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/stats.h"

namespace rbsim::sim::stats {
namespace {

TEST(Stats, ScalarCountsAndTracksMaximum) {
  Registry registry;
  Group g("top.unit", registry);
  Scalar ops(g, "operations", "count", "operations");
  Scalar depth(g, "max_depth", "entry", "deepest");
  ++ops;
  ops += 41;
  depth.sample_max(3);
  depth.sample_max(7);
  depth.sample_max(5);
  EXPECT_EQ(ops.value(), 42);
  EXPECT_EQ(depth.value(), 7);
  EXPECT_EQ(g.scalar("operations"), 42);
  EXPECT_THROW(g.scalar("missing"), std::logic_error);
  registry.reset();
  EXPECT_EQ(ops.value(), 0);
}

TEST(Stats, FormulaIsEvaluatedAtDumpNotAtDefinition) {
  Registry registry;
  double cycles = 0.0;
  registry.set_clock([&] { return cycles; });
  Group g("top.unit", registry);
  Scalar busy(g, "busy_cycles", "cycle", "busy");
  Formula util(g, "utilization", "ratio", "busy / simulated", utilization_rule());
  EXPECT_EQ(util.value(), 0.0);  // 0/0 of an idle unit is reported as 0, not NaN
  busy += 25;
  cycles = 100.0;
  EXPECT_DOUBLE_EQ(util.value(), 0.25);
  EXPECT_DOUBLE_EQ(registry.to_json()["top.unit"]["utilization"]["value"].get<double>(), 0.25);
}

// Two processes' states merge into one process's: counts add, maxima take the maximum, and
// a formula is its rule over the merged values (a ratio of sums, not a sum of ratios).
TEST(Stats, MergedStatesRecomputeFormulasByTheirRule) {
  auto state_of = [](std::int64_t busy_cycles, std::int64_t depth, double cycles) {
    Registry registry;
    registry.set_clock([cycles] { return cycles; });
    Group g("top.unit", registry, "a_role");
    Scalar busy(g, "busy_cycles", "cycle", "busy");
    Scalar max_depth(g, "max_depth", "entry", "deepest");
    Formula util(g, "utilization", "ratio", "busy / simulated", utilization_rule());
    busy += busy_cycles;
    max_depth.sample_max(depth);
    return registry.state();
  };
  const nlohmann::json a = state_of(30, 4, 100.0), b = state_of(10, 9, 300.0);
  EXPECT_EQ(a[0]["role"], "a_role");
  const nlohmann::json m = merge_states({a, b}, {100, 300});
  const StateInputs in(m[0]["stats"], 400.0);
  EXPECT_EQ(in.scalar("busy_cycles"), 40.0);
  EXPECT_EQ(m[0]["stats"][1]["value"], 9);  // max_ takes the maximum
  EXPECT_DOUBLE_EQ(m[0]["stats"][2]["value"].get<double>(), 40.0 / 400.0);
  EXPECT_DOUBLE_EQ(evaluate(utilization_rule(), in), 40.0 / 400.0);
  // The text of a state is the text of the registry it came from.
  EXPECT_NE(text_of_state(m).find("top.unit.utilization"), std::string::npos);
  EXPECT_THROW(merge_states({a, nlohmann::json::array()}, {1, 1}), std::logic_error);
}

TEST(Stats, HistogramBucketsAndSummary) {
  Registry registry;
  Group g("top", registry);
  Histogram h(g, "cycles_per_ray", "cycle", "cycles per ray", 10, 3);
  for (int v : {0, 9, 10, 25, 29, 30, 1000}) h.sample(v);
  EXPECT_EQ(h.count(), 7);
  EXPECT_EQ(h.min(), 0);
  EXPECT_EQ(h.max(), 1000);
  EXPECT_EQ(h.sum(), 1103);
  ASSERT_EQ(h.buckets().size(), 4u);  // 3 buckets + overflow
  EXPECT_EQ(h.buckets()[0], 2);       // 0, 9
  EXPECT_EQ(h.buckets()[1], 1);       // 10
  EXPECT_EQ(h.buckets()[2], 2);       // 25, 29
  EXPECT_EQ(h.buckets()[3], 2);       // 30, 1000
  EXPECT_THROW(Histogram(g, "bad", "cycle", "bad", 0, 3), std::invalid_argument);
}

TEST(Stats, GroupsAndStatsMustBeUnique) {
  Registry registry;
  Group g("top.a", registry);
  Scalar s(g, "x", "count", "x");
  EXPECT_THROW(Scalar(g, "x", "count", "again"), std::logic_error);
  EXPECT_THROW(Group("top.a", registry), std::logic_error);
  {
    Group b("top.b", registry);
    EXPECT_NE(registry.find("top.b"), nullptr);
  }
  EXPECT_EQ(registry.find("top.b"), nullptr);  // a destroyed module leaves the registry
}

TEST(Stats, DumpWritesJsonAndText) {
  Registry registry;
  Group g("top.subdivision.bisect_u", registry);
  Scalar busy(g, "busy_cycles", "cycle", "cycles the unit computed");
  busy += 1234;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rbsim_stats_" + std::to_string(::getpid()));
  registry.dump(dir.string());
  std::ifstream json_in(dir / "stats.json");
  const auto j = nlohmann::json::parse(json_in);
  const auto& stat = j.at("top.subdivision.bisect_u").at("busy_cycles");
  EXPECT_EQ(stat.at("value").get<int>(), 1234);
  EXPECT_EQ(stat.at("unit").get<std::string>(), "cycle");
  EXPECT_EQ(stat.at("description").get<std::string>(), "cycles the unit computed");
  std::ifstream text_in(dir / "stats.txt");
  std::stringstream text;
  text << text_in.rdbuf();
  EXPECT_NE(text.str().find("top.subdivision.bisect_u.busy_cycles"), std::string::npos);
  EXPECT_NE(text.str().find("1234  # cycles the unit computed (cycle)"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rbsim::sim::stats
