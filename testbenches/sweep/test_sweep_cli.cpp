// `rbsim sweep` end to end with the real executable, on 16x12 frames of the quick scene
// (intersect.max_depth 6) so each point is a fraction of a second: a point's cycles equal
// a plain `rbsim run` with the same settings; a rerun runs nothing and a changed file only
// the new points; failing points (invalid, timeout) are recorded and the rest finish;
// pareto.csv is the non-dominated set of results.csv (per workload; suite.csv the designs'
// means over the workloads); bad sweep files are FILE:LINE errors
// that write nothing; Ctrl-C stops cleanly and a rerun resumes; --collect rebuilds the
// same tables; --check-at adds lt's error against at.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_harness.h"

namespace {

namespace fs = std::filesystem;
using rbsim::cli_test::CommandResult;
using rbsim::cli_test::slurp;

// A CSV file as header -> column maps, one per row (RFC 4180 quotes).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};

Csv read_csv(const fs::path& path) {
  Csv csv;
  const std::string text = slurp(path);
  std::vector<std::vector<std::string>> lines(1);
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      lines.back().push_back(cell);
      cell.clear();
    } else if (c == '\n') {
      lines.back().push_back(cell);
      cell.clear();
      lines.emplace_back();
    } else {
      cell += c;
    }
  }
  if (lines.back().empty()) lines.pop_back();
  if (lines.empty()) return csv;
  csv.header = lines[0];
  for (std::size_t r = 1; r < lines.size(); ++r) {
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < csv.header.size() && c < lines[r].size(); ++c) row[csv.header[c]] = lines[r][c];
    csv.rows.push_back(row);
  }
  return csv;
}

const std::string kQuick = std::string(RBSIM_SOURCE_DIR) + "/configs/run/quick.yaml";

// The sweep file's head: the quick scene at 16x12, shallow subdivision (the points' own
// keys would override set:, but the tables would then show the depth in no column).
std::string head(bool fixed_depth = true) {
  return "run: " + kQuick + "\nset: {camera.width: 16, camera.height: 12" +
         (fixed_depth ? ", intersect.max_depth: 6" : "") + "}\n";
}

class SweepCli : public rbsim::cli_test::CliTest {
 protected:
  CommandResult sweep(const std::string& args) const { return rbsim("sweep " + args); }
  // Modification times of every point's report.json (a rerun that runs a point rewrites it).
  std::map<std::string, fs::file_time_type> report_times(const std::string& out) const {
    std::map<std::string, fs::file_time_type> times;
    for (const auto& e : fs::directory_iterator(dir_ / out / "points")) {
      if (fs::exists(e.path() / "report.json")) times[e.path().filename().string()] = fs::last_write_time(e.path() / "report.json");
    }
    return times;
  }
};

TEST_F(SweepCli, CyclesOfEveryPointEqualAPlainRunWithTheSameSettings) {
  write("s.yaml", head() +
                      "grid:\n"
                      "  arch.intersection_units: [1, 2]\n"
                      "  skip.bezier: [true, false]\n"
                      "points:\n"
                      "  - {arch: small_stack, arch.subdivision.bisecting_unit.mul_latency: 5,\n"
                      "     arch.host_interface.patch_cache_entries: 4}\n");
  const CommandResult r = sweep("s.yaml --out sw --jobs 2 --no-html --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv csv = read_csv(dir_ / "sw" / "results.csv");
  ASSERT_EQ(csv.rows.size(), 5u);
  std::set<std::string> distinct;
  for (const auto& row : csv.rows) {
    EXPECT_EQ(row.at("status"), "ok");
    std::string args = "run " + kQuick +
                       " --set camera.width=16 --set camera.height=12 --set intersect.max_depth=6"
                       " --no-html --no-progress --out plain --force";
    args += " --set arch.intersection_units=" + row.at("arch.intersection_units");
    args += " --set skip.bezier=" + row.at("skip.bezier");
    args += " --arch " + row.at("arch");
    if (row.at("arch") == "small_stack")
      args += " --set arch.subdivision.bisecting_unit.mul_latency=5"
              " --set arch.host_interface.patch_cache_entries=4";
    const CommandResult plain = rbsim(args);
    ASSERT_EQ(plain.code, 0) << plain.err;
    const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "plain" / "report.json"));
    EXPECT_EQ(row.at("cycles"), j["frame"]["cycles"].dump()) << args;
    EXPECT_EQ(row.at("ray_cycles"), j["frame"]["ray_cycles"].dump()) << args;
    EXPECT_EQ(row.at("host_interface.bytes"), j["host_interface"]["bytes"].dump()) << args;
    // The cache's hits only where the point has a cache (an empty cell elsewhere).
    const nlohmann::json& host = j["host_interface"];
    EXPECT_EQ(row.at("host_interface.patch_cache_hits"),
              host.contains("patch_cache_hits") ? host["patch_cache_hits"].dump() : "")
        << args;
    EXPECT_EQ(host.contains("patch_cache_hits"), row.at("arch") == "small_stack") << args;
    distinct.insert(row.at("cycles"));
  }
  EXPECT_GE(distinct.size(), 2u);  // the axes change the cycles: the comparison means something
  // Each point folder is an ordinary run folder whose config runs the same frame again.
  const std::string id = csv.rows[0].at("point");
  EXPECT_TRUE(fs::is_regular_file(dir_ / "sw" / "configs" / (id + ".yaml")));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "sw" / "points" / id / "config.resolved.yaml"));
  EXPECT_FALSE(fs::exists(dir_ / "sw" / "points" / id / "report.html"));
}

