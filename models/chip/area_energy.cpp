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

double ratio(int bits, int reference) { return static_cast<double>(bits) / reference; }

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

double units_um2(const Units& u, const TechParams& t, int op_bits, int store_bits) {
  const double w = ratio(op_bits, t.reference_bits);
  const auto& a = t.area_um2;
  return u.multipliers * a.multiplier * w * w + u.dividers * a.divider * w * w +
         u.adders * a.adder * w + u.comparators * a.comparator * w +
         (u.register_numbers * store_bits + u.register_bits) * a.register_bit;
}

}  // namespace


int box_units_per_subdivision(const ArchParams& arch) { return arch.subdivision.box_units; }
int ray_box_units_per_subdivision(const ArchParams& arch) {
  return arch.subdivision.ray_box_units;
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
      {"host_bytes", &OpCounts::host_bytes},       {"offchip_bytes", &OpCounts::offchip_bytes}};
  return f;
}

OpCounts op_counts_of_state(const nlohmann::json& state) {
  OpCounts c;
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
  const double w = ratio(ob, tech.reference_bits);
  const auto& e = tech.energy_pj;
  const double mul_pj = e.multiply * w * w, div_pj = e.divide * w * w;
  const double add_pj = e.add * w, cmp_pj = e.compare * w;
  const double reg_number_pj = e.register_bit * sb;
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
  // a max_order x max_order patch of max_net x max_net points).
  RationalPatch largest;
  largest.order_u = largest.order_v = arch.max_order;
  largest.count_u = largest.count_v = arch.max_net;
  const double cp_bits = 8.0 * static_cast<double>(cp_entry_bytes(largest, shape.postponed_division, shape.format));
  const double path_bits =
      8.0 * static_cast<double>(path_entry_bytes(shape.path_length, shape.max_depth, shape.format));
  const double patch_bits = HostInterface::patch_bits(arch.max_order, arch.max_net);
  const double host_bits = HostInterface::bank_bits(arch.max_order, arch.max_net);

  const double per_sub_box = box_units_per_subdivision(arch);
  const double per_sub_ray_box = ray_box_units_per_subdivision(arch);
  const auto& a = tech.area_um2;
  m.area = {
      {"bisecting_units", n * kBisectingUnits * units_um2(bisect, tech, ob, sb),
       std::to_string(kBisectingUnits) + " per intersection unit: " + describe(bisect, true)},
      {"box_units", n * per_sub_box * units_um2(box, tech, ob, sb),
       std::to_string(static_cast<int>(per_sub_box)) + " per intersection unit: " + describe(box, false)},
      {"ray_box_units", n * per_sub_ray_box * units_um2(ray_box, tech, ob, sb),
       std::to_string(static_cast<int>(per_sub_ray_box)) + " per intersection unit: " + describe(ray_box, false)},
      {"sorters", n * units_um2(sorter, tech, ob, sb),
       "1 per intersection unit: " + std::to_string(static_cast<int>(sorter.comparators)) + " cmp, " +
           std::to_string(static_cast<int>(sorter.register_numbers)) + " keys"},
      {"cp_stack", n * arch.control_point_stack.onchip_entries * cp_bits * a.sram_bit,
       std::to_string(arch.control_point_stack.onchip_entries) + " on-chip entries of " +
           std::to_string(static_cast<long>(cp_bits)) + " bits"},
      {"path_stack", n * arch.path_stack.onchip_entries * path_bits * a.sram_bit,
       std::to_string(arch.path_stack.onchip_entries) + " on-chip entries of " +
           std::to_string(static_cast<long>(path_bits)) + " bits"},
      {"host_registers", n * host_bits * a.register_bit,
       std::to_string(static_cast<long>(host_bits)) + " register bits per intersection unit"},
      // One cache per register bank (host_interface.h), so per intersection unit.
      {"patch_cache", n * patch_cache_entries(arch) * patch_bits * a.sram_bit,
       std::to_string(patch_cache_entries(arch)) + " entries of " +
           std::to_string(static_cast<long>(patch_bits)) + " bits per intersection unit"},
  };
  m.energy = {
      {"bisecting_units", "multiplies", mul_pj},
      {"bisecting_units", "adds", add_pj},
      {"bisecting_units", "divides", div_pj},
      {"bisecting_units", "bisect_points", (4 + factor) * reg_number_pj},
      {"box_units", "box_divisions", div_pj},
      // Per point: the min/max comparators and the point read (4 numbers).
      {"box_units", "box_points", box.comparators * cmp_pj + 4 * reg_number_pj},
      // Per test: every operator once and the box read (6 numbers).
      {"ray_box_units", "ray_box_tests",
       ray_box.adders * add_pj + ray_box.multipliers * mul_pj + ray_box.comparators * cmp_pj +
           6 * reg_number_pj},
      {"sorters", "sorts", sorter.comparators * cmp_pj},
      {"cp_stack", "cp_accesses", cp_bits * e.sram_bit},
      {"path_stack", "path_accesses", path_bits * e.sram_bit},
      {"host_registers", "host_bytes", 8 * e.register_bit},
      {"offchip", "offchip_bytes", e.offchip_byte},
  };
  return m;
}

