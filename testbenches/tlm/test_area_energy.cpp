// The area and energy model as a function (models/chip/area_energy.h): area grows exactly
// linearly with intersection units, multipliers scale with bits^2 and adders with bits
// between formats, fixed point takes int_bits + frac_bits, energy is the sum of counted
// events times the tech file's numbers, and tech files are parsed strictly.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "chip/area_energy.h"

namespace rbsim::tlm {
namespace {

// A technology with exactly one non-zero number (area or energy), so one kind of
// component's scaling is seen alone.
TechParams only(const std::string& field, double value) {
  TechParams t;
  t.name = "only_" + field;
  t.reference_bits = 32;
  auto& a = t.area_um2;
  auto& e = t.energy_pj;
  const std::map<std::string, double*> fields = {
      {"adder", &a.adder},       {"multiplier", &a.multiplier}, {"divider", &a.divider},
      {"comparator", &a.comparator}, {"register_bit", &a.register_bit}, {"sram_bit", &a.sram_bit},
      {"add", &e.add},           {"multiply", &e.multiply},     {"divide", &e.divide},
      {"compare", &e.compare},   {"e_register_bit", &e.register_bit}, {"e_sram_bit", &e.sram_bit},
      {"offchip_byte", &e.offchip_byte}};
  *fields.at(field) = value;
  return t;
}

double component(const std::vector<std::pair<std::string, double>>& list, const std::string& name) {
  for (const auto& [c, v] : list)
    if (c == name) return v;
  ADD_FAILURE() << "no component " << name;
  return 0;
}

RunShape shape_of(NumberFormat f, int int_bits = 12, int frac_bits = 40) {
  RunShape s;
  s.format.format = f;
  s.format.int_bits = int_bits;
  s.format.frac_bits = frac_bits;
  return s;
}

TEST(AreaEnergy, AreaGrowsExactlyLinearlyWithIntersectionUnits) {
  const TechParams tech = load_tech("cmos40");
  const RunShape shape;
  ArchParams arch;
  std::vector<AreaEnergy> by_units;
  for (int n = 1; n <= 16; ++n) {
    arch.intersection_units = n;
    by_units.push_back(area_energy(arch, tech, shape, {}));
  }
  const AreaEnergy& one = by_units[0];
  ASSERT_GT(one.total_mm2, 0.0);
  for (int n = 1; n <= 16; ++n) {
    const AreaEnergy& a = by_units[static_cast<std::size_t>(n - 1)];
    // Every component is n times one unit's (the patch cache too: one per register bank,
    // that is per intersection unit).
    for (const auto& [c, v] : one.area_mm2) {
      EXPECT_NEAR(component(a.area_mm2, c), n * v, 1e-12 * n * v) << c << " at " << n << " units";
    }
    EXPECT_NEAR(a.total_mm2, n * one.total_mm2, 1e-12 * a.total_mm2) << n;
  }
}

TEST(AreaEnergy, MultiplierAreaScalesWithBitsSquaredAdderWithBits) {
  const ArchParams arch;
  for (const auto& [field, power] : {std::pair<const char*, int>{"multiplier", 2}, {"adder", 1},
                                     {"divider", 2}, {"comparator", 1}}) {
    const TechParams tech = only(field, 1000.0);
    const AreaEnergy fp64 = area_energy(arch, tech, shape_of(NumberFormat::fp64), {});
    const AreaEnergy fp32 = area_energy(arch, tech, shape_of(NumberFormat::fp32), {});
    ASSERT_GT(fp32.total_mm2, 0.0) << field;
    EXPECT_NEAR(fp64.total_mm2 / fp32.total_mm2, std::pow(53.0 / 24.0, power), 1e-12) << field;
  }
  // Registers are per stored bit: 64 against 32.
  const TechParams regs = only("register_bit", 5.0);
  EXPECT_NEAR(area_energy(arch, regs, shape_of(NumberFormat::fp64), {}).area_mm2[0].second /
                  area_energy(arch, regs, shape_of(NumberFormat::fp32), {}).area_mm2[0].second,
              2.0, 1e-12);
  // The multipliers alone: 24 multipliers (one parallel CU of 6, 4 lanes) in each of three
  // bisecting units, 6350 um^2 at 32 bits, times (53 / 32)^2.
  TechParams mul = only("multiplier", 6350.0);
  const double w = 53.0 / 32.0;
  EXPECT_NEAR(component(area_energy(arch, mul, shape_of(NumberFormat::fp64), {}).area_mm2,
                        "bisecting_units"),
              3 * 24 * 6350.0 * w * w / 1e6, 1e-12);
}

TEST(AreaEnergy, FixedPointWidthsFollowIntPlusFracBits) {
  EXPECT_EQ(operand_bits(shape_of(NumberFormat::fixed, 12, 40).format), 52);
  EXPECT_EQ(operand_bits(shape_of(NumberFormat::fixed, 8, 16).format), 24);
  EXPECT_EQ(storage_bits(shape_of(NumberFormat::fixed, 8, 16).format), 25);  // and a sign
  EXPECT_EQ(operand_bits(shape_of(NumberFormat::fp64).format), 53);
  EXPECT_EQ(operand_bits(shape_of(NumberFormat::fp32).format), 24);
  const ArchParams arch;
  const TechParams mul = only("multiplier", 1000.0), add = only("adder", 1000.0);
  const auto total = [&](const TechParams& t, int i, int f) {
    return area_energy(arch, t, shape_of(NumberFormat::fixed, i, f), {}).total_mm2;
  };
  EXPECT_NEAR(total(mul, 12, 40) / total(mul, 8, 16), (52.0 / 24.0) * (52.0 / 24.0), 1e-12);
  EXPECT_NEAR(total(add, 12, 40) / total(add, 8, 16), 52.0 / 24.0, 1e-12);
  // Moving bits between the integer and the fraction part changes nothing.
  EXPECT_DOUBLE_EQ(total(mul, 20, 32), total(mul, 12, 40));
  // fixed 8.16 is fp32's 24-bit significand: the same multipliers.
  EXPECT_NEAR(total(mul, 8, 16), area_energy(arch, mul, shape_of(NumberFormat::fp32), {}).total_mm2,
              1e-15);
}

TEST(AreaEnergy, EnergyIsTheCountedEventsTimesTheTechNumbers) {
  const ArchParams arch;
  const TechParams tech = load_tech("cmos40");
  OpCounts c;
  c.multiplies = 1000;
  c.adds = 3000;
  c.divides = 7;
  c.bisect_points = 400;
  c.box_points = 900;
  c.box_divisions = 2700;
  c.ray_box_tests = 100;
  c.sorts = 25;
  c.cp_accesses = 11;
  c.path_accesses = 50;
  c.host_bytes = 4096;
  c.offchip_bytes = 1000;
  RunShape shape;  // fp64, postponed division: factors stored
  const AreaEnergy e = area_energy(arch, tech, shape, c);
  const double w = 53.0 / 32.0;
  const double mul = 3.1 * w * w, add = 0.1 * w, div = 3.1 * w * w, cmp = 0.1 * w;
  const double reg = 0.01 * 64;  // one stored number
  const double cp_bits = 8.0 * (10 + 8 * 20 + 8 * (4 * 25 + 25));  // docs/tlm.md: 1170 bytes
  const double path_bits = 8.0 * (1 + 3 + 8);                      // path_length 4
  const std::map<std::string, double> pj = {
      {"bisecting_units", 1000 * mul + 3000 * add + 7 * div + 400 * 5 * reg},
      {"box_units", 2700 * div + 900 * (6 * cmp + 4 * reg)},
      {"ray_box_units", 100 * (6 * add + 6 * mul + 11 * cmp + 6 * reg)},
      {"sorters", 25 * 5 * cmp},
      {"cp_stack", 11 * cp_bits * 0.16},
      {"path_stack", 50 * path_bits * 0.16},
      {"host_registers", 4096 * 8 * 0.01},
      {"offchip", 1000 * 250.0}};
  double sum = 0;
  for (const auto& [name, v] : pj) {
    EXPECT_NEAR(component(e.energy_uj, name), v / 1e6, 1e-12 * v) << name;
    sum += v / 1e6;
  }
  EXPECT_EQ(e.energy_uj.size(), pj.size());
  EXPECT_NEAR(e.total_uj, sum, 1e-12 * sum);
  // No counts, no energy; the area does not depend on them.
  const AreaEnergy idle = area_energy(arch, tech, shape, {});
  EXPECT_EQ(idle.total_uj, 0.0);
  EXPECT_EQ(idle.total_mm2, e.total_mm2);
}

TEST(AreaEnergy, CostModelRoundTripsThroughJson) {
  ArchParams arch;
  arch.intersection_units = 3;
  const CostModel m = cost_model(arch, load_tech("cmos40"), RunShape{});
  OpCounts c;
  c.multiplies = 5;
  c.offchip_bytes = 77;
  const AreaEnergy a = evaluate(m, c);
  const AreaEnergy b = evaluate(cost_model_from_json(to_json(m)), c);
  EXPECT_EQ(to_json(a), to_json(b));
}

TEST(AreaEnergy, StackAreaFollowsTheRegisterLimitsAndEntries) {
  const TechParams sram = only("sram_bit", 1.0);
  ArchParams arch;
  const RunShape shape;
  const double cp = component(area_energy(arch, sram, shape, {}).area_mm2, "cp_stack");
  EXPECT_NEAR(cp, 16 * 1170 * 8 / 1e6, 1e-12);  // 16 entries of the 5x5 order-5 patch
  arch.control_point_stack.onchip_entries = 32;
  arch.control_point_stack.high_watermark = 32;
  EXPECT_NEAR(component(area_energy(arch, sram, shape, {}).area_mm2, "cp_stack"), 2 * cp, 1e-12);
  arch.max_net = 9;
  EXPECT_GT(component(area_energy(arch, sram, shape, {}).area_mm2, "cp_stack"), 2 * cp);
}

TEST(TechFile, BuiltInParsesAndEveryNumberIsPositive) {
  const TechParams t = load_tech("cmos40");
  EXPECT_EQ(t.name, "cmos40");
  EXPECT_EQ(t.reference_bits, 32);
  EXPECT_EQ(t.area_um2.adder, 278);
  EXPECT_EQ(t.area_um2.multiplier, 6350);
  EXPECT_EQ(t.area_um2.register_bit, 5.98);
  EXPECT_EQ(t.energy_pj.multiply, 3.1);
  EXPECT_EQ(t.energy_pj.add, 0.1);
}

std::string error_of(const std::string& text) {
  try {
    parse_tech(text, "t.yaml");
  } catch (const ArchError& e) {
    return e.what();
  }
  return "";
}

TEST(TechFile, StrictParsingNamesFileAndLine) {
  const std::string good = load_tech("cmos40").source;  // configs/tech/cmos40.yaml
  EXPECT_EQ(good, "configs/tech/cmos40.yaml");
  const std::string head = "name: t\nreference_bits: 32\n";
  const std::string area =
      "area_um2:\n  adder: 1\n  multiplier: 1\n  divider: 1\n  comparator: 1\n  register_bit: 1\n"
      "  sram_bit: 1\n";
  const std::string energy =
      "energy_pj:\n  add: 1\n  multiply: 1\n  divide: 1\n  compare: 1\n  register_bit: 1\n"
      "  sram_bit: 1\n  offchip_byte: 1\n";
  EXPECT_EQ(error_of(head + area + energy), "");
  EXPECT_EQ(error_of(head + "colour: red\n" + area + energy), "t.yaml:3: unknown key 'colour'");
  EXPECT_EQ(error_of(head + "area_um2:\n  adder: -278\n"), "t.yaml:4: area_um2.adder: -278 is negative");
  EXPECT_EQ(error_of(head + "area_um2:\n  adderr: 1\n"), "t.yaml:4: unknown key 'area_um2.adderr'");
  EXPECT_EQ(error_of(head + area + "energy_pj:\n  add: lots\n"),
            "t.yaml:11: energy_pj.add: 'lots' is not a valid number");
  EXPECT_EQ(error_of(head + area + "energy_pj:\n  add: .nan\n"), "t.yaml:11: energy_pj.add: must be finite");
  EXPECT_EQ(error_of(head + area + "energy_pj:\n  add: 1\n").rfind("t.yaml:10: energy_pj.multiply: missing", 0),
            0u);
  EXPECT_EQ(error_of(head + area).rfind("t.yaml:1: energy_pj: missing", 0), 0u);
  EXPECT_EQ(error_of("name: t\nreference_bits: 0\n" + area + energy),
            "t.yaml:2: reference_bits: '0' is not a whole number in 1..256");
  EXPECT_EQ(error_of("name: t\nname: u\n"), "t.yaml:2: duplicate key 'name'");
  try {
    load_tech("no_such_tech");
    ADD_FAILURE() << "an unknown name loads";
  } catch (const ArchError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown technology (built in: cmos40"), std::string::npos);
  }
}

TEST(TechFile, ArchKeyTechIsReadWithTheArchitecture) {
  EXPECT_EQ(parse_arch_params("tech: cmos40\n", "a.yaml").tech, "cmos40");
  EXPECT_EQ(ArchParams{}.tech, "cmos40");
  try {
    parse_arch_params("name: x\ntech: /no/such/tech.yaml\n", "a.yaml");
    ADD_FAILURE() << "a missing tech file parses";
  } catch (const ArchError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("a.yaml:2: tech: /no/such/tech.yaml", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace rbsim::tlm