TEST_F(SweepCli, ARerunRunsNothingAndAChangedFileRunsOnlyTheNewPoints) {
  write("s.yaml", head(false) + "grid: {arch.intersection_units: [1, 2], intersect.max_depth: [5, 6]}\n");
  ASSERT_EQ(sweep("s.yaml --out sw --jobs 2 --no-html").code, 0);
  const auto before = report_times("sw");
  ASSERT_EQ(before.size(), 4u);
  const std::string results = slurp(dir_ / "sw" / "results.csv");

  const CommandResult again = sweep("s.yaml --out sw --jobs 2 --no-html");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("4 already done, 0 to run"), std::string::npos) << again.err;
  EXPECT_EQ(report_times("sw"), before);
  // Same tables but the wall times, which the same folders give back exactly.
  EXPECT_EQ(slurp(dir_ / "sw" / "results.csv"), results);

  write("s.yaml", head(false) + "grid: {arch.intersection_units: [1, 2, 4], intersect.max_depth: [5, 6]}\n");
  const CommandResult grown = sweep("s.yaml --out sw --jobs 2 --no-html");
  ASSERT_EQ(grown.code, 0) << grown.err;
  EXPECT_NE(grown.err.find("4 already done, 2 to run"), std::string::npos) << grown.err;
  const auto after = report_times("sw");
  EXPECT_EQ(after.size(), 6u);
  for (const auto& [id, t] : before) EXPECT_EQ(after.at(id), t) << id;
  EXPECT_EQ(read_csv(dir_ / "sw" / "results.csv").rows.size(), 6u);
}

TEST_F(SweepCli, FailingPointsAreRecordedAndTheRestFinish) {
  // An invalid combination (each value valid alone) and a point that runs past the
  // timeout (1920x1440 through at: about a minute on a 2026 core, 30x the timeout; 320x240
  // took under 2 s there once lt and at got faster; the others are 16x12 golden,
  // milliseconds).
  write("s.yaml", "run: " + kQuick + "\nset: {intersect.max_depth: 6, render.model: golden}\n" +
                      "points:\n"
                      "  - {camera.width: 16, camera.height: 12}\n"
                      "  - {camera.width: 16, camera.height: 12, arith.format: fixed, arith.int_bits: 30, arith.frac_bits: 30}\n"
                      "  - {camera.width: 1920, camera.height: 1440, render.model: at, intersect.max_depth: 12}\n"
                      "  - {camera.width: 12, camera.height: 8}\n");
  // (A point's keys override set:, so the third point runs at.)
  const CommandResult r = sweep("s.yaml --out sw --jobs 2 --point-timeout 2 --no-html --no-progress");
  EXPECT_EQ(r.code, 1) << r.err;
  const Csv csv = read_csv(dir_ / "sw" / "results.csv");
  ASSERT_EQ(csv.rows.size(), 4u);
  EXPECT_EQ(csv.rows[0].at("status"), "ok");
  EXPECT_EQ(csv.rows[1].at("status"), "failed");
  EXPECT_NE(csv.rows[1].at("error").find("int_bits + arith.frac_bits"), std::string::npos) << csv.rows[1].at("error");
  EXPECT_EQ(csv.rows[2].at("status"), "failed");
  EXPECT_NE(csv.rows[2].at("error").find("timed out after 2 s"), std::string::npos) << csv.rows[2].at("error");
  EXPECT_EQ(csv.rows[2].at("cycles"), "");
  EXPECT_EQ(csv.rows[3].at("status"), "ok");
  EXPECT_NE(r.out.find("4 points: 2 ok, 2 failed, 0 not run"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "sw" / "failed" / (csv.rows[2].at("point") + ".txt")));
}