AreaEnergy evaluate(const CostModel& m, const OpCounts& counts) {
  AreaEnergy r;
  r.tech = m.tech;
  r.operand_bits = m.operand_bits;
  r.storage_bits = m.storage_bits;
  for (const CostModel::AreaItem& item : m.area) {
    r.area_mm2.emplace_back(item.component, item.um2 / kUm2PerMm2);
    r.total_mm2 += r.area_mm2.back().second;
  }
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
    if (r.energy_uj.empty() || r.energy_uj.back().first != term.component)
      r.energy_uj.emplace_back(term.component, 0.0);
    r.energy_uj.back().second += uj;
  }
  for (const auto& [name, uj] : r.energy_uj) r.total_uj += uj;
  return r;
}

AreaEnergy area_energy(const ArchParams& arch, const TechParams& tech, const RunShape& shape,
                       const OpCounts& counts) {
  return evaluate(cost_model(arch, tech, shape), counts);
}

nlohmann::json to_json(const CostModel& m) {
  nlohmann::json area = nlohmann::json::array(), energy = nlohmann::json::array();
  for (const auto& a : m.area) area.push_back({a.component, a.um2, a.what});
  for (const auto& e : m.energy) energy.push_back({e.component, e.count, e.pj_each});
  return {{"tech", m.tech},
          {"tech_source", m.tech_source},
          {"operand_bits", m.operand_bits},
          {"storage_bits", m.storage_bits},
          {"area", area},
          {"energy", energy}};
}

CostModel cost_model_from_json(const nlohmann::json& j) {
  CostModel m;
  m.tech = j.at("tech").get<std::string>();
  m.tech_source = j.at("tech_source").get<std::string>();
  m.operand_bits = j.at("operand_bits").get<int>();
  m.storage_bits = j.at("storage_bits").get<int>();
  for (const nlohmann::json& a : j.at("area"))
    m.area.push_back({a.at(0).get<std::string>(), a.at(1).get<double>(), a.at(2).get<std::string>()});
  for (const nlohmann::json& e : j.at("energy"))
    m.energy.push_back({e.at(0).get<std::string>(), e.at(1).get<std::string>(), e.at(2).get<double>()});
  return m;
}

nlohmann::json to_json(const AreaEnergy& ae) {
  nlohmann::json area = nlohmann::json::object(), energy = nlohmann::json::object();
  for (const auto& [c, v] : ae.area_mm2) area[c + "_mm2"] = v;
  area["total_mm2"] = ae.total_mm2;
  for (const auto& [c, v] : ae.energy_uj) energy[c + "_uj"] = v;
  energy["total_uj"] = ae.total_uj;
  return {{"area", area},
          {"energy", energy},
          {"tech",
           {{"name", ae.tech}, {"operand_bits", ae.operand_bits}, {"storage_bits", ae.storage_bits}}}};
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
  const std::string tech = " (" + ae.tech + ", relative model)";
  for (const auto& [c, v] : ae.area_mm2) area.push_back({c + "_mm2", v, "mm2", "area of the " + c + tech});
  area.push_back({"total_mm2", ae.total_mm2, "mm2", "area of the chip" + tech});
  for (const auto& [c, v] : ae.energy_uj)
    energy.push_back({c + "_uj", v, "uJ", "energy of the " + c + " in this run" + tech});
  energy.push_back({"total_uj", ae.total_uj, "uJ", "energy of this run" + tech});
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
