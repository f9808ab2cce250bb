// Area and energy end to end (docs/area_energy.md): `rbsim rays --stats` reports the energy
// its counted operations cost by the tech file's numbers (a hand sum here), `rbsim run`
// writes area and energy whose components sum to their totals, each with its interval, and
// a bad tech file is one FILE:LINE error, exit 2, with no output.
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

// cmos40.yaml with every leakage number 0 (the hand sum below is of the counted events).
std::string cmos40_without_leakage() {
  std::string t = slurp(fs::path(kSource) / "configs/tech/cmos40.yaml");
  const std::size_t from = t.find("\nleakage_uw:");
  EXPECT_NE(from, std::string::npos);
  std::size_t at = from + 1;
  for (int line = 0; line < 6; ++line) {  // the section line and its 5 primitives
    const std::size_t end = t.find('\n', at);
    const std::size_t open = t.find('[', at);
    if (open < end) t.replace(open, t.find(']', open) - open + 1, "[0, 0, 0, 0, 0, 0, 0]");
    at = t.find('\n', at) + 1;
  }
  for (const char* key : {"  leakage_uw_per_bit: ", "  leakage_uw_per_width_bit: "}) {
    const std::size_t k = t.find(key);
    EXPECT_NE(k, std::string::npos) << key;
    t.replace(k, t.find('\n', k) - k, std::string(key) + "0");
  }
  return t;
}

TEST_F(AreaEnergyCli, RaysStatsEnergyIsTheHandSumOfCountedOperations) {
  // small_stack spills, so off-chip traffic is part of the sum.
  write("noleak.yaml", cmos40_without_leakage());
  const CommandResult r = rbsim(rays_args() +
                                " --out lt.csv --model lt --arch small_stack --stats st --set arch.tech=noleak.yaml"
                                " --set intersect.postpone_division=true --set intersect.path_length=4");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "st" / "stats.json"));
  // cmos40 at 20 MHz: the 10 ns cells (ADD 0.08534, MUL 8.796, SHIFTER 0.4151, BIT 0.01807
  // pJ, REG 0.005535 pJ a bit); fp64: 53-bit significands, 11-bit exponents against the
  // cells' 32 bits, 64-bit stored numbers (docs/area_energy.md "Functional units").
  const double ADD = 0.08534, MUL = 8.796, SHIFT = 0.4151, BIT = 0.01807, REG = 0.005535;
  const double w = 53.0 / 32.0, e = 11.0 / 32.0;
  const double mul = MUL * w * w + ADD * e + SHIFT * 53.0 / 160 + ADD * w + BIT / 32;
  const double div = mul;
  const double add = 2 * ADD * e + 2 * SHIFT * 53 * std::log2(53.0) / 160 + ADD * 56.0 / 32 + BIT * w + ADD * w;
  const double cmp = ADD * 64.0 / 32;
  const double reg = REG * 64;
  const double clocked = 1.2;  // clock_tree_share 0.2 on logic
  // SRAM rows (CACTI fit): cp 2 entries of 9360 bits as 10 macros of 936, path 8 of 96.
  const auto sram_pj = [](double bits, double width) {
    return 0.0007249 * std::pow(bits, 0.4883) * std::pow(width, 0.8505);
  };
  const double cp_pj = 10 * sram_pj(2 * 936, 936), path_pj = sram_pj(8 * 96, 96);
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
      {"bisecting_units", clocked * (mul * sum_of(s, "bisect_", {"multiplies"}) +
                                         add * sum_of(s, "bisect_", {"adds"}) +
                                         div * sum_of(s, "bisect_", {"divides"}) +
                                         5 * reg * sum_of(s, "bisect_", {"new_points", "copied_points"}))},
      {"box_units", clocked * (div * box_divisions + (6 * cmp + 4 * reg) * box_points)},
      {"ray_box_units",
       clocked * (6 * add + 6 * mul + 11 * cmp + 6 * reg) * sum_of(s, "ray_box_unit_", {"operations"})},
      {"sorters", clocked * 5 * cmp * sum_of(s, "sorter", {"operations"})},
      {"cp_stack", cp_pj * stack_cp},
      {"path_stack", path_pj * stack_path},
      {"host_registers", clocked * 8 * REG * sum_of(s, "host_interface", {"bytes_read", "bytes_written"})},
      {"patch_cache", 0.0},
      {"offchip", 250.0 * offchip}};
  double total = 0;
  for (const auto& [c, v] : pj) {
    const double uj = s["top.energy"][c + "_uj"]["value"].get<double>();
    EXPECT_NEAR(uj, v / 1e6, 1e-6 * std::max(1e-3, v / 1e6)) << c;  // the tech file's 4 digits
    total += v / 1e6;
  }
  EXPECT_GT(total, 0.0);
  EXPECT_NEAR(s["top.energy"]["total_uj"]["value"].get<double>(), total, 1e-6 * total);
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
    double low = 0, high = 0;
    for (const auto& [k, v] : j[section].items()) {
      if (k.rfind(total_key, 0) == 0) continue;
      const bool is_low = k.size() > 4 && k.substr(k.size() - 4) == "_low";
      const bool is_high = k.size() > 5 && k.substr(k.size() - 5) == "_high";
      EXPECT_GE(v.get<double>(), 0.0) << k;
      if (is_low) {
        low += v.get<double>();
        continue;
      }
      if (is_high) {
        high += v.get<double>();
        continue;
      }
      EXPECT_EQ(k.substr(k.size() - std::string(suffix).size()), suffix) << k;
      // Each component's interval brackets it (the tech file's band).
      EXPECT_LE(j[section][k + "_low"].get<double>(), v.get<double>()) << k;
      EXPECT_GE(j[section][k + "_high"].get<double>(), v.get<double>()) << k;
      sum += v.get<double>();
      ++components;
    }
    EXPECT_GE(components, 8) << section;
    EXPECT_NEAR(sum, total, 1e-12 * total) << section;
    EXPECT_NEAR(low, j[section][std::string(total_key) + "_low"].get<double>(), 1e-12 * total) << section;
    EXPECT_NEAR(high, j[section][std::string(total_key) + "_high"].get<double>(), 1e-12 * total) << section;
    EXPECT_LT(low, total) << section;
    EXPECT_GT(high, total) << section;
  }
  EXPECT_EQ(j["tech"]["name"], "cmos40");
  // stats.txt has the same figures.
  const std::string text = slurp(dir_ / "run" / "stats.txt");
  EXPECT_NE(text.find("\ntop.area.bisecting_units_mm2 "), std::string::npos);
  EXPECT_NE(text.find("\ntop.energy.offchip_uj "), std::string::npos);
}