TEST_F(SweepCli, ParetoCsvIsTheNonDominatedSetOfResultsCsv) {
  write("s.yaml", "run: " + kQuick + "\nset: {camera.width: 16, camera.height: 12}\n" +
                      "grid:\n"
                      "  intersect.max_depth: [2, 3, 4, 6, 8]\n"
                      "  skip.adaptive_depth: [true, false]\n"
                      "  intersect.leaf: [box, newton]\n"
                      "reference: {render.model: golden, intersect.max_depth: 10}\n");
  ASSERT_EQ(sweep("s.yaml --out sw --jobs 2 --no-html").code, 0);
  const Csv results = read_csv(dir_ / "sw" / "results.csv");
  const Csv front = read_csv(dir_ / "sw" / "pareto.csv");
  ASSERT_EQ(results.rows.size(), 20u);
  std::vector<std::string> header = results.header;
  header.push_back("tied_with");
  header.push_back("robustness");
  EXPECT_EQ(front.header, header);
  // Brute force over (cycles, image_rmse); area_mm2 is empty until there is an area model,
  // and then it is an objective too.
  const bool area = !results.rows[0].at("area_mm2").empty();
  const auto objectives = [&](const std::map<std::string, std::string>& row) {
    std::vector<double> v = {std::stod(row.at("cycles")), std::stod(row.at("image_rmse"))};
    if (area) v.push_back(std::stod(row.at("area_mm2")));
    return v;
  };
  std::set<std::string> expected;
  for (const auto& p : results.rows) {
    bool dominated = false;
    for (const auto& q : results.rows) {
      const auto a = objectives(p), b = objectives(q);
      bool no_worse = true, better = false;
      for (std::size_t k = 0; k < a.size(); ++k) {
        no_worse = no_worse && b[k] <= a[k];
        better = better || b[k] < a[k];
      }
      dominated = dominated || (no_worse && better);
    }
    if (!dominated) expected.insert(p.at("point"));
  }
  // A tie is one row listing the points tied with it.
  std::set<std::string> got;
  for (const auto& row : front.rows) {
    got.insert(row.at("point"));
    std::istringstream tied(row.at("tied_with"));
    for (std::string id; tied >> id;) got.insert(id);
  }
  EXPECT_EQ(got, expected);
  EXPECT_GE(got.size(), 2u);                  // a real trade-off ...
  EXPECT_LT(got.size(), results.rows.size());  // ... and dominated points exist
  // The image error is against the reference: a finer frame is closer to it.
  for (const auto& row : results.rows) EXPECT_FALSE(row.at("image_rmse").empty());
}

