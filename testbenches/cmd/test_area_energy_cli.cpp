// Area and energy end to end (docs/area_energy.md): `rbsim rays --stats` reports the energy
// its counted operations cost by the tech file's numbers (a hand sum here), `rbsim run`
// writes area and energy whose components sum to their totals, and a bad tech file is one
// FILE:LINE error, exit 2, with no output.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_harness.h"

namespace {

namespace fs = std::filesystem;
using rbsim::cli_test::CommandResult;
using rbsim::cli_test::slurp;

const std::string kSource = RBSIM_SOURCE_DIR;

class AreaEnergyCli : public rbsim::cli_test::CliTest {
 protected:
  // A 3 x 3 pinhole grid at the teapot.
  fs::path rays() {
    std::ofstream out(dir_ / "rays.csv");
    out << "ox,oy,oz,dx,dy,dz\n";
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j) out << "0,-10,2," << 0.15 * i << ",10," << -0.5 + 0.1 * j << "\n";
    return dir_ / "rays.csv";
  }
  std::string rays_args() {
    return "rays --scene '" + kSource + "/scenes/teapot.yaml' --rays '" + rays().string() + "'";
  }
};

// The sum over stats.json's groups whose last path component starts with `leaf` of the
// scalars `names`.
std::int64_t sum_of(const nlohmann::json& stats, const std::string& leaf,
                    std::initializer_list<const char*> names) {
  std::int64_t sum = 0;
  for (const auto& [path, group] : stats.items()) {
    const std::string last = path.substr(path.rfind('.') + 1);
    if (last.rfind(leaf, 0) != 0) continue;
    for (const char* n : names)
      if (group.contains(n)) sum += group[n]["value"].get<std::int64_t>();
  }
  return sum;
}

TEST_F(AreaEnergyCli, RaysStatsEnergyIsTheHandSumOfCountedOperations) {
  // small_stack spills, so off-chip traffic is part of the sum.
  const CommandResult r = rbsim(rays_args() +
                                " --out lt.csv --model lt --arch small_stack --stats st"
                                " --set intersect.postpone_division=true --set intersect.path_length=4");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "st" / "stats.json"));
  // cmos40 at fp64: 53-bit operands against the table's 32, 64-bit stored numbers.
  const double w = 53.0 / 32.0, mul = 3.1 * w * w, div = 3.1 * w * w, add = 0.1 * w, cmp = 0.1 * w;
  const double reg = 0.01 * 64;
  const double cp_bits = 8.0 * 1170, path_bits = 8.0 * 12;  // docs/tlm.md entries
  std::int64_t box_divisions = 0;
  for (const auto& [path, g] : s.items()) {
    if (path.find("box_unit_") == std::string::npos || path.find("ray_box") != std::string::npos) continue;
    const std::int64_t points = g["points"]["value"], boxes = g["operations"]["value"],
                       undivided = g["undivided_boxes"]["value"];
    if (boxes > 0) box_divisions += 3 * (points - points * undivided / boxes);
  }
  const std::int64_t box_points = sum_of(s, "box_unit_", {"points"});
  const std::int64_t stack_cp = sum_of(s, "control_point_stack", {"pushes", "onchip_hits", "misses"});
  const std::int64_t stack_path = sum_of(s, "path_stack", {"pushes", "onchip_hits", "misses"});
  const std::int64_t offchip = sum_of(s, "offchip_memory", {"bytes_read", "bytes_written"});
  ASSERT_GT(offchip, 0);
  ASSERT_GT(box_points, 0);
  const std::map<std::string, double> pj = {
      {"bisecting_units", mul * sum_of(s, "bisect_", {"multiplies"}) +
                              add * sum_of(s, "bisect_", {"adds"}) +
                              div * sum_of(s, "bisect_", {"divides"}) +
                              5 * reg * sum_of(s, "bisect_", {"new_points", "copied_points"})},
      {"box_units", div * box_divisions + (6 * cmp + 4 * reg) * box_points},
      {"ray_box_units", (6 * add + 6 * mul + 11 * cmp + 6 * reg) * sum_of(s, "ray_box_unit_", {"operations"})},
      {"sorters", 5 * cmp * sum_of(s, "sorter", {"operations"})},
      {"cp_stack", cp_bits * 0.16 * stack_cp},
      {"path_stack", path_bits * 0.16 * stack_path},
      {"host_registers", 8 * 0.01 * sum_of(s, "host_interface", {"bytes_read", "bytes_written"})},
      {"offchip", 250.0 * offchip}};
  double total = 0;
  for (const auto& [c, v] : pj) {
    const double uj = s["top.energy"][c + "_uj"]["value"].get<double>();
    EXPECT_NEAR(uj, v / 1e6, 1e-9 * std::max(1.0, v / 1e6)) << c;
    total += v / 1e6;
  }
  EXPECT_GT(total, 0.0);
  EXPECT_NEAR(s["top.energy"]["total_uj"]["value"].get<double>(), total, 1e-9 * total);
  EXPECT_GT(s["top.area"]["total_mm2"]["value"].get<double>(), 0.0);
  const std::string text = slurp(dir_ / "st" / "stats.txt");
  EXPECT_NE(text.find("\ntop.area.total_mm2 "), std::string::npos);
  EXPECT_NE(text.find("\ntop.energy.total_uj "), std::string::npos);
}

