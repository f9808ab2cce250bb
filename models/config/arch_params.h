// ArchParams: the typed parameter tree of the intersection processor (Fig. 7), one struct
// per module (gem5 style: Module(const ModuleParams&)), loaded from configs/arch/*.yaml.
//
// Parsing is strict: an unknown key, a missing required section, a value of the wrong type
// or out of range throws ArchError "FILE:LINE: problem" (LINE = the YAML mark's line + 1),
// so a typo never silently becomes a default. Keys left out take the defaults below, which
// are the paper's chosen design (configs/arch/baseline.yaml spells them all out).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "datapath/schedule.h"
#include "scene/chip_fit.h"
#include "sim/timing.h"

namespace rbsim::tlm {

using sim::TimingMode;
using sim::TraceOptions;

class ArchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bisecting unit (Figs. 9-12, Tables 1 and 2): the datapath schedule's resources and
// latencies (models/datapath/schedule.h), handed over unchanged. Two of its fields are not
// YAML keys because they follow from elsewhere: clock_mhz is ArchParams::clock_mhz and
// postponed_division is the run's SubdivisionOptions (the arithmetic the chip performs).
struct BisectingUnitParams {
  datapath::DatapathParams datapath;  // default: serial algorithm, one parallel CU (§5)
  // Which of the schedule's two results times a bisection: `cycles` (latencies and
  // pipelining) or `paper` (Table 1 steps, one cycle each).
  datapath::Accounting accounting = datapath::Accounting::cycles;
};

// Box unit (§5): min/max over the Cartesian control points of a subpatch.
struct BoxUnitParams {
  int divide_cycles = 12;      // P = p.xyz / p.w per control point (one divider, pipelined)
  int compare_cycles = 1;      // one min/max comparator step per control point
  bool pipelined = true;       // the divider accepts one point per cycle
};

// Ray-box unit: the slab test with the precomputed reciprocal direction (box.h).
struct RayBoxUnitParams {
  int cycles = 6;  // 3 slabs x (sub, mul) then min/max compare, one result per box
};

// Sorter: orders the up-to-4 hit subpatches by t_near (Fig. 4 sort_subpatches).
struct SorterParams {
  int cycles_per_compare = 1;  // a 4-input sorting network has 5 compare-exchanges
};

// Controller: the Fig. 4 state machine.
struct ControllerParams {
  int state_cycles = 1;  // cycles per state transition (decision, stage counter update)
};

inline constexpr int kMaxPatchCacheEntries = 64;  // arch.host_interface.patch_cache_entries

// Host interface: memory-mapped registers on a host bus (docs/tlm.md has the register map).
struct HostInterfaceParams {
  int bus_bytes = 4;      // bytes per bus beat
  int access_cycles = 2;  // cycles per beat (address + data phase)
  // Root patches kept on chip per register bank (LRU); a start naming an entry copies it
  // into the patch registers, so the host writes no patch words. 0: no cache.
  int patch_cache_entries = 0;
};

// Off-chip memory behind the stacks' swap logic.
struct OffchipMemoryParams {
  std::int64_t size_bytes = 1 << 24;
  int latency_cycles = 20;  // first-beat latency of a burst
  int bytes_per_cycle = 4;  // burst bandwidth
};

// On-chip stack with swapping to off-chip memory (§6: "good caching schemes to allow fast
// swapping of subpatches to and from the chip"). Capacity and blocks count entries; the
// entry size follows from the patch orders and the number format.
// What a pop that finds the chip empty (entries off chip, no low watermark) does: `fill`
// reads the top-most block back first, as a top does (a demand fill); `drop` only moves the
// off-chip pointer, since a pop reads nothing (issue 22 item 4: the Controller pops control
// points it does not read, so with blocks of one each such fill is wasted).
enum class EmptyPop { fill, drop };
// arch.control_point_stack.spill (issue 22 item 4): what becomes of the entries a full
// chip pushes out. store: written off chip and read back (today's chip). recompute
// (path-only spill, the AT&T preorder idea): nothing leaves the chip; the entry's path
// digits are kept and, when it is needed again, its control points are recomputed from
// the root patch by replaying the path's subdivisions on the bisecting units. preorder:
// recompute with no control-point storage at all (every entry is dropped as it is pushed;
// onchip_entries and the watermarks then size nothing).
enum class CpSpill { store, recompute, preorder };

struct StackParams {
  int onchip_entries = 16;
  int block_entries = 4;    // entries moved per spill or fill burst
  int high_watermark = 16;  // a push finding this many entries on chip spills one block
  int low_watermark = 0;    // a pop leaving fewer entries on chip fills one block (0 = on demand)
  std::int64_t offchip_base = 0;  // byte address of the stack's region in off-chip memory
  EmptyPop empty_pop = EmptyPop::fill;
  CpSpill spill = CpSpill::store;  // the control-point stack's only (the path stack stores)
};

// arch.subdivision.structure (issue 22, the paper's §6 question): `stages` is Fig. 4's
// serial subdivision, one subdivision unit per intersection unit (today's chip); `pool`
// gives each intersection unit `pes` subdivision PEs sharing one work queue of hit
// subpatches, an idle PE taking the nearest pending one (pool_order nearest) or the deepest
// (depth_first); `tree` is §3's recursive alternative in hardware: `tree_levels` L levels of
// PEs (4^l at level l) evaluating a ray's subpatch tree level by level, deeper levels
// re-fed through the pool's queue.
enum class SubdivisionStructure { stages, tree, pool };
enum class PoolOrder { nearest, depth_first };
// pool: per_pe gives every PE its own box_units / ray_box_units (1|2|4, quadrant q on unit
// q mod N); shared makes box_units / ray_box_units the pool's count (1..4P), granted to the
// PEs' quadrant lanes by a round-robin arbiter of arbiter_latency cycles per grant.
enum class UnitSharing { per_pe, shared };
inline constexpr int kMaxSharedUnits = 64;  // 4 per PE at subdivision.pes 16

// tree: level l (1-based) has 4^l PEs, the slices of 4^(l-1) subdivision units (one per
// parent node); L levels hold (4^L - 1) / 3 subdivision units.
inline int tree_level_units(int level) { return 1 << (2 * (level - 1)); }
inline int tree_subdivision_units(int levels) { return ((1 << (2 * levels)) - 1) / 3; }

struct SubdivisionUnitParams {
  SubdivisionStructure structure = SubdivisionStructure::stages;
  int pes = 4;                   // pool: subdivision PEs per intersection unit
  PoolOrder pool_order = PoolOrder::nearest;
  // pool: work-queue entries held in the stacks' storage (each a control-point entry
  // with its t_near and depth); at least 4, the children of one subdivision.
  int pool_queue_entries = 64;
  // tree: levels of PEs (4^l PEs at level l = 1..L; the four of one parent are one
  // subdivision unit's slices); the queue of nodes left at level L is pool_queue_entries.
  int tree_levels = 2;
  // Box and ray-box units time-multiplexed over the four quadrants (quadrant q on unit
  // q mod N, in digit order): 4 = one pair per quadrant (Fig. 7), 2 or 1 = shared.
  // pool with unit_sharing shared: the pool's box and ray-box units (1..4P), shared by
  // its PEs through a round-robin arbiter of arbiter_latency cycles per grant.
  int box_units = 4;
  int ray_box_units = 4;
  UnitSharing unit_sharing = UnitSharing::per_pe;
  int arbiter_latency = 1;
  // Where box_units / ray_box_units were set (FILE, LINE; LINE 0: not set), for the
  // cross-check that needs structure, pes and unit_sharing (validate).
  struct KeyAt {
    std::string file;
    int line = 0;
  } box_units_at, ray_box_units_at;
  BisectingUnitParams bisecting_unit;
  BoxUnitParams box_unit;
  RayBoxUnitParams ray_box_unit;
  SorterParams sorter;
};

// How the host deals a job's rays to the intersection units (arch.dispatch, issue 22 §6):
// by_index ("static") sends ray i to unit i mod N; first_idle ("dynamic") keeps one queue
// in the host interface from which a unit that finished its ray takes the next one.
enum class Dispatch { by_index, first_idle };

struct ArchParams {
  std::string name = "baseline";
  double clock_mhz = datapath::kDefaultClockMhz;  // a 1987 2-µm CMOS process
  // The bytes per number of stack entries follow the run's arith.format
  // (EntryNumbers, swap_stack.h); the host registers stay binary64.
  // LT: the quantum keeper's global quantum. LT units share no timed resource, so no cycle
  // count depends on it; a longer quantum syncs less (100 us: 1.2x faster lt frames than 1 us).
  double quantum_ns = 100000.0;
  // Intersection units (controller + stacks + subdivision unit + off-chip memory each)
  // sharing one host interface; the host keeps one ray in flight per unit. 1..16.
  int intersection_units = 1;
  Dispatch dispatch = Dispatch::by_index;
  // Register capacity (paper §5: "k <= 5 and a control point net of 5 by 5 are
  // sufficient"): patches of order <= max_order with <= max_net points per direction. The
  // host splits larger nets by knot insertion (models/scene/chip_fit.h); the register map
  // (docs/tlm.md) and the control point stack's entries are sized from these.
  int max_order = kDefaultMaxOrder;
  int max_net = kDefaultMaxNet;
  // Technology file of the area and energy model (area_energy.h): a built-in name
  // (configs/tech/NAME.yaml) or a YAML file.
  std::string tech = "cmos40";
  HostInterfaceParams host_interface;
  ControllerParams controller;
  SubdivisionUnitParams subdivision;
  StackParams control_point_stack;
  StackParams path_stack{64, 16, 64, 0, 1 << 23};
  OffchipMemoryParams offchip_memory;
  TraceOptions trace;  // not architecture: set by the caller, not by YAML