// The "done when": workloads [A, B] and objectives [cycles, area_mm2]. results.csv
// carries the new columns (each checked against the point's report.json), pareto.csv is
// each workload's front and suite.csv the designs' geometric means over the first
// design, both against tables this test builds from results.csv by brute force.
TEST_F(SweepCli, WorkloadsGiveResultsPerWorkloadFrontsAndASuite) {
  const std::string scenes = std::string(RBSIM_SOURCE_DIR) + "/configs/sweeps/scenes/";
  write("s.yaml", head() +
                      "grid:\n"
                      "  arch.intersection_units: [1, 2]\n"
                      "  arch.subdivision.bisecting_unit.pipelined: [true, false]\n"
                      "workloads: [{scene: " + scenes + "order2.yaml, name: A}, {scene: " + scenes +
                      "order3.yaml, name: B}]\n"
                      "objectives: [cycles, area_mm2]\n"
                      "reference: {render.model: golden}\n");
  const CommandResult r = sweep("s.yaml --out sw --jobs 2 --no-html --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv results = read_csv(dir_ / "sw" / "results.csv");
  ASSERT_EQ(results.rows.size(), 8u);
  // The reference runs on each workload: a point's image error is against its own scene.
  const nlohmann::json manifest = nlohmann::json::parse(slurp(dir_ / "sw" / "sweep.json"));
  ASSERT_EQ(manifest["references"].size(), 2u);
  EXPECT_EQ(manifest["references"][0]["workload"], "A");
  EXPECT_EQ(manifest["references"][1]["workload"], "B");
  EXPECT_NE(manifest["references"][0]["id"], manifest["references"][1]["id"]);
  for (const auto& row : results.rows) {
    ASSERT_FALSE(row.at("image_rmse").empty());
    EXPECT_LT(std::stod(row.at("image_rmse")), 0.05) << row.at("point");  // its own scene, not the other
  }
  for (const char* column : {"workload", "design", "ray_cycles", "seconds_at_clock", "rays_per_s_at_clock",
                             "power_mw", "edp", "edap"}) {
    EXPECT_NE(std::find(results.header.begin(), results.header.end(), column), results.header.end()) << column;
  }
  EXPECT_EQ(std::find(results.header.begin(), results.header.end(), "elapsed_cycles"), results.header.end());
  const auto num = [](const std::string& s) { return std::stod(s); };
  std::map<std::string, std::set<std::string>> designs_of;  // workload -> designs
  for (const auto& row : results.rows) {
    ASSERT_EQ(row.at("status"), "ok");
    designs_of[row.at("workload")].insert(row.at("design"));
    const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "sw" / "points" / row.at("point") / "report.json"));
    EXPECT_EQ(row.at("cycles"), j["frame"]["cycles"].dump());
    const double seconds = num(row.at("cycles")) / j["frame"]["clock_hz"].get<double>();
    EXPECT_NEAR(num(row.at("seconds_at_clock")), seconds, 1e-12 * seconds);
    EXPECT_NEAR(num(row.at("rays_per_s_at_clock")), num(row.at("rays")) / seconds, 1e-6);
    const double energy = num(row.at("energy_uj")), area = num(row.at("area_mm2"));
    EXPECT_NEAR(num(row.at("power_mw")), energy / seconds * 1e-3, 1e-9 * energy / seconds);
    EXPECT_NEAR(num(row.at("edp")), energy * seconds, 1e-9 * energy * seconds);
    EXPECT_NEAR(num(row.at("edap")), energy * seconds * area, 1e-9 * energy * seconds * area);
    // One column per component of report.json, the same numbers; they sum to the totals.
    double area_sum = 0, energy_sum = 0;
    int components = 0;
    // (report.json also gives each figure's interval, KEY_low / KEY_high: not columns.)
    const auto ends_with = [](const std::string& key, const std::string& tail) {
      return key.size() > tail.size() && key.compare(key.size() - tail.size(), tail.size(), tail) == 0;
    };
    for (const auto& [key, value] : j["area"].items()) {
      if (key == "total_mm2" || !ends_with(key, "_mm2")) continue;
      EXPECT_EQ(num(row.at("area." + key)), value.get<double>()) << key;
      area_sum += num(row.at("area." + key));
      ++components;
    }
    for (const auto& [key, value] : j["energy"].items()) {
      if (key == "total_uj" || !ends_with(key, "_uj")) continue;
      EXPECT_EQ(num(row.at("energy." + key)), value.get<double>()) << key;
      energy_sum += num(row.at("energy." + key));
    }
    EXPECT_GE(components, 3);
    EXPECT_NEAR(area_sum, area, 1e-9 * area);
    EXPECT_NEAR(energy_sum, energy, 1e-9 * energy);
  }
  ASSERT_EQ(designs_of.size(), 2u);
  EXPECT_EQ(designs_of["A"], designs_of["B"]);  // every design on every workload
  EXPECT_EQ(designs_of["A"].size(), 4u);

  // pareto.csv: per workload, the rows no row of the same workload beats in (cycles, area).
  std::set<std::pair<std::string, std::string>> expected, got;  // (workload, point)
  for (const auto& p : results.rows) {
    bool dominated = false;
    for (const auto& q : results.rows) {
      if (q.at("workload") != p.at("workload")) continue;
      const double pc = num(p.at("cycles")), pa = num(p.at("area_mm2")), qc = num(q.at("cycles")),
                   qa = num(q.at("area_mm2"));
      dominated = dominated || (qc <= pc && qa <= pa && (qc < pc || qa < pa));
    }
    if (!dominated) expected.insert({p.at("workload"), p.at("point")});
  }
  const Csv front = read_csv(dir_ / "sw" / "pareto.csv");
  for (const auto& row : front.rows) {
    got.insert({row.at("workload"), row.at("point")});
    std::istringstream tied(row.at("tied_with"));
    for (std::string id; tied >> id;) got.insert({row.at("workload"), id});
    // Each entry says whether it survives the cost model's band (SweepResults.AFrontMember...).
    EXPECT_TRUE(row.at("robustness") == "robust" || row.at("robustness") == "fragile") << row.at("robustness");
  }
  EXPECT_EQ(got, expected);

  // suite.csv: per design the geometric mean over A and B of value / the first design's.
  const std::string baseline = results.rows[0].at("design");
  std::map<std::pair<std::string, std::string>, std::map<std::string, std::string>> by;  // (design, workload)
  for (const auto& row : results.rows) by[{row.at("design"), row.at("workload")}] = row;
  const Csv suite = read_csv(dir_ / "sw" / "suite.csv");
  EXPECT_EQ(suite.header, (std::vector<std::string>{"design", "arch.intersection_units",
                                                    "arch.subdivision.bisecting_unit.pipelined", "workloads",
                                                    "geomean.cycles", "geomean.area_mm2", "suite", "tied_with"}));
  ASSERT_EQ(suite.rows.size(), 4u);
  std::map<std::string, std::pair<double, double>> means;
  for (const auto& row : suite.rows) {
    const std::string& d = row.at("design");
    double c = 1, a = 1;
    for (const char* w : {"A", "B"}) {
      c *= num(by[{d, w}].at("cycles")) / num(by[{baseline, w}].at("cycles"));
      a *= num(by[{d, w}].at("area_mm2")) / num(by[{baseline, w}].at("area_mm2"));
    }
    means[d] = {std::sqrt(c), std::sqrt(a)};
    EXPECT_NEAR(num(row.at("geomean.cycles")), std::sqrt(c), 1e-12) << d;
    EXPECT_NEAR(num(row.at("geomean.area_mm2")), std::sqrt(a), 1e-12) << d;
    EXPECT_EQ(row.at("workloads"), "2");
    EXPECT_EQ(row.at("arch.intersection_units"), (by[{d, "A"}].at("arch.intersection_units")));
  }
  EXPECT_EQ(suite.rows[0].at("geomean.cycles"), "1");
  for (const auto& row : suite.rows) {
    const auto [c, a] = means[row.at("design")];
    bool dominated = false;
    for (const auto& [other, m] : means) {
      dominated = dominated || (m.first <= c && m.second <= a && (m.first < c || m.second < a));
    }
    EXPECT_EQ(row.at("suite"), dominated ? "dominated" : "front") << row.at("design");
  }
}

