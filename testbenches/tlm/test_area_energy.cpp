// The area and energy model as a function (models/chip/area_energy.h), against hand sums on
// a tech file of round numbers: floating-point units are their parts, fixed point its
// multiplier and adders, the corner follows the clock, SRAM is the fit (macros, ports),
// leakage is power times elapsed time, the clock tree a share of logic energy, each
// component's interval its band; area grows exactly linearly with intersection units; tech
// files are parsed strictly (FILE:LINE).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "chip/area_energy.h"

namespace rbsim::tlm {
namespace {

// A one-corner technology whose numbers are round, so each expectation below is a hand
// sum: adder 100, multiplier 1000, shifter 10, logic 1, register bit 2 (um^2; pJ the same
// divided by 100; uW divided by 10), SRAM 0.5 um^2 per bit (a power law of exponent 1 in
// bits, 0 in width), 0.01 pJ per width bit, 0.001 uW per bit; clock_tree_share and the area
// band as given, the energy band 1.
std::string unit_tech_text(double clock_tree_share = 0, const std::string& band_area = "1",
                           double leakage_scale = 1) {
  std::string band = "band:\n  area:\n";
  for (const std::string& c : area_components()) band += "    " + c + ": " + band_area + "\n";
  band += "  energy:\n";
  for (const std::string& c : energy_components()) band += "    " + c + ": 1\n";
  const auto list = [](double x) { return "[" + std::to_string(x) + "]"; };
  return "name: unit\nreference_bits: 32\ncorners_ns: [10]\n"
         "area_um2:\n  adder: [100]\n  multiplier: [1000]\n  shifter: [10]\n  logic: [1]\n"
         "  register_bit: [2]\n"
         "energy_pj:\n  adder: [1]\n  multiplier: [10]\n  shifter: [0.1]\n  logic: [0.01]\n"
         "  register_bit: [0.02]\n"
         "leakage_uw:\n  adder: " + list(10 * leakage_scale) + "\n  multiplier: " + list(100 * leakage_scale) +
         "\n  shifter: " + list(leakage_scale) + "\n  logic: " + list(0.1 * leakage_scale) +
         "\n  register_bit: " + list(0.2 * leakage_scale) + "\n"
         "sram:\n  area_um2_coeff: 0.5\n  area_bits_exponent: 1\n  area_width_exponent: 0\n"
         "  port_area: 1\n  energy_pj_coeff: 0.01\n  energy_bits_exponent: 0\n"
         "  energy_width_exponent: 1\n  leakage_uw_per_bit: " + std::to_string(0.001 * leakage_scale) +
         "\n  leakage_uw_per_width_bit: 0\n  max_width_bits: 1024\n"
         "offchip_pj_per_byte: 100\nclock_tree_share: " + std::to_string(clock_tree_share) + "\n" + band;
}

TechParams unit_tech(double clock_tree_share = 0, const std::string& band_area = "1",
                     double leakage_scale = 1) {
  return parse_tech(unit_tech_text(clock_tree_share, band_area, leakage_scale), "unit.yaml");
}

double component(const std::vector<std::pair<std::string, Interval>>& list, const std::string& name) {
  for (const auto& [c, v] : list)
    if (c == name) return v.value;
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
  ASSERT_GT(one.total_mm2.value, 0.0);
  for (int n = 1; n <= 16; ++n) {
    const AreaEnergy& a = by_units[static_cast<std::size_t>(n - 1)];
    // Every component is n times one unit's (the patch cache too: one per register bank,
    // that is per intersection unit).
    for (const auto& [c, v] : one.area_mm2) {
      EXPECT_NEAR(component(a.area_mm2, c), n * v.value, 1e-12 * n * v.value) << c << " at " << n << " units";
    }
    EXPECT_NEAR(a.total_mm2.value, n * one.total_mm2.value, 1e-12 * a.total_mm2.value) << n;
  }
}

// structure pool (issue 22): P subdivision PEs are P times the stages' subdivision unit
// (bisecting, box and ray-box units, sorter); the queue's entries join the cp_stack SRAM.
TEST(AreaEnergy, PoolPricesPSubdivisionUnits) {
  const TechParams tech = load_tech("cmos40");
  const RunShape shape;
  const AreaEnergy stages = area_energy(ArchParams{}, tech, shape, {});
  for (int pes : {1, 2, 8}) {
    ArchParams pool;
    pool.subdivision.structure = SubdivisionStructure::pool;
    pool.subdivision.pes = pes;
    const AreaEnergy a = area_energy(pool, tech, shape, {});
    for (const char* c : {"bisecting_units", "box_units", "ray_box_units", "sorters"}) {
      const double one = component(stages.area_mm2, c);
      EXPECT_NEAR(component(a.area_mm2, c), pes * one, 1e-12 * pes * one) << c << " P=" << pes;
    }
    EXPECT_GT(component(a.area_mm2, "cp_stack"), component(stages.area_mm2, "cp_stack"));
    EXPECT_EQ(component(a.area_mm2, "path_stack"), component(stages.area_mm2, "path_stack"));
  }
}

// structure tree (issue 22): L levels are (4^L - 1) / 3 subdivision units (the four PEs
// under one parent are one unit's slices: 4, 20, 84 PEs = 1, 5, 21 units).
TEST(AreaEnergy, TreePricesItsLevelsSubdivisionUnits) {
  const TechParams tech = load_tech("cmos40");
  const RunShape shape;
  const AreaEnergy stages = area_energy(ArchParams{}, tech, shape, {});
  const int units_of[] = {0, 1, 5, 21};
  for (int levels : {1, 2, 3}) {
    ArchParams tree;
    tree.subdivision.structure = SubdivisionStructure::tree;
    tree.subdivision.tree_levels = levels;
    EXPECT_EQ(subdivision_units_per_intersection_unit(tree), units_of[levels]);
    const AreaEnergy a = area_energy(tree, tech, shape, {});
    for (const char* c : {"bisecting_units", "box_units", "ray_box_units", "sorters"}) {
      const double one = component(stages.area_mm2, c);
      const double n = units_of[levels];
      EXPECT_NEAR(component(a.area_mm2, c), n * one, 1e-12 * n * one) << c << " L=" << levels;
    }
    EXPECT_GT(component(a.area_mm2, "cp_stack"), component(stages.area_mm2, "cp_stack"));
  }
}

TEST(AreaEnergy, FloatingPointUnitsAreTheirPartsByHand) {
  const TechParams tech = unit_tech();
  // fp32: b = 24 significand bits, e = 8 exponent bits, 32 stored; r = 32.
  const OperatorCosts fp32 = operator_costs(tech, 20, shape_of(NumberFormat::fp32).format);
  EXPECT_EQ(fp32.corner_ns, 10);
  // mul: significand 1000 (24/32)^2 + exponent adder 100 (8/32) + 1-level normaliser
  // 10 x 24 / (32 x 5) + rounding adder 100 (24/32) + sign 1 / 32.
  const double mul = 1000 * 0.5625 + 25 + 1.5 + 75 + 1.0 / 32;
  EXPECT_NEAR(fp32.mul.um2, mul, 1e-9);
  EXPECT_NEAR(fp32.div.um2, mul, 1e-9);  // Aladdin's MUL,DIV model: the same parts
  EXPECT_NEAR(fp32.mul.pj, mul / 100, 1e-9);
  EXPECT_NEAR(fp32.mul.uw, mul / 10, 1e-9);
  // add: 2 exponent adders, 2 barrel shifters 10 x 24 log2(24) / (32 x 5), the 27-bit
  // significand adder, a 24-bit leading-zero count (logic), the rounding adder.
  const double barrel = 10 * 24 * std::log2(24.0) / 160;
  EXPECT_NEAR(fp32.add.um2, 2 * 25 + 2 * barrel + 100 * 27.0 / 32 + 0.75 + 75, 1e-9);
  EXPECT_NEAR(fp32.cmp.um2, 100, 1e-9);  // a subtract of the 32 stored bits
  // fp64: 53 and 11.
  const OperatorCosts fp64 = operator_costs(tech, 20, shape_of(NumberFormat::fp64).format);
  const double w = 53.0 / 32;
  EXPECT_NEAR(fp64.mul.um2, 1000 * w * w + 100 * 11.0 / 32 + 10 * 53.0 / 160 + 100 * w + 1.0 / 32, 1e-9);
  EXPECT_NEAR(fp64.cmp.um2, 200, 1e-9);
}

TEST(AreaEnergy, FixedPointIsItsMultiplierAndAdders) {
  const TechParams tech = unit_tech();
  const OperatorCosts f = operator_costs(tech, 20, shape_of(NumberFormat::fixed, 12, 40).format);
  const double w = 52.0 / 32;
  EXPECT_NEAR(f.mul.um2, 1000 * w * w, 1e-9);
  EXPECT_NEAR(f.div.um2, 1000 * w * w, 1e-9);
  EXPECT_NEAR(f.add.um2, 100 * w, 1e-9);
  EXPECT_NEAR(f.cmp.um2, 100 * 53.0 / 32, 1e-9);  // int + frac + sign stored bits
  EXPECT_EQ(operand_bits(shape_of(NumberFormat::fixed, 12, 40).format), 52);
  EXPECT_EQ(operand_bits(shape_of(NumberFormat::fixed, 8, 16).format), 24);
  EXPECT_EQ(storage_bits(shape_of(NumberFormat::fixed, 8, 16).format), 25);  // and a sign
  EXPECT_EQ(operand_bits(shape_of(NumberFormat::fp64).format), 53);
  EXPECT_EQ(operand_bits(shape_of(NumberFormat::fp32).format), 24);
  // Moving bits between the integer and the fraction part changes nothing.
  const ArchParams arch;
  EXPECT_DOUBLE_EQ(area_energy(arch, tech, shape_of(NumberFormat::fixed, 20, 32), {}).total_mm2.value,
                   area_energy(arch, tech, shape_of(NumberFormat::fixed, 12, 40), {}).total_mm2.value);
  // A fixed 8.16 multiplier is fp32's significand multiplier without the exponent parts.
  const OperatorCosts f24 = operator_costs(tech, 20, shape_of(NumberFormat::fixed, 8, 16).format);
  const OperatorCosts fp32 = operator_costs(tech, 20, shape_of(NumberFormat::fp32).format);
  EXPECT_NEAR(fp32.mul.um2 - f24.mul.um2, 25 + 1.5 + 75 + 1.0 / 32, 1e-9);
}

TEST(AreaEnergy, BoxUnitAreaIsItsDeclaredUnitsByHand) {
  const TechParams tech = unit_tech();
  const ArchParams arch;
  // fp32: 3 dividers (664.03125), 6 comparators (100), 10 register numbers of 32 bits (2 each).
  const double one_box = 3 * (562.5 + 25 + 1.5 + 75 + 1.0 / 32) + 6 * 100 + 10 * 32 * 2;
  EXPECT_NEAR(component(area_energy(arch, tech, shape_of(NumberFormat::fp32), {}).area_mm2, "box_units"),
              box_units_per_subdivision(arch) * one_box / 1e6, 1e-12);
}

// A pool sharing its units (unit_sharing shared): N box and M ray-box units, not P x 4, plus
// each kind's crossbar (2:1 muxes at SHIFTER / (32 log2 32) = 0.0625 um^2 here) and
// round-robin arbiter (REG 2 um^2 per bit, BIT 1/32 per lane-unit pair). P = 2: 8 lanes.
TEST(AreaEnergy, SharedUnitsArePricedByTheirCountWithCrossbarAndArbiter) {
  const TechParams tech = unit_tech();
  const RunShape fp32 = shape_of(NumberFormat::fp32);
  ArchParams per_pe;
  per_pe.subdivision.structure = SubdivisionStructure::pool;
  per_pe.subdivision.pes = 2;
  ArchParams shared = per_pe;
  shared.subdivision.unit_sharing = UnitSharing::shared;
  shared.subdivision.box_units = 1;
  shared.subdivision.ray_box_units = 2;
  EXPECT_EQ(box_units_per_intersection_unit(per_pe), 8);
  EXPECT_EQ(box_units_per_intersection_unit(shared), 1);
  EXPECT_EQ(ray_box_units_per_intersection_unit(shared), 2);
  const AreaEnergy own = area_energy(per_pe, tech, fp32, {});
  const AreaEnergy pooled = area_energy(shared, tech, fp32, {});
  const double one_box = component(own.area_mm2, "box_units") / 8, one_ray_box = component(own.area_mm2, "ray_box_units") / 8;
  // Box: 1 x 7 x (4 x 32) point-in mux bits; REG 8 requests + 1 x 3 owner + 1 pointer bits.
  EXPECT_NEAR(component(pooled.area_mm2, "box_units"), one_box + (896 * 0.0625 + 12 * 2 + 8.0 / 32) / 1e6, 1e-12);
  // Ray-box: 2 x 7 x 192 in + 8 x 1 x 65 out mux bits; REG 8 + 2 x 3 + 1; BIT 16 / 32.
  EXPECT_NEAR(component(pooled.area_mm2, "ray_box_units"),
              2 * one_ray_box + (3208 * 0.0625 + 15 * 2 + 16.0 / 32) / 1e6, 1e-12);
  for (const char* c : {"bisecting_units", "sorters", "cp_stack"})
    EXPECT_DOUBLE_EQ(component(pooled.area_mm2, c), component(own.area_mm2, c)) << c;
  // Energy: the same counted boxes and tests cost the same plus the mux levels passed.
  OpCounts counts;
  counts.box_points = 1000;
  counts.ray_box_tests = 100;
  const double own_box = component(area_energy(per_pe, tech, fp32, counts).energy_uj, "box_units") -
                         component(own.energy_uj, "box_units");
  const double pooled_box = component(area_energy(shared, tech, fp32, counts).energy_uj, "box_units") -
                            component(pooled.energy_uj, "box_units");
  // Per point 4 x 32 bits through ceil(log2 8) = 3 levels at 0.1 / 160 pJ per mux bit.
  EXPECT_NEAR(pooled_box - own_box, 1000 * 128 * 3 * (0.1 / 160) / 1e6, 1e-12);
}

TEST(AreaEnergy, TheCornerFollowsTheClock) {
  const TechParams t = load_tech("cmos40");
  EXPECT_EQ(corner_for(t, 20).period_ns, 10);     // 50 ns: the slowest corner, 10 ns
  EXPECT_EQ(corner_for(t, 100).period_ns, 10);
  EXPECT_EQ(corner_for(t, 101).period_ns, 6);     // 9.9 ns
  EXPECT_EQ(corner_for(t, 250).period_ns, 4);
  EXPECT_EQ(corner_for(t, 300).period_ns, 3);     // 3.33 ns
  EXPECT_EQ(corner_for(t, 1000).period_ns, 1);
  EXPECT_EQ(corner_for(t, 2000).period_ns, 1);    // faster than every corner: the fastest
  // Aladdin's 32-bit multiplier: 4595 um^2 at 10 ns against 6351 at 1 ns (28 % smaller).
  const ArithFormat int32{NumberFormat::fixed, 0, 32};
  EXPECT_NEAR(operator_costs(t, 20, int32).mul.um2, 4595, 1e-9);
  EXPECT_NEAR(operator_costs(t, 1000, int32).mul.um2, 6351, 1e-9);
  ArchParams slow, fast;
  fast.clock_mhz = 1000;
  EXPECT_LT(area_energy(slow, t, RunShape{}, {}).total_mm2.value,
            area_energy(fast, t, RunShape{}, {}).total_mm2.value);
  EXPECT_EQ(area_energy(slow, t, RunShape{}, {}).corner_ns, 10);
}

TEST(AreaEnergy, SramIsTheFitWithMacrosPortsAndLeakage) {
  const TechParams tech = unit_tech();
  // 0.5 um^2 per bit, 0.01 pJ per width bit, 0.001 uW per bit.
  const UnitCost a = sram_cost(tech, 8192, 64);
  EXPECT_NEAR(a.um2, 4096, 1e-9);
  EXPECT_NEAR(a.pj, 0.64, 1e-12);
  EXPECT_NEAR(a.uw, 8.192, 1e-12);
  EXPECT_NEAR(sram_cost(tech, 8192, 64, 2).um2, 2 * 4096, 1e-9);  // port_area 1
  // 2048-bit rows are two 1024-bit macros: the same bits, the energy of both halves.
  const UnitCost wide = sram_cost(tech, 16384, 2048);
  EXPECT_NEAR(wide.um2, 8192, 1e-9);
  EXPECT_NEAR(wide.pj, 20.48, 1e-12);
  EXPECT_EQ(sram_cost(tech, 0, 64).um2, 0);
  // The path stack: its entries x entry bits, one row per access.
  const ArchParams arch;
  const double path_bits = 8.0 * (1 + 3 + 8);  // path_length 4, fp64: 12 bytes
  EXPECT_NEAR(component(area_energy(arch, tech, RunShape{}, {}).area_mm2, "path_stack"),
              arch.path_stack.onchip_entries * path_bits * 0.5 / 1e6, 1e-12);
}

TEST(AreaEnergy, LeakageIsPowerTimesElapsedTimeAndClockIsAShareOfLogic) {
  const ArchParams arch;  // 20 MHz: 50 ns per cycle
  OpCounts c;
  c.elapsed_cycles = 1000;
  c.host_bytes = 10;
  c.path_accesses = 3;
  const RunShape shape;
  const AreaEnergy e = area_energy(arch, unit_tech(0.25), shape, c);
  const double host_bits = 7 * 32 + 64.0 * (2 + 8 + 4 + 5) + 64.0 * (2 * (5 + 5) + 5 * 25);
  // host registers: 0.2 uW per bit x 50 ns x 1000 cycles (1e-3 pJ per uW ns), and 10 bytes
  // written at 0.02 pJ per bit plus the 25 % clock-tree share.
  const double host_leak_pj = host_bits * 0.2 * 50 * 1000 * 1e-3;
  const double host_dyn_pj = 10 * 8 * 0.02;
  EXPECT_NEAR(component(e.energy_uj, "host_registers"), (host_leak_pj + 1.25 * host_dyn_pj) / 1e6, 1e-12);
  bool seen = false;
  for (const auto& [name, uj] : e.leakage_uj) {
    if (name != "host_registers") continue;
    seen = true;
    EXPECT_NEAR(uj, host_leak_pj / 1e6, 1e-12);
  }
  for (const auto& [name, uj] : e.clock_uj) {
    if (name == "host_registers") {
      EXPECT_NEAR(uj, 0.25 * host_dyn_pj / 1e6, 1e-15);
    }
  }
  EXPECT_TRUE(seen);
  // SRAM: no clock share (its fit includes its periphery); 96-bit rows at 0.01 pJ a bit.
  const double path_bits = 96;
  const double path_leak_pj = arch.path_stack.onchip_entries * path_bits * 0.001 * 50 * 1000 * 1e-3;
  EXPECT_NEAR(component(e.energy_uj, "path_stack"), (3 * 0.96 + path_leak_pj) / 1e6, 1e-12);
  // No elapsed cycles, no leakage.
  c.elapsed_cycles = 0;
  c.path_accesses = 0;
  EXPECT_NEAR(component(area_energy(arch, unit_tech(0.25), shape, c).energy_uj, "host_registers"),
              1.25 * host_dyn_pj / 1e6, 1e-15);
}

TEST(AreaEnergy, IntervalsAreTheBandAroundEachComponent) {
  const ArchParams arch;
  OpCounts c;
  c.multiplies = 100;
  const AreaEnergy e = area_energy(arch, unit_tech(0, "2.5"), RunShape{}, c);
  double low = 0, high = 0, value = 0;
  for (const auto& [name, v] : e.area_mm2) {
    EXPECT_NEAR(v.low, v.value / 2.5, 1e-15) << name;
    EXPECT_NEAR(v.high, v.value * 2.5, 1e-15) << name;
    low += v.low;
    high += v.high;
    value += v.value;
  }
  EXPECT_NEAR(e.total_mm2.value, value, 1e-12);
  EXPECT_NEAR(e.total_mm2.low, low, 1e-12);
  EXPECT_NEAR(e.total_mm2.high, high, 1e-12);
  EXPECT_NEAR(e.total_uj.low, e.total_uj.value, 1e-15);  // energy band 1 in unit_tech
  const nlohmann::json j = to_json(e);
  EXPECT_EQ(j["area"]["total_mm2_low"], e.total_mm2.low);
  EXPECT_EQ(j["area"]["total_mm2_high"], e.total_mm2.high);
  EXPECT_EQ(j["area"]["bisecting_units_mm2_high"], e.area_mm2[0].second.high);
  EXPECT_EQ(j["energy"]["total_uj_low"], e.total_uj.low);
  EXPECT_EQ(j["tech"]["corner_ns"], 10);
  EXPECT_TRUE(j["energy_parts"]["leakage"].contains("cp_stack_uj"));
}

TEST(AreaEnergy, EnergyIsTheCountedEventsTimesTheUnitPrices) {
  const ArchParams arch;
  const TechParams tech = unit_tech(0, "1", 0);  // no leakage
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
  c.elapsed_cycles = 123456;
  RunShape shape;  // fp64, postponed division: factors stored
  const AreaEnergy e = area_energy(arch, tech, shape, c);
  const OperatorCosts o = operator_costs(tech, arch.clock_mhz, shape.format);
  const double mul = o.mul.pj, add = o.add.pj, div = o.div.pj, cmp = o.cmp.pj;
  EXPECT_NEAR(cmp, 2.0, 1e-12);  // 1 pJ per 32 bits, 64 stored bits
  const double reg = 0.02 * 64;  // one stored number
  const double cp_bits = 8.0 * (10 + 8 * 20 + 8 * (4 * 25 + 25));  // docs/tlm.md: 1170 bytes
  const double path_bits = 8.0 * (1 + 3 + 8);                      // path_length 4
  // cp rows are 9360 bits: 10 macros of 936 bits, each 0.01 pJ per width bit.
  const std::map<std::string, double> pj = {
      {"bisecting_units", 1000 * mul + 3000 * add + 7 * div + 400 * 5 * reg},
      {"box_units", 2700 * div + 900 * (6 * cmp + 4 * reg)},
      {"ray_box_units", 100 * (6 * add + 6 * mul + 11 * cmp + 6 * reg)},
      {"sorters", 25 * 5 * cmp},
      {"cp_stack", 11 * cp_bits * 0.01},
      {"path_stack", 50 * path_bits * 0.01},
      {"host_registers", 4096 * 8 * 0.02},
      {"patch_cache", 0},
      {"offchip", 1000 * 100.0}};
  double sum = 0;
  for (const auto& [name, v] : pj) {
    EXPECT_NEAR(component(e.energy_uj, name), v / 1e6, 1e-12 * std::max(1.0, v)) << name;
    sum += v / 1e6;
  }
  EXPECT_EQ(e.energy_uj.size(), pj.size());
  EXPECT_NEAR(e.total_uj.value, sum, 1e-12 * sum);
  // No counts, no energy; the area does not depend on them.
  const AreaEnergy idle = area_energy(arch, tech, shape, {});
  EXPECT_EQ(idle.total_uj.value, 0.0);
  EXPECT_EQ(idle.total_mm2.value, e.total_mm2.value);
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
  const TechParams sram = unit_tech();  // 0.5 um^2 per SRAM bit
  ArchParams arch;
  const RunShape shape;
  const double cp = component(area_energy(arch, sram, shape, {}).area_mm2, "cp_stack");
  EXPECT_NEAR(cp, 16 * 1170 * 8 * 0.5 / 1e6, 1e-12);  // 16 entries of the 5x5 order-5 patch
  arch.control_point_stack.onchip_entries = 32;
  arch.control_point_stack.high_watermark = 32;
  EXPECT_NEAR(component(area_energy(arch, sram, shape, {}).area_mm2, "cp_stack"), 2 * cp, 1e-12);
  arch.max_net = 9;
  EXPECT_GT(component(area_energy(arch, sram, shape, {}).area_mm2, "cp_stack"), 2 * cp);
}

TEST(TechFile, BuiltInHasAladdinsCornersAndABandPerComponent) {
  const TechParams t = load_tech("cmos40");
  EXPECT_EQ(t.name, "cmos40");
  EXPECT_EQ(t.reference_bits, 32);
  ASSERT_EQ(t.corners.size(), 7u);
  EXPECT_EQ(t.corners.front().period_ns, 1);
  EXPECT_EQ(t.corners.back().period_ns, 10);
  // Aladdin common/power_func.h: ADD_1ns_area 277.98, MUL_1ns_area 6351.3, MUL_10ns 4595,
  // MUL_1ns_dynamic_energy 12.683, REG area 5.9814 per bit.
  EXPECT_EQ(t.corners.front().area_um2.adder, 278);
  EXPECT_EQ(t.corners.front().area_um2.multiplier, 6351);
  EXPECT_EQ(t.corners.back().area_um2.multiplier, 4595);
  EXPECT_EQ(t.corners.front().energy_pj.multiplier, 12.68);
  EXPECT_EQ(t.corners.front().area_um2.register_bit, 5.981);
  EXPECT_EQ(t.offchip_pj_per_byte, 250);
  for (const std::string& c : area_components()) EXPECT_GE(t.area_band.at(c), 1.0) << c;
  for (const std::string& c : energy_components()) EXPECT_GE(t.energy_band.at(c), 1.0) << c;
}

std::string error_of(const std::string& text) {
  try {
    parse_tech(text, "t.yaml");
  } catch (const ArchError& e) {
    return e.what();
  }
  return "";
}

// unit_tech_text() with the first `from` replaced by `to`.
std::string unit_with(const std::string& from, const std::string& to) {
  std::string t = unit_tech_text();
  const std::size_t at = t.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return t.replace(at, from.size(), to);
}

TEST(TechFile, StrictParsingNamesFileAndLine) {
  const std::string good = load_tech("cmos40").source;  // configs/tech/cmos40.yaml
  EXPECT_EQ(good, "configs/tech/cmos40.yaml");
  EXPECT_EQ(error_of(unit_tech_text()), "");
  struct Case {
    const char *from, *to, *error;
  };
  for (const Case& c : {
           Case{"reference_bits: 32\n", "reference_bits: 32\ncolour: red\n", "t.yaml:3: unknown key 'colour'"},
           {"  adder: [100]", "  adder: [100, 200]", "t.yaml:5: area_um2.adder: 2 numbers for 1 corners (corners_ns)"},
           {"  multiplier: [1000]", "  multiplier: [-1000]", "t.yaml:6: area_um2.multiplier: -1000 is negative"},
           {"  adder: [100]", "  adderr: [100]", "t.yaml:5: unknown key 'area_um2.adderr'"},
           {"  logic: [1]", "  logic: [x]", "t.yaml:8: area_um2.logic: 'x' is not a valid number"},
           {"  logic: [1]", "  logic: 1", "t.yaml:8: area_um2.logic: expected a list of numbers, one per corner"},
           {"corners_ns: [10]", "corners_ns: [10, 5]", "t.yaml:3: corners_ns: periods must be positive and ascending"},
           {"    sorters: 1", "    sorters: 0.5", "t.yaml:40: band.area.sorters: 0.5 is below 1 (a x/÷ factor)"},
       })
    EXPECT_EQ(error_of(unit_with(c.from, c.to)), c.error) << c.to;
  EXPECT_NE(error_of(unit_with("    patch_cache: 1\n", "")).find(": band.area.patch_cache: missing"),
            std::string::npos);
  EXPECT_EQ(error_of(unit_with("    offchip: 1", "    offchip: 1\n    dram: 2")),
            "t.yaml:55: unknown key 'band.energy.dram'");
  EXPECT_EQ(error_of(unit_with("  max_width_bits: 1024", "  max_width_bits: 0")),
            "t.yaml:32: sram.max_width_bits: must be at least 1");
  EXPECT_EQ(error_of(unit_with("clock_tree_share: 0.000000", "clock_tree_share: .nan")).rfind("t.yaml:34: clock_tree_share: must be finite", 0),
            0u);
  EXPECT_EQ(error_of(unit_with("offchip_pj_per_byte: 100\n", "")).rfind("t.yaml:1: offchip_pj_per_byte: missing", 0),
            0u);
  EXPECT_EQ(error_of(unit_with("  register_bit: [2]\n", "")).rfind("t.yaml:4: area_um2.register_bit: missing", 0),
            0u);
  EXPECT_EQ(error_of("name: t\nreference_bits: 0\n"),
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