TEST_F(AreaEnergyCli, RunReportHasAreaAndEnergyWhoseComponentsSumToTheTotals) {
  const CommandResult r = rbsim("run '" + kSource +
                                "/configs/run/quick.yaml' --set camera.width=16 --set camera.height=12"
                                " --no-html --no-progress --out run");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "run" / "report.json"));
  for (const auto& [section, total_key, suffix] :
       {std::tuple<const char*, const char*, const char*>{"area", "total_mm2", "_mm2"},
        {"energy", "total_uj", "_uj"}}) {
    ASSERT_TRUE(j.contains(section)) << section;
    const double total = j[section][total_key].get<double>();
    EXPECT_GT(total, 0.0) << section;
    double sum = 0;
    int components = 0;
    for (const auto& [k, v] : j[section].items()) {
      if (k == total_key) continue;
      EXPECT_EQ(k.substr(k.size() - std::string(suffix).size()), suffix) << k;
      EXPECT_GE(v.get<double>(), 0.0) << k;
      sum += v.get<double>();
      ++components;
    }
    EXPECT_GE(components, 8) << section;
    EXPECT_NEAR(sum, total, 1e-12 * total) << section;
  }
  EXPECT_EQ(j["tech"]["name"], "cmos40");
  // stats.txt has the same figures.
  const std::string text = slurp(dir_ / "run" / "stats.txt");
  EXPECT_NE(text.find("\ntop.area.bisecting_units_mm2 "), std::string::npos);
  EXPECT_NE(text.find("\ntop.energy.offchip_uj "), std::string::npos);
}

TEST_F(AreaEnergyCli, BadTechFileIsOneFileLineErrorWithNoOutput) {
  const std::string good = slurp(fs::path(kSource) / "configs/tech/cmos40.yaml");
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  write("unknown.yaml", with("  adder: 278", "  adder: 278\n  adders: 1"));
  write("negative.yaml", with("  multiplier: 6350", "  multiplier: -6350"));
  const auto line_of = [&](const std::string& text, const std::string& what) {
    return 1 + std::count(text.begin(), text.begin() + static_cast<long>(text.find(what)), '\n');
  };
  const std::string unknown = slurp(dir_ / "unknown.yaml"), negative = slurp(dir_ / "negative.yaml");
  write("arch_missing.yaml", "name: m\ntech: no_such_dir/tech.yaml\n");
  struct Case {
    std::string args, error;  // error: FILE:LINE: problem (a prefix for the last)
  };
  const std::vector<Case> cases = {
      {"--set arch.tech=unknown.yaml",
       "unknown.yaml:" + std::to_string(line_of(unknown, "  adders")) +
           ": unknown key 'area_um2.adders'\n"},
      {"--set arch.tech=negative.yaml",
       "negative.yaml:" + std::to_string(line_of(negative, "-6350")) +
           ": area_um2.multiplier: -6350 is negative\n"},
      {"--arch arch_missing.yaml", "arch_missing.yaml:2: tech: no_such_dir/tech.yaml: cannot read"},
  };
  for (const Case& c : cases) {
    for (const std::string& cmd :
         {"run '" + kSource + "/configs/run/quick.yaml' --no-html --no-progress --out out " + c.args,
          rays_args() + " --out out.csv --model lt --stats st " + c.args}) {
      const CommandResult r = rbsim(cmd);
      EXPECT_EQ(r.code, 2) << cmd;
      // The file is named as the command was given it (run: from the config's folder).
      EXPECT_EQ(r.err.rfind("rbsim: error: ", 0), 0u) << cmd << "\n" << r.err;
      EXPECT_NE(r.err.find(c.error), std::string::npos) << cmd << "\n" << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_FALSE(fs::exists(dir_ / "out")) << cmd;
      EXPECT_FALSE(fs::exists(dir_ / "out.csv")) << cmd;
      EXPECT_FALSE(fs::exists(dir_ / "st")) << cmd;
    }
  }
}

}  // namespace