TEST_F(SweepCli, BadSweepFilesAreFileLineErrorsAndWriteNothing) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head(false) + "grid: {intersect.max_dept: [1]}\n", "s.yaml:3: grid: unknown key 'intersect.max_dept'"},
      {head(false) + "grid:\n  intersect.max_depth: [4, 99]\n", "s.yaml:4: grid: intersect.max_depth: expected an integer in 0..40"},
      {head() + "grid:\n  arch.intersection_units: [1,\n    0]\n", "s.yaml:5: arch.intersection_units:"},
      {head() + "points:\n  - {arch.no_such_key: 3}\n", "s.yaml:4: arch.no_such_key:"},
      {head(false) + "grid: {intersect.max_depth: 4}\n", "s.yaml:3: grid: intersect.max_depth: expected a list of values"},
      {head(false) + "gird: {intersect.max_depth: [4]}\n", "s.yaml:3: sweep: unknown key 'gird'"},
      {head(false) + "grid: {intersect.max_depth: [4]}\nreference: {camera.width: 8}\n",
       "s.yaml:3: a point renders 16x12, the reference 8x12"},
      {"run: {camera: {width: 16}, shapes: [{sphere: {center: [0, 0, 0], radius: 1}}],\n"
       "      render: {max_dept: 1}}\ngrid: {intersect.max_depth: [4]}\n",
       "s.yaml:2: render: unknown key 'max_dept'"},
      {"run: missing.yaml\ngrid: {intersect.max_depth: [4]}\n", "s.yaml:1: run: cannot read"},
      {head() + "grid: {scene: [nowhere.yaml]}\n", "s.yaml:3: scene: cannot read"},
      {head() + "random: {count: 2, ranges: {intersect.hit: [1, 2]}}\n", "s.yaml:3: random: ranges: intersect.hit: a choice key takes no range"},
      {head() + "points: [{arch: no_such_arch}]\n", "s.yaml:3: arch: no_such_arch: unknown architecture"},
      {head(), "s.yaml: sweep: no points"},
      {head() + "grid: {arch.intersection_units: [1]}\nsample: {fraction: 2}\n",
       "s.yaml:4: sample: fraction: render.sample.fraction: expected a fraction in (0, 1]"},
      {head() + "grid: {arch.intersection_units: [1]}\nsample: {fraction: 0.1, sed: 1}\n",
       "s.yaml:4: sample: unknown key 'sed'"},
      {head() + "grid: {render.sample.fraction: [0.5]}\nsample: {fraction: 0.1}\n",
       "s.yaml:3: point: render.sample.fraction: the sweep's sample: (line 4) sets the sampling"},
  };
  for (const auto& [text, message] : cases) {
    write("s.yaml", text);
    const CommandResult r = sweep("s.yaml --out sw --no-html");
    EXPECT_EQ(r.code, 2) << text;
    EXPECT_EQ(r.err.rfind("rbsim: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << "expected '" << message << "' in: " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "sw")) << text;
  }
  // A folder that is not a sweep folder is never written into.
  write("s.yaml", head(false) + "grid: {intersect.max_depth: [4]}\n");
  fs::create_directories(dir_ / "mine");
  write("mine/notes.txt", "mine");
  const CommandResult r = sweep("s.yaml --out mine --no-html");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a sweep folder"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "mine" / "points"));
}

// sample: makes every point a sampled frame. Points that differ only in timing keys share
// one whole picture (golden) for their image error, which equals the unsampled sweep's;
// --refine-front reruns the sampled front points whole: their rows equal the unsampled
// sweep's, and the fronts hold whole frames only.
TEST_F(SweepCli, SampledPointsShareAPictureAndRefineFrontRerunsTheFrontWhole) {
  const std::string body = head() +
                           "grid:\n"
                           "  arch.intersection_units: [1, 2]\n"
                           "  arch.subdivision.bisecting_unit.mul_latency: [2, 5]\n"
                           "points:\n"
                           "  - {intersect.max_depth: 5}\n"
                           "reference: {render.model: golden, intersect.max_depth: 10}\n";
  write("whole.yaml", body);
  write("sampled.yaml", body + "sample: {fraction: 0.25, seed: 2}\n");
  const CommandResult whole = sweep("whole.yaml --out whole --jobs 2 --no-html --no-progress");
  ASSERT_EQ(whole.code, 0) << whole.err;
  const CommandResult r = sweep("sampled.yaml --out sw --jobs 2 --no-html --no-progress --refine-front");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("5 points, 2 whole pictures of sampled points and the reference"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--refine-front round 1:"), std::string::npos) << r.err;
  std::map<std::string, std::map<std::string, std::string>> unsampled;  // design -> row
  for (const auto& row : read_csv(dir_ / "whole" / "results.csv").rows) unsampled[row.at("design")] = row;
  ASSERT_EQ(unsampled.size(), 5u);
  const Csv results = read_csv(dir_ / "sw" / "results.csv");
  int sampled = 0, refined = 0;
  std::set<std::string> cycles;
  for (const auto& row : results.rows) {
    ASSERT_EQ(row.at("status"), "ok") << row.at("error");
    const auto& full = unsampled.at(row.at("design"));
    EXPECT_EQ(row.at("image_rmse"), full.at("image_rmse"));  // the same picture, sampled or not
    EXPECT_FALSE(row.at("image_rmse").empty());
    if (row.at("sampled") == "true") {
      ++sampled;
      cycles.insert(row.at("cycles"));
      EXPECT_LE(std::stod(row.at("cycles_ci99_lo")), std::stod(row.at("cycles")));
      EXPECT_GE(std::stod(row.at("cycles_ci99_hi")), std::stod(row.at("cycles")));
    } else {
      ASSERT_EQ(row.at("sampled"), "false");
      ++refined;
      EXPECT_EQ(row.at("cycles"), full.at("cycles"));
      EXPECT_TRUE(row.at("cycles_ci99_lo").empty());
    }
  }
  EXPECT_EQ(sampled, 5);
  EXPECT_GE(refined, 1);
  EXPECT_GE(cycles.size(), 2u);
  const Csv front = read_csv(dir_ / "sw" / "pareto.csv");
  ASSERT_FALSE(front.rows.empty());
  for (const auto& row : front.rows) EXPECT_EQ(row.at("sampled"), "false") << row.at("point");
  // 5 sampled points, 2 pictures (the timing keys share one), the refined whole frames.
  std::size_t folders = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "sw" / "points")) ++folders;
  EXPECT_EQ(folders, 5u + 2u + static_cast<std::size_t>(refined));
  // --refine-front needs sample:.
  const CommandResult no_sample = sweep("whole.yaml --out other --no-html --refine-front");
  EXPECT_EQ(no_sample.code, 2);
  EXPECT_NE(no_sample.err.find("--refine-front: the sweep file has no sample:"), std::string::npos) << no_sample.err;
}

