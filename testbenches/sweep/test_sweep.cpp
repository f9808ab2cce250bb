// The sweep library in process: grid expansion order, explicit and random points, inline
// run configs keeping the sweep file's line numbers, point ids (same settings, same id),
// invalid combinations recorded rather than fatal, the Pareto front and CSV quoting; the
// sweep folder's lock (refused while its owner lives, taken over when it is gone) and the
// Slurm failure reasons read from sacct and scontrol.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include <fstream>

#include <nlohmann/json.hpp>

#include "scene/input_error.h"
#include "sweep/executor.h"
#include "sweep/layout.h"
#include "sweep/lock.h"
#include "sweep/plan.h"
#include "sweep/results.h"
#include "sweep/sweep_file.h"

namespace {

using namespace rbsim::sweep;

const std::string kQuick = std::string(RBSIM_SOURCE_DIR) + "/configs/run/quick.yaml";
const std::string kHere = std::string(RBSIM_BINARY_DIR) + "/s.yaml";

std::string error_of(const std::string& text) {
  try {
    make_plan(parse_sweep_text(text, kHere));
  } catch (const rbsim::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepFile, GridIsFullFactorialInFileOrderThenPointsThenRandom) {
  const SweepFile s = parse_sweep_text("run: " + kQuick +
                                           "\ngrid:\n  intersect.max_depth: [4, 5]\n"
                                           "  arch.intersection_units: [1, 2, 4]\n"
                                           "points: [{intersect.leaf: box}]\n"
                                           "random: {count: 4, seed: 3, ranges: {render.ambient: [0, 0.5], "
                                           "arch.offchip_memory.latency_cycles: [5, 9]}}\n",
                                       kHere);
  ASSERT_EQ(s.points.size(), 6u + 1u + 4u);
  EXPECT_EQ(s.axes, (std::vector<std::string>{"intersect.max_depth", "arch.intersection_units",
                                               "intersect.leaf", "render.ambient",
                                               "arch.offchip_memory.latency_cycles"}));
  // The last axis varies fastest.
  EXPECT_EQ(s.points[0][0].value, "4");
  EXPECT_EQ(s.points[0][1].value, "1");
  EXPECT_EQ(s.points[1][1].value, "2");
  EXPECT_EQ(s.points[3][0].value, "5");
  EXPECT_EQ(s.points[3][1].value, "1");
  EXPECT_EQ(s.points[6][0].key, "intersect.leaf");
  for (std::size_t i = 7; i < s.points.size(); ++i) {
    const double ambient = std::stod(s.points[i][0].value);
    const int latency = std::stoi(s.points[i][1].value);
    EXPECT_GE(ambient, 0.0);
    EXPECT_LE(ambient, 0.5);
    EXPECT_GE(latency, 5);
    EXPECT_LE(latency, 9);
    EXPECT_EQ(s.points[i][1].value.find('.'), std::string::npos);  // integer bounds: integers
  }
  // The same seed draws the same points; another seed others.
  const SweepFile again = parse_sweep_text(s.text, kHere);
  EXPECT_EQ(again.points[8][0].value, s.points[8][0].value);
}

TEST(SweepPlan, SameSettingsSameIdAndInvalidCombinationsAreRecorded) {
  const SweepFile s = parse_sweep_text(
      "run: " + kQuick +
          "\nset: {camera.width: 8, camera.height: 6}\n"
          "points:\n"
          "  - {intersect.max_depth: 5}\n"
          "  - {intersect.max_depth: 6}\n"
          "  - {intersect.max_depth: 5, arch: baseline}\n"  // baseline is the base's arch: a duplicate
          "  - {arith.format: fixed, arith.int_bits: 40, arith.frac_bits: 40}\n",
      kHere);
  const SweepPlan plan = make_plan(s);
  ASSERT_EQ(plan.points.size(), 3u);
  EXPECT_EQ(plan.duplicates, 1);
  EXPECT_NE(plan.points[0].id, plan.points[1].id);
  EXPECT_EQ(plan.points[0].id, make_plan(s).points[0].id);  // stable
  EXPECT_EQ(plan.points[0].id.size(), 16u);
  EXPECT_TRUE(plan.points[0].error.empty());
  EXPECT_NE(plan.points[0].config_text.find("max_depth: 5"), std::string::npos);
  EXPECT_NE(plan.points[2].error.find("int_bits + arith.frac_bits"), std::string::npos) << plan.points[2].error;
  EXPECT_TRUE(plan.points[2].config_text.empty());
}

// A sweep file named by a path relative to the working directory, with a scene axis
// relative to the file (configs/sweeps/table1.yaml run from the source tree): the axis
// value is read again as the base config's `scene:`, relative to the same folder.
TEST(SweepPlan, SceneAxisRelativeToASweepFileNamedRelatively) {
  const std::filesystem::path old = std::filesystem::current_path();
  std::filesystem::current_path(RBSIM_SOURCE_DIR);
  const SweepFile s = parse_sweep_text(
      "run: {arch: baseline, scene: scenes/order2.yaml, camera: {width: 8, height: 6}}\n"
      "grid: {scene: [scenes/order2.yaml, scenes/order3.yaml]}\n",
      "configs/sweeps/inline.yaml");
  const SweepPlan plan = make_plan(s);
  std::filesystem::current_path(old);
  ASSERT_EQ(plan.points.size(), 2u);
  for (const PlannedPoint& p : plan.points) EXPECT_TRUE(p.error.empty()) << p.error;
}

TEST(SweepPlan, AnArchValueThatBreaksOnlyACrossKeyRuleIsTheCombinationsProblem) {
  // onchip_entries 4 alone breaks high_watermark <= onchip_entries (16 in baseline); with
  // high_watermark 4 it is valid. Out-of-range values are the file's error whatever else.
  const SweepFile s = parse_sweep_text(
      "run: " + kQuick +
          "\nset: {camera.width: 8, camera.height: 6}\n"
          "grid:\n  arch.control_point_stack.onchip_entries: [4, 16]\n"
          "  arch.control_point_stack.high_watermark: [4, 16]\n",
      kHere);
  const SweepPlan plan = make_plan(s);
  ASSERT_EQ(plan.points.size(), 4u);
  EXPECT_TRUE(plan.points[0].error.empty()) << plan.points[0].error;  // 4, 4
  EXPECT_NE(plan.points[1].error.find("high_watermark 16 exceeds onchip_entries 4"), std::string::npos)
      << plan.points[1].error;
  EXPECT_TRUE(plan.points[2].error.empty());  // 16, 4
  EXPECT_TRUE(plan.points[3].error.empty());  // 16, 16
  const std::string e = error_of("run: " + kQuick + "\ngrid:\n  arch.control_point_stack.onchip_entries: [4, 0]\n");
  EXPECT_NE(e.find("s.yaml:3: arch.control_point_stack.onchip_entries: control_point_stack.onchip_entries: 0 out of range"),
            std::string::npos)
      << e;
}

TEST(SweepPlan, InlineRunConfigErrorsNameTheSweepFilesLines) {
  const std::string e = error_of(
      "# a comment\n"
      "run:\n"
      "  shapes: [{sphere: {center: [0, 0, 0], radius: 1}}]\n"
      "  camera: {width: 8, height: 6}\n"
      "  lights: [{point: {position: [0, -5, 0], colour: [1, 1, 1]}}]\n"
      "grid: {intersect.max_depth: [4]}\n");
  EXPECT_NE(e.find("s.yaml:5: point: unknown key 'colour'"), std::string::npos) << e;
  EXPECT_EQ(error_of("run:\n  shapes: [{sphere: {center: [0, 0, 0], radius: 1}}]\n"
                     "  camera: {width: 8, height: 6}\ngrid: {intersect.max_depth: [4]}\n"),
            "");
}

// A sweep file is read by the strict reader every config file goes through
// (scene/yaml_input.h): a second document and aliases that never end are FILE:LINE errors.
TEST(SweepFile, SecondDocumentAndEndlessAliasAreFileLineErrors) {
  const std::string head = "run: " + kQuick + "\n";
  EXPECT_EQ(error_of(head + "grid: {intersect.max_depth: [4]}\n---\ngrid: {intersect.max_depth: [5]}\n"),
            kHere + ":4: a second YAML document: a file holds one (remove the '---' line)");
  const std::string endless = error_of(head + "set: &s {a: *s}\ngrid: {intersect.max_depth: [4]}\n");
  EXPECT_EQ(endless.rfind(kHere + ":2: an alias inside the node its anchor names", 0), 0u) << endless;
  // An alias that expands within the limit is fine.
  EXPECT_EQ(parse_sweep_text(head + "grid:\n  intersect.max_depth: &d [4, 5]\n"
                                   "  intersect.newton_iterations: *d\n",
                             kHere)
                .points.size(),
            4u);
  // The shared strict-map check: map-ness with the node's kind, names and known keys.
  EXPECT_EQ(error_of(head + "grid: [4]\n"), kHere + ":2: grid: expected a map, got a list");
  EXPECT_EQ(error_of(head + "random: {count: 2, sed: 1, ranges: {render.ambient: [0, 1]}}\n"),
            kHere + ":2: random: unknown key 'sed' (expected count, seed, ranges)");
}

// An arch value is a file by the rule of --arch and a run config's arch: (is_file_spec):
// made absolute against the sweep file's folder; a built-in name stays a name.
TEST(SweepFile, ArchValuesAreFilesByTheOneSpecRule) {
  const SweepFile s = parse_sweep_text(
      "run: " + kQuick + "\ngrid: {arch: [small_stack, mine.yml, sub/a.yaml, b.yaml]}\n", kHere);
  ASSERT_EQ(s.points.size(), 4u);
  const std::string dir = std::string(RBSIM_BINARY_DIR) + "/";
  EXPECT_EQ(s.points[0][0].value, "small_stack");
  EXPECT_EQ(s.points[1][0].value, dir + "mine.yml");
  EXPECT_EQ(s.points[2][0].value, dir + "sub/a.yaml");
  EXPECT_EQ(s.points[3][0].value, dir + "b.yaml");
}

// A manifest names each point's kind by the same table as to_string(PointKind), and reads
// every kind back.
TEST(SweepLayout, ManifestKeepsEveryPointKind) {
  SweepFile s;
  s.path = kHere;
  SweepPlan plan;
  for (const auto& n : kPointKindNames) {
    PlannedPoint p;
    p.id = std::string("id_") + n.name;
    p.kind = n.value;
    plan.points.push_back(p);
  }
  plan.reference = plan.points[1];
  plan.reference_id = plan.reference.id;
  const nlohmann::json j = manifest_json(plan, s);
  EXPECT_EQ(j.at("points").at(2).at("kind"), "check_at");
  const std::string path = std::string(RBSIM_BINARY_DIR) + "/kinds_sweep.json";
  std::ofstream(path) << j.dump(1);
  const SweepPlan back = read_manifest(path);
  ASSERT_EQ(back.points.size(), plan.points.size());
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    EXPECT_EQ(back.points[i].kind, plan.points[i].kind) << plan.points[i].id;
  }
  EXPECT_EQ(back.reference.kind, PointKind::reference);
  // A kind no rbsim writes is a broken manifest, not silently a plain point.
  nlohmann::json bad = j;
  bad["points"][0]["kind"] = "bogus";
  std::ofstream(path) << bad.dump(1);
  try {
    read_manifest(path);
    ADD_FAILURE() << "an unknown point kind was read";
  } catch (const rbsim::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": malformed sweep manifest: point id_point: unknown kind 'bogus'");
  }
  std::filesystem::remove(path);
}