  double clock_period_ns() const { return 1000.0 / clock_mhz; }
};

// configs/arch/*.yaml as they were at build time, compiled in so that a run finds its
// architecture from any working directory: {name (file stem), YAML text}, sorted by name.
const std::vector<std::pair<std::string, std::string>>& builtin_arch_configs();
// The text of the built-in architecture NAME, or nullptr.
const std::string* builtin_arch_text(const std::string& name);

// Loads and validates FILE (throws ArchError "FILE:LINE: problem").
ArchParams load_arch_params(const std::string& file);
// The files the architecture SPEC is read from: none for a built-in name (its chain is
// in the build), else SPEC itself and each `base:` of its chain that is a file, in order.
// A run's inputs (chip/run_setup.h). Throws ArchError for a file it cannot read; stops at
// a base cycle (parse_arch_params reports it).
std::vector<std::string> arch_files(const std::string& spec);
// Same from YAML text; `source_name` stands for FILE in messages.
// A top-level `base: NAME` starts from another architecture (a built-in name, or a YAML file
// relative to this one's folder), itself read the same way; this file's keys then
// override the base's key by key. An unknown base, one that cannot be read or a chain of
// bases that comes back to a file it passed is an ArchError at the `base:` line.
// `cross_checks` false skips validate() (the overrides of resolve_arch, checked once all
// are applied: `--set arch.max_order=9 --set arch.max_net=9` passes through 9 > 5).
ArchParams parse_arch_params(const std::string& yaml_text, const std::string& source_name,
                             bool cross_checks = true);
// Cross-field checks (watermarks within capacity, stack regions inside memory and apart).
// Throws ArchError "source_name: problem" (no line: the problem spans several keys).
void validate(const ArchParams& params, const std::string& source_name);

// The fully resolved configuration, written next to the statistics of every run.
nlohmann::json to_json(const ArchParams& params);
// The same as YAML that parse_arch_params reads back to the same params (config.resolved.yaml
// comments it as the resolved architecture).
std::string arch_yaml(const ArchParams& params);

// One key of the architecture, from the key table that the parser, to_json and the
// listings share (arch_params.cpp): each key is declared once.
struct ArchKey {
  std::string key;            // dotted path, e.g. "subdivision.bisecting_unit.mul_latency"
  std::string type;           // int, real, bool, choice, text
  std::string default_value;  // ArchParams{} (the baseline: configs/arch/baseline.yaml)
  std::string domain;         // "1..1000", "serial|parallel", "true|false", "text"
  std::string unit;           // cycle, byte, entry, MHz, ns, byte/cycle or empty
  std::string meaning;
};
std::vector<ArchKey> arch_keys();
// arch_keys() as docs/usage/arch.md's Markdown table (`rbsim rays --list-arch-keys`).
std::string arch_keys_markdown();

}  // namespace rbsim::tlm