TEST_F(SweepCli, DryRunListsThePointsAndWritesNothing) {
  write("s.yaml", head(false) + "grid: {intersect.max_depth: [4, 5]}\nrandom: {count: 3, seed: 7, ranges: {render.ambient: [0, 1]}}\n");
  const CommandResult r = sweep("s.yaml --out sw --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("5 points: 0 already done, 5 to run, 0 invalid"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "sw"));
  // The same seed draws the same points.
  EXPECT_EQ(sweep("s.yaml --out sw --dry-run").out, r.out);
}

// Starts `rbsim sweep ARGS` from dir, sends SIGINT once a point has finished, returns the
// exit code.
int sweep_and_interrupt(const fs::path& dir, const std::vector<std::string>& args, const fs::path& points) {
  std::vector<std::string> all = {"sweep"};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = rbsim::cli_test::start_rbsim(dir, all);
  // Once the first point has finished (a report.json under points/).
  bool seen = false;
  for (int i = 0; i < 3000 && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::error_code ec;
    if (fs::is_directory(points, ec)) {
      for (const auto& e : fs::directory_iterator(points, ec)) seen = seen || fs::exists(e.path() / "report.json");
    }
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1000;
}

TEST_F(SweepCli, CtrlCStopsCleanlyAndARerunResumes) {
  write("s.yaml", head(false) + "grid: {intersect.max_depth: [3, 4, 5, 6, 7, 8]}\n");
  const int code = sweep_and_interrupt(dir_, {"s.yaml", "--out", "sw", "--jobs", "1", "--no-html"}, dir_ / "sw" / "points");
  EXPECT_EQ(code, 130) << slurp(dir_ / "stderr.txt");
  const Csv stopped = read_csv(dir_ / "sw" / "results.csv");
  ASSERT_EQ(stopped.rows.size(), 6u);
  int ok = 0, not_run = 0;
  for (const auto& row : stopped.rows) {
    ok += row.at("status") == "ok";
    not_run += row.at("status") == "not_run";
    EXPECT_NE(row.at("status"), "failed") << row.at("error");  // a stop is not a failure
  }
  EXPECT_GE(ok, 1);
  EXPECT_GE(not_run, 1);
  EXPECT_EQ(ok + not_run, 6);
  const auto before = report_times("sw");  // includes the stopped point's partial report

  const CommandResult r = sweep("s.yaml --out sw --jobs 1 --no-html");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(std::to_string(ok) + " already done, " + std::to_string(6 - ok) + " to run"),
            std::string::npos)
      << r.err;
  const Csv done = read_csv(dir_ / "sw" / "results.csv");
  for (const auto& row : done.rows) EXPECT_EQ(row.at("status"), "ok");
  for (std::size_t i = 0; i < done.rows.size(); ++i) {
    if (stopped.rows[i].at("status") == "ok") {
      const std::string id = stopped.rows[i].at("point");
      EXPECT_EQ(report_times("sw").at(id), before.at(id)) << "finished point " << id << " ran again";
    }
  }
}

TEST_F(SweepCli, CollectRebuildsTheSameTablesAndCheckAtAddsLtError) {
  write("s.yaml", head(false) + "grid: {arch.intersection_units: [1, 2], intersect.max_depth: [4, 6]}\n");
  ASSERT_EQ(sweep("s.yaml --out sw --jobs 2 --no-html --check-at 2").code, 0);
  const std::string results = slurp(dir_ / "sw" / "results.csv"), front = slurp(dir_ / "sw" / "pareto.csv");
  fs::remove(dir_ / "sw" / "results.csv");
  fs::remove(dir_ / "sw" / "pareto.csv");
  const CommandResult r = sweep("--collect sw --no-html");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir_ / "sw" / "results.csv"), results);
  EXPECT_EQ(slurp(dir_ / "sw" / "pareto.csv"), front);

  const Csv csv = read_csv(dir_ / "sw" / "results.csv");
  ASSERT_EQ(csv.rows.size(), 4u);  // the at reruns are not rows of their own
  int checked = 0;
  for (const auto& row : csv.rows) {
    if (row.at("at_cycles").empty()) continue;
    ++checked;
    const double lt = std::stod(row.at("cycles")), at = std::stod(row.at("at_cycles"));
    EXPECT_NEAR(std::stod(row.at("lt_cycle_error")), lt / at - 1.0, 1e-12);
  }
  EXPECT_EQ(checked, 2);
  EXPECT_EQ(sweep("--collect nowhere").code, 2);
}

}  // namespace