// A relative `tech:` in an arch file is read from the arch file's folder (as `base:` is),
// not from the working directory: the same run from another folder prices the same chip.
TEST_F(AreaEnergyCli, ARelativeTechFileIsReadFromItsArchFilesFolder) {
  fs::create_directories(dir_ / "sub");
  write("sub/mytech.yaml", slurp(fs::path(kSource) / "configs/tech/cmos40.yaml"));
  write("sub/arch.yaml", "base: baseline\nname: mine\ntech: mytech.yaml\n");
  const std::string run = "run '" + kSource + "/configs/run/quick.yaml' --no-html --no-progress ";
  const CommandResult r = rbsim(run + "--out out --arch sub/arch.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  const CommandResult builtin = rbsim(run + "--out builtin");
  ASSERT_EQ(builtin.code, 0) << builtin.err;
  const auto area = [&](const char* out) {
    return nlohmann::json::parse(slurp(dir_ / out / "report.json"))["area"]["total_mm2"];
  };
  EXPECT_EQ(area("out"), area("builtin"));  // cmos40's copy: the same area
  EXPECT_NE(slurp(dir_ / "out" / "config.resolved.yaml").find("sub/mytech.yaml"), std::string::npos);
}

TEST_F(AreaEnergyCli, BadTechFileIsOneFileLineErrorWithNoOutput) {
  const std::string good = slurp(fs::path(kSource) / "configs/tech/cmos40.yaml");
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  write("unknown.yaml", with("  adder: [278,", "  adders: [1]\n  adder: [278,"));
  write("negative.yaml", with("  multiplier: [6351,", "  multiplier: [-6351,"));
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
       "negative.yaml:" + std::to_string(line_of(negative, "-6351")) +
           ": area_um2.multiplier: -6351 is negative\n"},
      // Named where it was looked for, in the arch file's folder (run gives the arch path
      // absolute, rays as given).
      {"--arch arch_missing.yaml", "arch_missing.yaml:2: tech: "},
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
      if (c.args == "--arch arch_missing.yaml") {
        EXPECT_NE(r.err.find("no_such_dir/tech.yaml: cannot read"), std::string::npos) << r.err;
      }
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_FALSE(fs::exists(dir_ / "out")) << cmd;
      EXPECT_FALSE(fs::exists(dir_ / "out.csv")) << cmd;
      EXPECT_FALSE(fs::exists(dir_ / "st")) << cmd;
    }
  }
}

}  // namespace
