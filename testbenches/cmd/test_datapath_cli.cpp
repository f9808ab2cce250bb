// `rbsim datapath` run as a real process: one JSON object on stdout,
// exit 2 with one error line for bad flag values.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "cli_harness.h"

namespace {

using Result = rbsim::cli_test::CommandResult;

// `rbsim datapath ARGS` from a fresh temporary folder (the shared CLI harness).
class DatapathCli : public rbsim::cli_test::CliTest {
 protected:
  Result run_rbsim(const std::string& args) const { return rbsim("datapath " + args); }
  nlohmann::json json_of(const std::string& args) const {
    const Result r = run_rbsim(args);
    EXPECT_EQ(r.code, 0) << args;
    return nlohmann::json::parse(r.out);
  }
};

TEST_F(DatapathCli, PrintsTable1EntryAndCycles) {
  const nlohmann::json j = json_of("--order 4 --algorithm serial --unit parallel");
  EXPECT_EQ(j.at("multipliers"), 6);
  EXPECT_EQ(j.at("adders"), 2);
  EXPECT_EQ(j.at("dividers"), 0);
  EXPECT_EQ(j.at("steps_per_control_point"), 10);  // k(k+1)/2
  EXPECT_EQ(j.at("multiplier_steps_product"), 60);  // 3k(k+1)
  EXPECT_EQ(j.at("time_estimate"), "2M");
  EXPECT_GT(j.at("cycles_per_control_point").get<long>(), 0);
  EXPECT_LT(j.at("cycles_per_control_point").get<long>(), j.at("paper_steps_in_cycles").get<long>());
  EXPECT_GT(j.at("utilization").get<double>(), 0.0);
  EXPECT_LE(j.at("utilization").get<double>(), 1.0);
  EXPECT_EQ(j.at("params").at("cus"), 1);
  EXPECT_EQ(j.at("params").at("mul_latency"), 3);
  EXPECT_EQ(j.at("params").at("pipelined"), true);
  EXPECT_EQ(j.at("bisection").at("new_points"), 8);
}

TEST_F(DatapathCli, ParallelSerialAndClassic) {
  const nlohmann::json ps = json_of("--order 3 --algorithm parallel --unit serial");
  EXPECT_EQ(ps.at("multipliers"), 6);  // 2k
  EXPECT_EQ(ps.at("steps_per_control_point"), 12);  // 4k
  EXPECT_EQ(ps.at("time_estimate"), "4M");
  const nlohmann::json pc = json_of("--order 3 --algorithm parallel --unit classic");
  EXPECT_EQ(pc.at("dividers"), 3);  // k classic CUs
  EXPECT_EQ(pc.at("time_estimate"), "1D + 1M");
}

TEST_F(DatapathCli, ExtraFlagsReachTheSchedule) {
  const nlohmann::json base = json_of("--order 4 --algorithm serial --unit parallel");
  const nlohmann::json slow = json_of("--order 4 --algorithm serial --unit parallel --mul-latency 6 "
                                      "--lanes 2 --pipelined false --clock-mhz 40 --accounting paper");
  EXPECT_EQ(slow.at("params").at("lanes"), 2);
  EXPECT_EQ(slow.at("params").at("clock_mhz"), 40.0);
  EXPECT_EQ(slow.at("accounting"), "paper");
  EXPECT_EQ(slow.at("utilization"), slow.at("paper").at("utilization"));
  EXPECT_GT(slow.at("cycles_per_control_point").get<long>(), base.at("cycles_per_control_point").get<long>());
  EXPECT_GT(slow.at("steps_per_control_point").get<long>(), base.at("steps_per_control_point").get<long>());
}

TEST_F(DatapathCli, BadValuesExitTwo) {
  for (const char* args : {"--order 1", "--order x", "--unit foo", "--algorithm diagonal", "--lanes 5",
                           "--algorithm parallel --cus 2", "--mul-latency 0", "--pipelined maybe",
                           "--copied-points -1"}) {
    const Result r = run_rbsim(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args << ": no JSON on a bad value";
  }
}

}  // namespace