TEST(SweepResults, ParetoFrontKeepsTheNonDominatedAndTies) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::vector<double>> v = {
      {1, 5}, {2, 2}, {5, 1}, {3, 3}, {2, 2}, {6, 6}, {1, inf}};
  EXPECT_EQ(pareto_front(v), (std::vector<std::size_t>{0, 1, 2, 4}));
  EXPECT_EQ(pareto_front({{1, 1}}), (std::vector<std::size_t>{0}));
}

TEST(SweepResults, CsvQuotesOnlyCellsThatNeedIt) {
  Table t;
  t.header = {"point", "error"};
  t.rows = {{"a", "x: 1, y"}, {"b", "say \"no\""}, {"c", ""}};
  EXPECT_EQ(csv_text(t), "point,error\na,\"x: 1, y\"\nb,\"say \"\"no\"\"\"\nc,\n");
}

namespace fs = std::filesystem;

struct LockFolder : ::testing::Test {
  fs::path dir = fs::path(RBSIM_BINARY_DIR) / ("lock-test-" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  void write_lock(long pid, const std::string& host) const {
    std::ofstream(dir / kLockFile) << "pid " << pid << "\nhost " << host << "\nstart 1\n";
  }
  std::string error_taking() const {
    try {
      SweepLock lock(dir);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  std::string host() const {
    char buf[256] = {};
    ::gethostname(buf, sizeof(buf) - 1);
    return buf;
  }
};

TEST_F(LockFolder, HeldWhileTheSweepRunsAndRemovedAfter) {
  {
    const SweepLock lock(dir);
    std::ifstream in(dir / kLockFile);
    std::string key;
    long pid = 0;
    in >> key >> pid;
    EXPECT_EQ(pid, ::getpid());
    const std::string e = error_taking();  // a live owner (this process)
    EXPECT_NE(e.find("another rbsim sweep is writing into this folder (pid " + std::to_string(::getpid())),
              std::string::npos)
        << e;
  }
  EXPECT_FALSE(fs::exists(dir / kLockFile));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);  // no temporaries
}

TEST_F(LockFolder, ADeadOwnersLockIsTakenOverAnotherHostsIsNot) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // a pid that no process has now
  write_lock(child, host());
  testing::internal::CaptureStderr();
  EXPECT_EQ(error_taking(), "");
  EXPECT_NE(testing::internal::GetCapturedStderr().find("taking over a stale lock of pid " + std::to_string(child)),
            std::string::npos);
  write_lock(child, "some-other-host");  // its pid cannot be checked from here
  EXPECT_NE(error_taking().find("on host some-other-host"), std::string::npos);
  write_lock(::getppid(), host());  // alive, but started at another time than the lock says
  EXPECT_EQ(error_taking(), "") << "a reused pid is not the owner";
}

TEST(SlurmExecutor, FailureReasonsFromSacctAndScontrol) {
  EXPECT_EQ(reason_from_sacct("TIMEOUT|0:0\n"), "Slurm state TIMEOUT (exit 0:0; sacct)");
  EXPECT_EQ(reason_from_sacct("NODE_FAIL|0:0\nOUT_OF_MEMORY|0:125\n"), "Slurm state OUT_OF_MEMORY (exit 0:125; sacct)");
  EXPECT_EQ(reason_from_sacct(""), "");
  EXPECT_EQ(reason_from_scontrol("JobId=7 ArrayJobId=6 ArrayTaskId=1 JobName=rbsim-sweep JobState=FAILED "
                                 "Reason=NonZeroExitCode Dependency=(null) DerivedExitCode=0:0 ExitCode=1:0 Nice=0\n"),
            "Slurm state FAILED, reason NonZeroExitCode (exit 1:0; scontrol, no accounting)");
  EXPECT_EQ(reason_from_scontrol("JobId=7 JobState=TIMEOUT Reason=TimeLimit ExitCode=0:15"),
            "Slurm state TIMEOUT, reason TimeLimit (exit 0:15; scontrol, no accounting)");
  EXPECT_EQ(reason_from_scontrol("slurm_load_jobs error: Invalid job id specified\n"), "");
}

}  // namespace
