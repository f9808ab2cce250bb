#include "chip/area_energy.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "datapath/schedule.h"
#include "golden/patch.h"
#include "scene/input_error.h"
#include "scene/settings.h"
#include "scene/yaml_input.h"
#include "tlm/host_interface.h"
#include "tlm/stacks/control_point_stack.h"
#include "tlm/stacks/path_stack.h"
#include "tlm/subdivision/bisecting_unit.h"
#include "tlm/subdivision/box_unit.h"
#include "tlm/subdivision/ray_box_unit.h"
#include "tlm/subdivision/sorter.h"
#include "tlm/subdivision/subdivision_unit.h"

namespace rbsim::tlm {

namespace {


// The last component of a stats group path ("top.unit1.subdivision.box_unit_0" -> box_unit_0).
std::string leaf_of(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

std::int64_t scalar_in(const nlohmann::json& group, const char* name) {
  for (const nlohmann::json& s : group["stats"])
    if (s["name"] == name && s["kind"] == "scalar") return s["value"].get<std::int64_t>();
  return 0;
}

constexpr double kUm2PerMm2 = 1e6;
constexpr double kPjPerUj = 1e6;

// Arithmetic of one unit kind: what the module declares (its static resources()).
using Units = sim::Resources;

// "6 mul, 6 add, 11 cmp, 14 register numbers each": a unit's declared resources; with
// `zeros`, the functional units it lacks are listed too ("0 div").
std::string describe(const Units& u, bool zeros) {
  std::string out;
  const auto item = [&](double count, const char* what) {
    if (count == 0 && !zeros) return;
    out += std::to_string(static_cast<int>(count)) + " " + what + ", ";
  };
  item(u.multipliers, "mul");
  item(u.adders, "add");
  item(u.dividers, "div");
  item(u.comparators, "cmp");
  return out + std::to_string(static_cast<int>(u.register_numbers)) + " register numbers each";
}

using Price = UnitCost;
Price operator+(Price a, const Price& b) { return {a.um2 + b.um2, a.pj + b.pj, a.uw + b.uw}; }
Price operator*(double k, const Price& p) { return {k * p.um2, k * p.pj, k * p.uw}; }

// A primitive of the cell table (at reference_bits) times `scale`.
Price cell(const TechCorner& c, double Primitives::*which, double scale) {
  return {scale * (c.area_um2.*which), scale * (c.energy_pj.*which), scale * (c.leakage_uw.*which)};
}

// The functional units of one number format, each built from the cell table's primitives
// (docs/area_energy.md "Functional units"): b operand (significand) bits, e exponent bits,
// s stored bits, all against reference_bits r.
struct Operators {
  Price mul, add, div, cmp;
};
Operators operators(const TechCorner& c, const ArithFormat& f, int ref) {
  const double b = operand_bits(f), s = storage_bits(f), r = ref;
  const double w = b / r;
  // A barrel shifter has log2(width) levels of width 2:1 muxes: Aladdin's is 32 bits wide.
  const double barrel = b * std::log2(b) / (r * std::log2(r));
  const double one_level = b / (r * std::log2(r));  // a 1-position (normalising) shift
  const Price significand_mul = cell(c, &Primitives::multiplier, w * w);
  // Aladdin prices integer DIV on its MUL model (power_func.h: "MUL: integer MUL,DIV").
  const Price significand_div = significand_mul;
  const Price round = cell(c, &Primitives::adder, w);          // rounding incrementer
  const Price compare = cell(c, &Primitives::adder, s / r);     // a subtract of the stored bits
  if (f.format == NumberFormat::fixed) return {significand_mul, round, significand_div, compare};
  const double e = f.format == NumberFormat::fp64 ? 11 : 8;
  const Price exponent = cell(c, &Primitives::adder, e / r);
  const Price sign = cell(c, &Primitives::logic, 1 / r);
  const Price normalise_1 = cell(c, &Primitives::shifter, one_level);
  Operators o;
  o.mul = significand_mul + exponent + normalise_1 + round + sign;
  o.div = significand_div + exponent + normalise_1 + round + sign;
  // Exponent difference, alignment shift, significand add (guard, round, sticky bits),
  // leading-zero count, normalising shift, rounding, exponent adjust.
  o.add = exponent + cell(c, &Primitives::shifter, barrel) + cell(c, &Primitives::adder, (b + 3) / r) +
          cell(c, &Primitives::logic, w) + cell(c, &Primitives::shifter, barrel) + round + exponent;
  o.cmp = compare;
  return o;
}

// What a unit instantiates (Resources) priced: functional units and register bits.
Price units_price(const Units& u, const Operators& o, const TechCorner& c, int store_bits) {
  return u.multipliers * o.mul + u.dividers * o.div + u.adders * o.add + u.comparators * o.cmp +
         cell(c, &Primitives::register_bit, u.register_numbers * store_bits + u.register_bits);
}

// An SRAM of `bits` accessed `width` bits at a time through `ports` read-write ports: the
// tech file's CACTI fit; a row wider than the fit's widths is side-by-side macros.
Price sram_price(const SramFit& s, double bits, double width, int ports = 1) {
  if (bits <= 0 || width <= 0) return {};
  const double macros = std::ceil(width / s.max_width_bits);
  const double b = bits / macros, w = width / macros;
  const double port_factor = 1 + s.port_area * (ports - 1);
  return macros * Price{port_factor * s.area_um2_coeff * std::pow(b, s.area_bits_exponent) *
                            std::pow(w, s.area_width_exponent),
                        s.energy_pj_coeff * std::pow(b, s.energy_bits_exponent) *
                            std::pow(w, s.energy_width_exponent),
                        s.leakage_uw_per_bit * b + s.leakage_uw_per_width_bit * w};
}

// arch.subdivision.unit_sharing shared (issue 22): what sharing N units among R = 4P
// quadrant lanes adds per unit kind, in the cell table's terms (docs/area_energy.md
// "Shared box and ray-box units"). Each unit reads its operands from one of R lanes and
// each lane its result from one of N units: an R:1 (N:1) multiplexer per bit, R - 1 (N - 1)
// 2:1 muxes, each priced as one level of Aladdin's barrel SHIFTER (the house's 2:1 mux,
// see `operators`). The round-robin arbiter: a request flop per lane, a grant-owner
// register of ceil(log2 R) bits per unit and a pointer of ceil(log2 P) bits (REG), and one
// BIT gate per (lane, unit) pair for the priority logic.
struct SharingPrice {
  Price box, ray_box;
  double point_pj = 0, test_pj = 0;  // per box point, per ray-box test: the mux levels passed
  std::string box_what, ray_box_what;
};
SharingPrice sharing_price(const ArchParams& arch, const TechCorner& c, int ref, int sb) {
  const int pes = arch.subdivision.pes, lanes = 4 * pes;
  const double r = ref;
  const Price mux_bit = cell(c, &Primitives::shifter, 1 / (r * std::log2(r)));  // one 2:1 mux
  const auto levels = [](int inputs) { return inputs > 1 ? std::ceil(std::log2(inputs)) : 0.0; };
  const auto arbiter = [&](int units) {
    const double bits = lanes + units * levels(lanes) + levels(pes);
    return cell(c, &Primitives::register_bit, bits) + cell(c, &Primitives::logic, lanes * units / r);
  };
  const auto crossbar = [&](int units, double in_bits, double out_bits) {
    return (units * (lanes - 1) * in_bits + lanes * (units - 1) * out_bits) * mux_bit;
  };
  // Box units: a point in (x, y, z, w), the box out (6 numbers); ray-box units: the box in,
  // t_near, t_far and the hit flag out.
  const int nb = arch.subdivision.box_units, nr = arch.subdivision.ray_box_units;
  SharingPrice s;
  s.box = crossbar(nb, 4.0 * sb, 6.0 * sb) + arbiter(nb);
  s.ray_box = crossbar(nr, 6.0 * sb, 2.0 * sb + 1) + arbiter(nr);
  s.point_pj = 4.0 * sb * levels(lanes) * mux_bit.pj;
  s.test_pj = (6.0 * sb * (levels(nb) + levels(lanes)) + (2.0 * sb + 1) * levels(nr)) * mux_bit.pj;
  const auto what = [&](int units) {
    return ", shared by " + std::to_string(lanes) + " quadrant lanes (round-robin arbiter, " +
           std::to_string(units) + " x " + std::to_string(lanes) + " crossbar)";
  };
  s.box_what = what(nb);
  s.ray_box_what = what(nr);
  return s;
}

}  // namespace


int box_units_per_subdivision(const ArchParams& arch) {
  return shares_box_units(arch) ? 0 : arch.subdivision.box_units;
}
int subdivision_units_per_intersection_unit(const ArchParams& arch) {
  switch (arch.subdivision.structure) {
    case SubdivisionStructure::pool:
      return arch.subdivision.pes;
    case SubdivisionStructure::tree:
      return tree_subdivision_units(arch.subdivision.tree_levels);
    case SubdivisionStructure::stages:
      break;
  }
  return 1;
}
int ray_box_units_per_subdivision(const ArchParams& arch) {
  return shares_box_units(arch) ? 0 : arch.subdivision.ray_box_units;
}
bool shares_box_units(const ArchParams& arch) {
  return arch.subdivision.structure == SubdivisionStructure::pool &&
         arch.subdivision.unit_sharing == UnitSharing::shared;
}
int box_units_per_intersection_unit(const ArchParams& arch) {
  return shares_box_units(arch) ? arch.subdivision.box_units
                                : subdivision_units_per_intersection_unit(arch) * box_units_per_subdivision(arch);
}
int ray_box_units_per_intersection_unit(const ArchParams& arch) {
  return shares_box_units(arch) ? arch.subdivision.ray_box_units
                                : subdivision_units_per_intersection_unit(arch) * ray_box_units_per_subdivision(arch);
}
int patch_cache_entries(const ArchParams& arch) {
  return arch.host_interface.patch_cache_entries;
}

int operand_bits(const ArithFormat& f) {
  switch (f.format) {
    case NumberFormat::fp64: return 53;
    case NumberFormat::fp32: return 24;
    case NumberFormat::fixed: return f.int_bits + f.frac_bits;
  }
  return 53;
}

int storage_bits(const ArithFormat& f) {
  switch (f.format) {
    case NumberFormat::fp64: return 64;
    case NumberFormat::fp32: return 32;
    case NumberFormat::fixed: return f.int_bits + f.frac_bits + 1;
  }
  return 64;
}

RunShape run_shape(const IntersectParams& p) {
  RunShape s;
  s.format = p.subdivision.arith;
  s.postponed_division = p.subdivision.postpone_division;
  s.path_length = p.path_length;
  s.max_depth = p.max_depth;
  return s;
}

const std::vector<std::pair<const char*, std::int64_t OpCounts::*>>& op_count_fields() {
  static const std::vector<std::pair<const char*, std::int64_t OpCounts::*>> f = {
      {"multiplies", &OpCounts::multiplies},       {"adds", &OpCounts::adds},
      {"divides", &OpCounts::divides},             {"bisect_points", &OpCounts::bisect_points},
      {"box_points", &OpCounts::box_points},       {"box_divisions", &OpCounts::box_divisions},
      {"ray_box_tests", &OpCounts::ray_box_tests}, {"sorts", &OpCounts::sorts},
      {"cp_accesses", &OpCounts::cp_accesses},     {"path_accesses", &OpCounts::path_accesses},
      {"host_bytes", &OpCounts::host_bytes},       {"offchip_bytes", &OpCounts::offchip_bytes},
      {"elapsed_cycles", &OpCounts::elapsed_cycles}};
  return f;
}

OpCounts op_counts_of_state(const nlohmann::json& state, std::uint64_t elapsed_cycles) {
  OpCounts c;
  c.elapsed_cycles = static_cast<std::int64_t>(elapsed_cycles);
  for (const nlohmann::json& g : state) {
    const std::string path = g["path"].get<std::string>();
    const std::string role = g["role"].get<std::string>();
    const std::string leaf = leaf_of(path);
    if (starts_with(leaf, "bisect_")) {
      c.multiplies += scalar_in(g, "multiplies");
      c.adds += scalar_in(g, "adds");
      c.divides += scalar_in(g, "divides");
      c.bisect_points += scalar_in(g, "new_points") + scalar_in(g, "copied_points");
    } else if (starts_with(leaf, "box_unit_")) {
      // Three divisions per point, except in boxes that bypassed the divider (all weights
      // 1); the stats count those boxes, not their points, so their points are the
      // unit's mean points per box (exact when a frame's patches have equal nets).
      const std::int64_t points = scalar_in(g, "points");
      const std::int64_t boxes = scalar_in(g, "operations");
      const std::int64_t undivided = scalar_in(g, "undivided_boxes");
      c.box_points += points;
      if (boxes > 0) c.box_divisions += 3 * (points - points * undivided / boxes);
    } else if (starts_with(leaf, "ray_box_unit_")) {
      c.ray_box_tests += scalar_in(g, "operations");
    } else if (leaf == "sorter") {
      c.sorts += scalar_in(g, "operations");
    } else if (leaf == "offchip_memory") {
      c.offchip_bytes += scalar_in(g, "bytes_read") + scalar_in(g, "bytes_written");
    }
    const auto stack_accesses = [&g] {
      return scalar_in(g, "pushes") + scalar_in(g, "onchip_hits") + scalar_in(g, "misses");
    };
    if (role == ControlPointStack::kRole) c.cp_accesses += stack_accesses();
    if (role == PathStack::kRole) c.path_accesses += stack_accesses();
    if (role == HostInterface::kRole)
      c.host_bytes += scalar_in(g, "bytes_read") + scalar_in(g, "bytes_written");
  }
  return c;
}

CostModel cost_model(const ArchParams& arch, const TechParams& tech, const RunShape& shape) {
  CostModel m;
  m.tech = tech.name;
  m.tech_source = tech.source;
  const int ob = operand_bits(shape.format);
  const int sb = storage_bits(shape.format);
  m.operand_bits = ob;
  m.storage_bits = sb;
  m.clock_mhz = arch.clock_mhz;
  const TechCorner& corner = corner_for(tech, arch.clock_mhz);  // the slowest that meets the clock
  m.corner_ns = corner.period_ns;
  const Operators op = operators(corner, shape.format, tech.reference_bits);
  const Price reg_number = cell(corner, &Primitives::register_bit, sb);
  const double n = arch.intersection_units;
  const int factor = shape.postponed_division ? 1 : 0;  // f_i beside R_i (Fig. 6)

  // What each module declares it instantiates (its static resources(); the stacks' entry
  // sizes, the host interface's register bank), times the units the architecture has.
  const Units bisect = BisectingUnit::resources(arch.subdivision.bisecting_unit, arch.max_order,
                                                shape.postponed_division);
  constexpr int kBisectingUnits = SubdivisionUnit::kBisectingUnits;
  constexpr Units box = BoxUnit::resources();
  constexpr Units ray_box = RayBoxUnit::resources();
  constexpr Units sorter = Sorter::resources();
  // Stack entries on chip sized from the register limits (docs/tlm.md: the largest entry is
  // a max_order x max_order patch of max_net x max_net points); a row is accessed whole.
  RationalPatch largest;
  largest.order_u = largest.order_v = arch.max_order;
  largest.count_u = largest.count_v = arch.max_net;
  const double cp_bits = 8.0 * static_cast<double>(cp_entry_bytes(largest, shape.postponed_division, shape.format));
  const double path_bits =
      8.0 * static_cast<double>(path_entry_bytes(shape.path_length, shape.max_depth, shape.format));
  const double patch_bits = HostInterface::patch_bits(arch.max_order, arch.max_net);
  const double host_bits = HostInterface::bank_bits(arch.max_order, arch.max_net);
  const int cache_entries = patch_cache_entries(arch);

  // structure pool: P subdivision PEs per intersection unit, each a whole subdivision unit
  // (three bisecting units, its box and ray-box units, a sorter), priced like the stages'
  // one; the pool's queue entries are control-point entries in the stacks' SRAM. tree: the
  // four level-l PEs under one parent are one subdivision unit's slices, so L levels are
  // (4^L - 1) / 3 subdivision units, and its re-feed queue is priced as the pool's.
  const int pes = subdivision_units_per_intersection_unit(arch);
  const int queue_entries =
      arch.subdivision.structure == SubdivisionStructure::stages ? 0 : arch.subdivision.pool_queue_entries;
  const int box_count = box_units_per_intersection_unit(arch);
  const int ray_box_count = ray_box_units_per_intersection_unit(arch);
  const Price bisect_p = (pes * kBisectingUnits) * units_price(bisect, op, corner, sb);
  // A pool sharing its units: box_units / ray_box_units units and, per kind, the
  // round-robin arbiter and the crossbar between the PEs' 4P quadrant lanes and the units.
  const SharingPrice sharing = shares_box_units(arch) ? sharing_price(arch, corner, tech.reference_bits, sb)
                                                      : SharingPrice{};
  const Price box_p = box_count * units_price(box, op, corner, sb) + sharing.box;
  const Price ray_box_p = ray_box_count * units_price(ray_box, op, corner, sb) + sharing.ray_box;
  const Price sorter_p = pes * units_price(sorter, op, corner, sb);
  // arch.control_point_stack.spill recompute / preorder: a dropped entry is rebuilt from the
  // root patch along its path, so each control-point level (depths 0, path_length, ...)
  // keeps its path_length digits, its 8-bit depth and a stage-division flag in registers;
  // preorder holds no entry at all (its SRAM is 0). Neither needs an off-chip cp region.
  const CpSpill cp_spill = arch.control_point_stack.spill;
  const int cp_entries = cp_spill == CpSpill::preorder ? 0 : arch.control_point_stack.onchip_entries;
  const int cp_levels = std::max(1, (shape.max_depth + shape.path_length - 1) / shape.path_length);
  const double cp_path_bits =
      cp_spill == CpSpill::store ? 0.0 : cp_levels * (2.0 * shape.path_length + 8 + 1);
  const Price cp_p =
      sram_price(tech.sram, (cp_entries + queue_entries) * cp_bits, cp_bits) +
      cell(corner, &Primitives::register_bit, cp_path_bits);
  const Price path_p = sram_price(tech.sram, arch.path_stack.onchip_entries * path_bits, path_bits);
  const Price host_p = cell(corner, &Primitives::register_bit, host_bits);
  const Price cache_p = sram_price(tech.sram, cache_entries * patch_bits, patch_bits);
  const auto area = [&](const char* c, const Price& p, std::string what) {
    m.area.push_back({c, n * p.um2, std::move(what), tech.area_band.at(c)});
  };
  area("bisecting_units", bisect_p,
       std::to_string(pes * kBisectingUnits) + " per intersection unit: " + describe(bisect, true));
  area("box_units", box_p,
       std::to_string(box_count) + " per intersection unit: " + describe(box, false) + sharing.box_what);
  area("ray_box_units", ray_box_p,
       std::to_string(ray_box_count) + " per intersection unit: " + describe(ray_box, false) +
           sharing.ray_box_what);
  area("sorters", sorter_p,
       std::to_string(pes) + " per intersection unit: " + std::to_string(static_cast<int>(sorter.comparators)) +
           " cmp, " + std::to_string(static_cast<int>(sorter.register_numbers)) + " keys");
  area("cp_stack", cp_p,
       std::to_string(cp_entries) + " on-chip entries" +
           (queue_entries > 0 ? " + " + std::to_string(queue_entries) + " queue entries" : std::string()) +
           " of " + std::to_string(static_cast<long>(cp_bits)) + " bits (SRAM)" +
           (cp_path_bits > 0 ? " + " + std::to_string(static_cast<long>(cp_path_bits)) +
                                   " path-record register bits (spill " +
                                   (cp_spill == CpSpill::preorder ? "preorder" : "recompute") + ")"
                             : std::string()));
  area("path_stack", path_p,
       std::to_string(arch.path_stack.onchip_entries) + " on-chip entries of " +
           std::to_string(static_cast<long>(path_bits)) + " bits (SRAM)");
  area("host_registers", host_p,
       std::to_string(static_cast<long>(host_bits)) + " register bits per intersection unit");
  // One cache per register bank (host_interface.h), so per intersection unit.
  area("patch_cache", cache_p,
       std::to_string(cache_entries) + " entries of " + std::to_string(static_cast<long>(patch_bits)) +
           " bits per intersection unit (SRAM)");

  // Dynamic energy per counted event; logic components pay the clock-tree share on top
  // (the SRAM fit includes its own periphery, off-chip is off the chip's clock).
  const auto dynamic = [&](const char* c, const char* count, double pj, bool clocked) {
    m.energy.push_back({c, count, pj, "dynamic"});
    if (clocked && tech.clock_tree_share > 0)
      m.energy.push_back({c, count, pj * tech.clock_tree_share, "clock"});
  };
  dynamic("bisecting_units", "multiplies", op.mul.pj, true);
  dynamic("bisecting_units", "adds", op.add.pj, true);
  dynamic("bisecting_units", "divides", op.div.pj, true);
  dynamic("bisecting_units", "bisect_points", (4 + factor) * reg_number.pj, true);
  dynamic("box_units", "box_divisions", op.div.pj, true);
  // Per point: the min/max comparators and the point read (4 numbers).
  dynamic("box_units", "box_points", box.comparators * op.cmp.pj + 4 * reg_number.pj, true);
  // Shared units: the operands through the crossbar's mux levels (a component's terms stay
  // together: evaluate sums runs of one component).
  if (shares_box_units(arch)) dynamic("box_units", "box_points", sharing.point_pj, true);
  // Per test: every operator once and the box read (6 numbers).
  dynamic("ray_box_units", "ray_box_tests",
          ray_box.adders * op.add.pj + ray_box.multipliers * op.mul.pj + ray_box.comparators * op.cmp.pj +
              6 * reg_number.pj,
          true);
  if (shares_box_units(arch)) dynamic("ray_box_units", "ray_box_tests", sharing.test_pj, true);
  dynamic("sorters", "sorts", sorter.comparators * op.cmp.pj, true);
  dynamic("cp_stack", "cp_accesses", cp_p.pj, false);
  dynamic("path_stack", "path_accesses", path_p.pj, false);
  dynamic("host_registers", "host_bytes", 8 * corner.energy_pj.register_bit, true);
  dynamic("offchip", "offchip_bytes", tech.offchip_pj_per_byte, false);
  // Leakage: every instantiated cell leaks for the whole run (no power gating), per
  // simulated cycle its power times the clock period (uW x ns = 1e-3 pJ).
  const double period_ns = 1000.0 / arch.clock_mhz;
  const std::pair<const char*, const Price*> leaking[] = {
      {"bisecting_units", &bisect_p}, {"box_units", &box_p},   {"ray_box_units", &ray_box_p},
      {"sorters", &sorter_p},         {"cp_stack", &cp_p},     {"path_stack", &path_p},
      {"host_registers", &host_p},    {"patch_cache", &cache_p}};
  for (const auto& [c, p] : leaking) {
    // Terms stay in component order: the leakage term goes after the component's others.
    std::size_t at = 0;
    for (std::size_t i = 0; i < m.energy.size(); ++i)
      if (m.energy[i].component == c) at = i + 1;
    if (at == 0) at = m.energy.size() - 1;  // patch_cache has no dynamic term: before offchip
    m.energy.insert(m.energy.begin() + static_cast<long>(at),
                    {c, "elapsed_cycles", n * p->uw * period_ns * 1e-3, "leakage"});
  }
  for (const std::string& c : energy_components()) m.energy_band.emplace_back(c, tech.energy_band.at(c));
  return m;
}

namespace {

Interval banded(double value, double band) { return {value, value / band, value * band}; }

void add_to(Interval& sum, const Interval& x) {
  sum.value += x.value;
  sum.low += x.low;
  sum.high += x.high;
}

double band_of(const std::vector<std::pair<std::string, double>>& bands, const std::string& c) {
  for (const auto& [name, f] : bands)
    if (name == c) return f;
  return 1;
}

}  // namespace

AreaEnergy evaluate(const CostModel& m, const OpCounts& counts) {
  AreaEnergy r;
  r.tech = m.tech;
  r.operand_bits = m.operand_bits;
  r.storage_bits = m.storage_bits;
  r.clock_mhz = m.clock_mhz;
  r.corner_ns = m.corner_ns;
  for (const CostModel::AreaItem& item : m.area) {
    r.area_mm2.emplace_back(item.component, banded(item.um2 / kUm2PerMm2, item.band));
    add_to(r.total_mm2, r.area_mm2.back().second);
  }
  std::vector<std::pair<std::string, double>> energy;
  for (const CostModel::EnergyTerm& term : m.energy) {
    std::int64_t count = 0;
    bool known = false;
    for (const auto& [name, field] : op_count_fields()) {
      if (term.count == name) {
        count = counts.*field;
        known = true;
      }
    }
    if (!known) throw std::logic_error("cost model: unknown count '" + term.count + "'");
    const double uj = static_cast<double>(count) * term.pj_each / kPjPerUj;
    if (energy.empty() || energy.back().first != term.component) {
      energy.emplace_back(term.component, 0.0);
      r.leakage_uj.emplace_back(term.component, 0.0);
      r.clock_uj.emplace_back(term.component, 0.0);
    }
    energy.back().second += uj;
    if (term.kind == "leakage") r.leakage_uj.back().second += uj;
    if (term.kind == "clock") r.clock_uj.back().second += uj;
  }
  for (const auto& [c, uj] : energy) {
    r.energy_uj.emplace_back(c, banded(uj, band_of(m.energy_band, c)));
    add_to(r.total_uj, r.energy_uj.back().second);
  }
  return r;
}

OperatorCosts operator_costs(const TechParams& tech, double clock_mhz, const ArithFormat& format) {
  const TechCorner& corner = corner_for(tech, clock_mhz);
  const Operators o = operators(corner, format, tech.reference_bits);
  return {corner.period_ns, o.mul, o.add, o.div, o.cmp};
}

UnitCost sram_cost(const TechParams& tech, double bits, double width_bits, int ports) {
  return sram_price(tech.sram, bits, width_bits, ports);
}

AreaEnergy area_energy(const ArchParams& arch, const TechParams& tech, const RunShape& shape,
                       const OpCounts& counts) {
  return evaluate(cost_model(arch, tech, shape), counts);
}

nlohmann::json to_json(const CostModel& m) {
  nlohmann::json area = nlohmann::json::array(), energy = nlohmann::json::array();
  for (const auto& a : m.area) area.push_back({a.component, a.um2, a.what, a.band});
  for (const auto& e : m.energy) energy.push_back({e.component, e.count, e.pj_each, e.kind});
  return {{"tech", m.tech},
          {"tech_source", m.tech_source},
          {"operand_bits", m.operand_bits},
          {"storage_bits", m.storage_bits},
          {"clock_mhz", m.clock_mhz},
          {"corner_ns", m.corner_ns},
          {"area", area},
          {"energy", energy},
          {"energy_band", m.energy_band}};
}

CostModel cost_model_from_json(const nlohmann::json& j) {
  CostModel m;
  m.tech = j.at("tech").get<std::string>();
  m.tech_source = j.at("tech_source").get<std::string>();
  m.operand_bits = j.at("operand_bits").get<int>();
  m.storage_bits = j.at("storage_bits").get<int>();
  m.clock_mhz = j.at("clock_mhz").get<double>();
  m.corner_ns = j.at("corner_ns").get<double>();
  for (const nlohmann::json& a : j.at("area"))
    m.area.push_back({a.at(0).get<std::string>(), a.at(1).get<double>(), a.at(2).get<std::string>(),
                      a.at(3).get<double>()});
  for (const nlohmann::json& e : j.at("energy"))
    m.energy.push_back({e.at(0).get<std::string>(), e.at(1).get<std::string>(), e.at(2).get<double>(),
                        e.at(3).get<std::string>()});
  m.energy_band = j.at("energy_band").get<std::vector<std::pair<std::string, double>>>();
  return m;
}

nlohmann::json to_json(const AreaEnergy& ae) {
  const auto put = [](nlohmann::json& into, const std::string& key, const Interval& x) {
    into[key] = x.value;
    into[key + "_low"] = x.low;
    into[key + "_high"] = x.high;
  };
  nlohmann::json area = nlohmann::json::object(), energy = nlohmann::json::object();
  for (const auto& [c, v] : ae.area_mm2) put(area, c + "_mm2", v);
  put(area, "total_mm2", ae.total_mm2);
  for (const auto& [c, v] : ae.energy_uj) put(energy, c + "_uj", v);
  put(energy, "total_uj", ae.total_uj);
  nlohmann::json leakage = nlohmann::json::object(), clock = nlohmann::json::object();
  for (const auto& [c, v] : ae.leakage_uj) leakage[c + "_uj"] = v;
  for (const auto& [c, v] : ae.clock_uj) clock[c + "_uj"] = v;
  return {{"area", area},
          {"energy", energy},
          {"energy_parts", {{"leakage", leakage}, {"clock", clock}}},
          {"tech",
           {{"name", ae.tech},
            {"operand_bits", ae.operand_bits},
            {"storage_bits", ae.storage_bits},
            {"clock_mhz", ae.clock_mhz},
            {"corner_ns", ae.corner_ns}}}};
}

namespace {

// {group path, [(stat name, value, unit, description)]} of the two groups.
struct CostStat {
  std::string name;
  double value;
  const char* unit;
  std::string description;
};
std::vector<std::pair<std::string, std::vector<CostStat>>> cost_groups(const AreaEnergy& ae) {
  std::vector<CostStat> area, energy;
  const std::string tech = " (" + ae.tech + ")";
  for (const auto& [c, v] : ae.area_mm2) area.push_back({c + "_mm2", v.value, "mm2", "area of the " + c + tech});
  area.push_back({"total_mm2", ae.total_mm2.value, "mm2", "area of the chip" + tech});
  for (const auto& [c, v] : ae.energy_uj)
    energy.push_back({c + "_uj", v.value, "uJ", "energy of the " + c + " in this run" + tech});
  energy.push_back({"total_uj", ae.total_uj.value, "uJ", "energy of this run" + tech});
  return {{"top.area", area}, {"top.energy", energy}};
}

}  // namespace

void append_stats_groups(nlohmann::json& state, const AreaEnergy& ae) {
  for (const auto& [path, stats] : cost_groups(ae)) {
    nlohmann::json list = nlohmann::json::array();
    for (const CostStat& s : stats)
      list.push_back({{"name", s.name}, {"kind", "formula"}, {"rule", "area_energy"},
                      {"value", s.value}, {"unit", s.unit}, {"description", s.description}});
    state.push_back({{"path", path}, {"role", "cost"}, {"stats", list}});
  }
}

void add_stats_json(nlohmann::json& stats_json, const AreaEnergy& ae) {
  for (const auto& [path, stats] : cost_groups(ae))
    for (const CostStat& s : stats)
      stats_json[path][s.name] = {{"value", s.value}, {"unit", s.unit}, {"description", s.description}};
}

}  // namespace rbsim::tlm