// ---- Faults (docs/reliability.md, "Sweeps: faults tried and what survived") ----

// results.csv without the wall-time column (the only one that differs between runs).
std::vector<std::map<std::string, std::string>> rows_without_wall(const Csv& csv) {
  std::vector<std::map<std::string, std::string>> rows = csv.rows;
  for (auto& row : rows) row.erase("wall_s");
  return rows;
}

// Starts `rbsim sweep ARGS` from dir and SIGKILLs it once `points` holds `finished`
// finished points (0: after `delay_ms`); returns when it is reaped. Its points die with it
// (PR_SET_PDEATHSIG).
void sweep_and_kill(const fs::path& dir, const std::vector<std::string>& args, const fs::path& points,
                    int finished, int delay_ms = 0) {
  std::vector<std::string> all = {"sweep"};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = rbsim::cli_test::start_rbsim(dir, all);
  if (finished == 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  for (int i = 0; i < 3000 && finished > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::error_code ec;
    int seen = 0;
    for (const auto& e : fs::directory_iterator(points, ec)) {  // in place: renamed from its .tmp- folder
      const bool in_place = e.path().filename().string().find(".tmp-") == std::string::npos;
      seen += in_place && fs::exists(e.path() / "report.json") ? 1 : 0;
    }
    if (seen >= finished) break;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

TEST_F(SweepCli, KillNineThenTheSameCommandKeepsTheFinishedPointsAndGivesTheUninterruptedTables) {
  write("s.yaml", head(false) + "grid: {intersect.max_depth: [3, 4, 5, 6, 7, 8]}\n");
  const CommandResult whole = sweep("s.yaml --out whole --jobs 2 --no-html --no-progress");
  ASSERT_EQ(whole.code, 0) << whole.err;
  const std::vector<std::string> args = {"s.yaml", "--out", "sw", "--jobs", "2", "--no-html", "--no-progress"};
  // Killed after the first point finished, then during the rerun's start, then again.
  sweep_and_kill(dir_, args, dir_ / "sw" / "points", 1);
  ASSERT_TRUE(fs::exists(dir_ / "sw" / "sweep.lock")) << "a killed sweep leaves its lock";
  auto first = report_times("sw");
  for (auto it = first.begin(); it != first.end();) {  // a folder still being written is no point yet
    it = it->first.find(".tmp-") != std::string::npos || it->first.find(".old-") != std::string::npos
             ? first.erase(it)
             : std::next(it);
  }
  ASSERT_GE(first.size(), 1u);
  sweep_and_kill(dir_, args, dir_ / "sw" / "points", 0, 30);
  sweep_and_kill(dir_, args, dir_ / "sw" / "points", static_cast<int>(first.size()) + 1);

  const CommandResult r = sweep("s.yaml --out sw --jobs 2 --no-html --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("taking over a stale lock"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "sw" / "sweep.lock"));
  const Csv a = read_csv(dir_ / "whole" / "results.csv"), b = read_csv(dir_ / "sw" / "results.csv");
  EXPECT_EQ(a.header, b.header);
  ASSERT_EQ(b.rows.size(), 6u);  // none lost, none twice
  EXPECT_EQ(rows_without_wall(a), rows_without_wall(b));
  for (const auto& [id, time] : first) {
    EXPECT_EQ(report_times("sw").at(id), time) << "point " << id << " finished before the kill and ran again";
  }
  // No half-written folder is left beside the points.
  std::size_t folders = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "sw" / "points")) {
    ++folders;
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
  EXPECT_EQ(folders, 6u);
}

TEST_F(SweepCli, ASecondSweepIntoTheSameFolderIsRefusedWhileTheFirstRuns) {
  // One slow point (320x240 through at: many seconds) keeps the first sweep running.
  write("s.yaml", "run: " + kQuick + "\nset: {intersect.max_depth: 12, render.model: at}\n" +
                      "points:\n  - {camera.width: 320, camera.height: 240}\n");
  const pid_t pid = rbsim::cli_test::start_rbsim(dir_, {"sweep", "s.yaml", "--out", "sw", "--no-html", "--no-progress"});
  for (int i = 0; i < 1000 && !fs::exists(dir_ / "sw" / "sweep.json"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(dir_ / "sw" / "sweep.lock"));
  const std::string lock = slurp(dir_ / "sw" / "sweep.lock");
  EXPECT_NE(lock.find("pid " + std::to_string(pid) + "\n"), std::string::npos) << lock;
  const CommandResult second = sweep("s.yaml --out sw --no-html --no-progress");
  EXPECT_EQ(second.code, 1) << second.err;
  EXPECT_NE(second.err.find("rbsim: error: " + (dir_ / "sw").string() +
                            ": another rbsim sweep is writing into this folder (pid " + std::to_string(pid)),
            std::string::npos)
      << second.err;
  // A dry run writes nothing and needs no lock.
  EXPECT_EQ(sweep("s.yaml --out sw --dry-run").code, 0);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 130);
  EXPECT_FALSE(fs::exists(dir_ / "sw" / "sweep.lock")) << "a stopped sweep removes its lock";
}

// A tmpfs mounted for one test (root only), unmounted at the end.
class Tmpfs {
 public:
  Tmpfs(const fs::path& at, const std::string& size) : at_(at) {
    fs::create_directories(at);
    mounted_ = geteuid() == 0 &&
               std::system(("mount -t tmpfs -o size=" + size + " tmpfs '" + at.string() + "' 2>/dev/null").c_str()) == 0;
  }
  ~Tmpfs() {
    for (auto it = binds_.rbegin(); it != binds_.rend(); ++it) std::system(("umount '" + it->string() + "'").c_str());
    if (mounted_) std::system(("umount '" + at_.string() + "'").c_str());
  }
  Tmpfs(const Tmpfs&) = delete;
  Tmpfs& operator=(const Tmpfs&) = delete;
  bool mounted() const { return mounted_; }
  // Makes `folder` (inside) read-only through a read-only bind mount of itself.
  bool make_read_only(const fs::path& folder) {
    const std::string f = "'" + folder.string() + "'";
    if (std::system(("mount --bind " + f + " " + f).c_str()) != 0) return false;
    binds_.push_back(folder);
    return std::system(("mount -o remount,ro,bind " + f).c_str()) == 0;
  }

 private:
  fs::path at_;
  bool mounted_ = false;
  std::vector<fs::path> binds_;
};

// Every folder under points/ is a whole, finished run (report.json without "partial",
// frame.exr); returns how many.
int expect_only_finished_points(const fs::path& points) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(points)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) continue;  // never renamed in place
    const nlohmann::json j = nlohmann::json::parse(slurp(e.path() / "report.json"));
    EXPECT_FALSE(j.contains("partial") && j.at("partial") == true) << e.path();
    EXPECT_TRUE(fs::exists(e.path() / "frame.exr")) << e.path();
    ++n;
  }
  return n;
}

