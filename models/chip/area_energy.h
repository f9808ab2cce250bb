// Area and energy of an architecture (docs/area_energy.md): a model for ranking designs,
// validated against published figures to within the tech file's band per component. Area sums what the modules declare they instantiate
// (each unit's static resources(), sim/resources.h: the functional units and registers of
// the bisecting units' CUs, the box and ray-box units, the sorter; the stacks' entry sizes;
// the host interface's register bank) times the units ArchParams has of each; energy counts the operations a run performed
// (the units' kernel counts in the stats) and its register, stack and off-chip traffic.
// The per-component numbers come from a technology file (configs/tech/*.yaml, arch.tech) at
// the slowest clock corner that meets arch.clock_mhz: floating-point units built from the
// cell table's multiplier, adders, shifters and logic, fixed point as its multiplier and
// adders, SRAM by a CACTI fit, leakage over the run's elapsed cycles, a clock-tree share.
//
// The model is data (CostModel: areas and pJ per counted event), so the --jobs merger can
// evaluate it again on the merged statistics: area_energy = evaluate(cost_model(...), counts).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "golden/intersect.h"
#include "golden/number.h"
#include "config/arch_params.h"
#include "config/tech_params.h"

namespace rbsim::tlm {



// Units per subdivision unit and patch-cache entries: what arch.subdivision.box_units,
// ray_box_units and arch.host_interface.patch_cache_entries instantiate.
int box_units_per_subdivision(const ArchParams& arch);
// Subdivision units per intersection unit: 1 (stages), arch.subdivision.pes (pool) or
// tree_subdivision_units(tree_levels) (tree).
int subdivision_units_per_intersection_unit(const ArchParams& arch);
int ray_box_units_per_subdivision(const ArchParams& arch);
// Box and ray-box units per intersection unit: per subdivision unit x subdivision units,
// or a pool sharing its units (arch.subdivision.unit_sharing shared) box_units /
// ray_box_units themselves.
int box_units_per_intersection_unit(const ArchParams& arch);
int ray_box_units_per_intersection_unit(const ArchParams& arch);
bool shares_box_units(const ArchParams& arch);
int patch_cache_entries(const ArchParams& arch);

// Operand and storage width of a number format: the significand for floating point (fp64
// 53, fp32 24), int_bits + frac_bits for fixed; storage adds exponent and sign (64, 32,
// int_bits + frac_bits + 1).
int operand_bits(const ArithFormat& format);
int storage_bits(const ArithFormat& format);

// What a run fixes of the hardware's sizes: the number format, whether factors are stored
// (postponed division), and the path stack's entry (path_length, max_depth).
// A RunShape{} is the paper's Fig. 6 design: postponed division (factors stored), unlike
// the run's default intersect.postpone_division = false; run_shape() takes the run's.
struct RunShape {
  ArithFormat format;
  bool postponed_division = true;
  int path_length = kDefaultPathLength;
  int max_depth = kDefaultMaxDepth;
};
RunShape run_shape(const IntersectParams& params);

// The events energy is counted from, summed over every intersection unit.
struct OpCounts {
  std::int64_t multiplies = 0, adds = 0, divides = 0;  // bisecting units' kernels
  std::int64_t bisect_points = 0;   // new + copied control points written to register fields
  std::int64_t box_points = 0;      // control points through the box units
  std::int64_t box_divisions = 0;   // coordinate divisions of the box units (P = p.xyz / p.w)
  std::int64_t ray_box_tests = 0;   // slab tests
  std::int64_t sorts = 0;           // sorter operations (5 compare-exchanges each)
  std::int64_t cp_accesses = 0;     // control-point stack pushes, pops and tops on chip
  std::int64_t path_accesses = 0;   // path stack pushes, pops and tops on chip
  std::int64_t host_bytes = 0;      // host-interface register bytes read and written
  std::int64_t offchip_bytes = 0;   // off-chip memory bytes read and written
  std::int64_t elapsed_cycles = 0;  // simulated cycles (leakage)
};
// The counts from a stats state (sim::stats::Registry::state, or a merge of them) and the
// cycles it was simulated for.
OpCounts op_counts_of_state(const nlohmann::json& state, std::uint64_t elapsed_cycles);
// The name of each OpCounts field (the CostModel's terms refer to counts by name).
const std::vector<std::pair<const char*, std::int64_t OpCounts::*>>& op_count_fields();

// One functional unit or SRAM as the cost model prices it: area, dynamic energy per
// operation (SRAM: per access of a row), leakage power.
struct UnitCost {
  double um2 = 0, pj = 0, uw = 0;
};
// The arithmetic units of a number format at the corner arch clock `clock_mhz` picks
// (docs/area_energy.md "Functional units"): what the validation table compares.
struct OperatorCosts {
  double corner_ns = 0;
  UnitCost mul, add, div, cmp;
};
OperatorCosts operator_costs(const TechParams& tech, double clock_mhz, const ArithFormat& format);
// An SRAM of `bits` bits accessed `width_bits` at a time through `ports` read-write ports.
UnitCost sram_cost(const TechParams& tech, double bits, double width_bits, int ports = 1);

struct CostModel {
  std::string tech;       // TechParams::name
  std::string tech_source;
  int operand_bits = 0, storage_bits = 0;
  double clock_mhz = 0, corner_ns = 0;  // arch.clock_mhz and the tech corner it picked
  struct AreaItem {
    std::string component;  // report.json area.<component>_mm2
    double um2 = 0;
    std::string what;       // how it was counted
    double band = 1;        // x/÷ factor of the interval (tech file band.area)
  };
  struct EnergyTerm {
    std::string component;  // report.json energy.<component>_uj
    std::string count;      // an op_count_fields() name
    double pj_each = 0;
    std::string kind;       // "dynamic", "clock" (tree share) or "leakage"
  };
  std::vector<AreaItem> area;         // component order of the reports
  std::vector<EnergyTerm> energy;     // terms in component order (several per component)
  std::vector<std::pair<std::string, double>> energy_band;  // x/÷ factor per component
};
CostModel cost_model(const ArchParams& arch, const TechParams& tech, const RunShape& shape);

// A value and its interval from the tech file's band: [value / f, value * f].
struct Interval {
  double value = 0, low = 0, high = 0;
};
struct AreaEnergy {
  std::string tech;
  int operand_bits = 0, storage_bits = 0;
  double clock_mhz = 0, corner_ns = 0;
  std::vector<std::pair<std::string, Interval>> area_mm2;    // per component
  Interval total_mm2;  // sums of the components' values, lows and highs (worst case)
  std::vector<std::pair<std::string, Interval>> energy_uj;   // per component
  Interval total_uj;
  // The parts of energy_uj that are leakage and clock-tree energy, per component.
  std::vector<std::pair<std::string, double>> leakage_uj, clock_uj;
};
AreaEnergy evaluate(const CostModel& model, const OpCounts& counts);
// The whole model: a pure function of the architecture, the technology, the run's shape
// and its counted operations.
AreaEnergy area_energy(const ArchParams& arch, const TechParams& tech, const RunShape& shape,
                       const OpCounts& counts);

nlohmann::json to_json(const CostModel& model);
CostModel cost_model_from_json(const nlohmann::json& j);
// report.json: {"area": {"<c>_mm2", "<c>_mm2_low", "<c>_mm2_high", .., "total_mm2",
// "total_mm2_low", "total_mm2_high"}, "energy": {the same with _uj}, "energy_parts":
// {"leakage": {"<c>_uj"}, "clock": {"<c>_uj"}}, "tech": {"name", "operand_bits",
// "storage_bits", "clock_mhz", "corner_ns"}}.
nlohmann::json to_json(const AreaEnergy& ae);
// The two stats groups top.area and top.energy appended to a stats state (for
// text_of_state: stats.txt lines top.area.<c>_mm2, top.energy.<c>_uj).
void append_stats_groups(nlohmann::json& state, const AreaEnergy& ae);
// The same two groups in Registry::to_json's shape (stats.json of rbsim rays --stats).
void add_stats_json(nlohmann::json& stats_json, const AreaEnergy& ae);

}  // namespace rbsim::tlm