TEST_F(SweepCli, AFullDiskStopsTheSweepWithAClearErrorAndKeepsTheFinishedPoints) {
  Tmpfs disk(dir_ / "disk", "200k");  // the plan and 1-2 points of 16x12 (about 66 kB each)
  if (!disk.mounted()) GTEST_SKIP() << "needs root and mount -t tmpfs to provoke a full disk";
  write("s.yaml", head(false) + "grid: {intersect.max_depth: [3, 4, 5, 6, 7, 8]}\n");
  const CommandResult r = sweep("s.yaml --out disk/sw --jobs 1 --no-html --no-progress");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("rbsim: error: " + (dir_ / "disk" / "sw").string() + "/"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  // Which write meets the full disk depends on timing (a point's frame, or the sweep's own
  // record of that point under failed/, as in the asan build): the same stop either way.
  EXPECT_NE(r.err.find("the sweep stopped"), std::string::npos) << r.err;
  EXPECT_GE(expect_only_finished_points(dir_ / "disk" / "sw" / "points"), 1);
  EXPECT_FALSE(fs::exists(dir_ / "disk" / "sw" / "sweep.lock"));
}

TEST_F(SweepCli, AReadOnlyFolderMidSweepIsAClearErrorAndKeepsTheFinishedPoints) {
  // Root writes through chmod, so the points folder is made read-only by a bind mount.
  Tmpfs disk(dir_ / "disk", "8m");
  if (!disk.mounted()) GTEST_SKIP() << "needs root and mount -t tmpfs / mount --bind to provoke a read-only folder";
  write("s.yaml", head(false) + "grid: {intersect.max_depth: [3, 4]}\n");
  ASSERT_EQ(sweep("s.yaml --out disk/sw --jobs 1 --no-html --no-progress").code, 0);
  const auto before = report_times("disk/sw");
  if (!disk.make_read_only(dir_ / "disk" / "sw" / "points")) GTEST_SKIP() << "mount -o remount,ro,bind refused";
  write("s.yaml", head(false) + "grid: {intersect.max_depth: [3, 4, 5, 6]}\n");
  const CommandResult r = sweep("s.yaml --out disk/sw --jobs 1 --no-html --no-progress");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("rbsim: error: " + (dir_ / "disk" / "sw" / "points").string() + "/"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
  EXPECT_EQ(report_times("disk/sw"), before);
  EXPECT_EQ(expect_only_finished_points(dir_ / "disk" / "sw" / "points"), 2);
  EXPECT_FALSE(fs::exists(dir_ / "disk" / "sw" / "sweep.lock"));
}
