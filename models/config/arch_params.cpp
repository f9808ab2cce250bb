#include "config/arch_params.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "golden/patch.h"
#include "scene/input_error.h"
#include "scene/settings.h"
#include "scene/yaml_input.h"
#include "config/kept_results.h"
#include "config/tech_params.h"

namespace rbsim::tlm {

namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// The key table: every ArchParams key declared once, as the settings registry declares the
// run keys (dotted path, type, range or choices, unit, meaning, field). The YAML reader,
// to_json, arch_yaml, `--list-arch-keys`, `rbsim run --list-keys` and docs/usage/arch.md's table
// all come from it. Parsing is pbrt's: a key nobody reads is an error naming file and line.
// ---------------------------------------------------------------------------------------

[[noreturn]] void fail_at(const std::string& file, const YAML::Node& at,
                          const std::string& problem) {
  fail_at_as<ArchError>(file, at, problem);
}

template <class T>
using Field = std::function<T&(ArchParams&)>;

struct KeyDecl {
  ArchKey info;  // the default is filled in from ArchParams{} by the table
  // Reads the scalar node `v` into the field (strict: throws ArchError "FILE:LINE: ...").
  std::function<void(ArchParams&, const YAML::Node& v, const std::string& file)> read;
  std::function<nlohmann::json(const ArchParams&)> value;  // the field as JSON
};

template <class T>
std::string number_text(T v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

template <class T>
std::function<nlohmann::json(const ArchParams&)> json_of(Field<T> field) {
  return [field](const ArchParams& p) { return nlohmann::json(field(const_cast<ArchParams&>(p))); };
}

template <class T>
KeyDecl number_key(std::string key, T lo, T hi, const char* unit, const char* meaning,
                   Field<T> field) {
  KeyDecl d;
  d.info = {key, std::is_floating_point_v<T> ? "real" : "int", "",
            number_text(lo) + ".." + number_text(hi), unit, meaning};
  d.read = [key, lo, hi, field](ArchParams& p, const YAML::Node& v, const std::string& file) {
    if (!v.IsScalar()) fail_at(file, v, key + ": expected a number");
    T value{};
    try {
      value = v.as<T>();
    } catch (const YAML::Exception&) {
      fail_at(file, v, key + ": '" + v.Scalar() + "' is not a valid number");
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) fail_at(file, v, key + ": must be finite");
    }
    if (value < lo || value > hi)
      fail_at(file, v, key + ": " + number_text(value) + " out of range [" + number_text(lo) +
                           ", " + number_text(hi) + "]");
    field(p) = value;
  };
  d.value = json_of(field);
  return d;
}

// A box or ray-box unit count: a number in [1, kMaxSharedUnits] here, where it was set kept
// for validate(), which checks it against the structure (1|2|4 per subdivision unit, or
// 1..4P shared by a pool) with this FILE:LINE.
KeyDecl unit_count_key(std::string key, const char* meaning, Field<int> field,
                       std::function<SubdivisionUnitParams::KeyAt&(ArchParams&)> at) {
  KeyDecl d = number_key<int>(key, 1, kMaxSharedUnits, "", meaning, field);
  d.info.domain = "1|2|4; pool shared: 1..4P";
  d.read = [read = d.read, at](ArchParams& p, const YAML::Node& v, const std::string& file) {
    read(p, v, file);
    at(p) = {file, yaml_line(v)};
  };
  return d;
}

KeyDecl bool_key(std::string key, const char* meaning, Field<bool> field) {
  KeyDecl d;
  d.info = {key, "bool", "", "true|false", "", meaning};
  d.read = [key, field](ArchParams& p, const YAML::Node& v, const std::string& file) {
    try {
      field(p) = v.as<bool>();
    } catch (const YAML::Exception&) {
      fail_at(file, v, key + ": '" + v.Scalar() + "' is not true or false");
    }
  };
  d.value = json_of(field);
  return d;
}

KeyDecl text_key(std::string key, const char* meaning, Field<std::string> field) {
  KeyDecl d;
  d.info = {key, "text", "", "text", "", meaning};
  d.read = [key, field](ArchParams& p, const YAML::Node& v, const std::string& file) {
    if (!v.IsScalar()) fail_at(file, v, key + ": expected a string");
    field(p) = v.Scalar();
  };
  d.value = json_of(field);
  return d;
}

// An enumeration: the YAML text and the JSON value are the choice's name.
template <class E>
KeyDecl choice_key(std::string key, std::vector<std::pair<const char*, E>> choices,
                   const char* meaning, Field<E> field) {
  KeyDecl d;
  std::string names;
  for (const auto& c : choices) names += (names.empty() ? "" : "|") + std::string(c.first);
  d.info = {key, "choice", "", names, "", meaning};
  d.read = [key, choices, names, field](ArchParams& p, const YAML::Node& v,
                                        const std::string& file) {
    for (const auto& [name, value] : choices) {
      if (v.IsScalar() && v.Scalar() == name) {
        field(p) = value;
        return;
      }
    }
    fail_at(file, v, key + ": '" + (v.IsScalar() ? v.Scalar() : std::string("?")) +
                         "' is not one of " + names);
  };
  d.value = [choices, field](const ArchParams& p) {
    const E e = field(const_cast<ArchParams&>(p));
    for (const auto& [name, value] : choices)
      if (value == e) return nlohmann::json(name);
    throw std::logic_error("arch key without a name for its value");
  };
  return d;
}

using I64 = std::int64_t;
constexpr int kIntMax = std::numeric_limits<int>::max();

// The keys of one stack (both stacks are StackParams).
void add_stack_keys(std::vector<KeyDecl>& t, const std::string& stack, const char* what,
                    StackParams& (*of)(ArchParams&)) {
  const std::string k = stack + ".";
  t.push_back(number_key<int>(k + "onchip_entries", 1, 1 << 20, "entry", what,
                              [of](ArchParams& p) -> int& { return of(p).onchip_entries; }));
  t.push_back(number_key<int>(k + "block_entries", 1, 1 << 20, "entry",
                              "entries moved per spill or fill burst",
                              [of](ArchParams& p) -> int& { return of(p).block_entries; }));
  t.push_back(number_key<int>(k + "high_watermark", 1, 1 << 20, "entry",
                              "a push finding this many entries on chip spills",
                              [of](ArchParams& p) -> int& { return of(p).high_watermark; }));
  t.push_back(number_key<int>(k + "low_watermark", 0, 1 << 20, "entry",
                              "a pop leaving fewer on chip prefetches a block (0 = fill on demand)",
                              [of](ArchParams& p) -> int& { return of(p).low_watermark; }));
  t.push_back(number_key<I64>(k + "offchip_base", 0, I64{1} << 40, "byte",
                              "byte address of the stack's off-chip region",
                              [of](ArchParams& p) -> I64& { return of(p).offchip_base; }));
  t.push_back(choice_key<EmptyPop>(
      k + "empty_pop", {{"fill", EmptyPop::fill}, {"drop", EmptyPop::drop}},
      "a pop on an empty chip: fill (read the top block back first) or drop (no traffic)",
      [of](ArchParams& p) -> EmptyPop& { return of(p).empty_pop; }));
}

std::vector<KeyDecl> make_table() {
  using namespace datapath;
  std::vector<KeyDecl> t;
  t.push_back(text_key("name", "design name (reports and stats)",
                       [](ArchParams& p) -> std::string& { return p.name; }));
  t.push_back(number_key<double>("clock_mhz", 0.001, 100000.0, "MHz",
                                 "chip clock: cycles to seconds (a 1987 2-um CMOS process)",
                                 [](ArchParams& p) -> double& { return p.clock_mhz; }));
  t.push_back(number_key<double>(
      "quantum_ns", 0.0, 1e12, "ns",
      "LT: the quantum keeper's global quantum (no cycle count depends on it)",
      [](ArchParams& p) -> double& { return p.quantum_ns; }));
  t.push_back(number_key<int>(
      "intersection_units", 1, 16, "",
      "intersection units (controller, stacks, subdivision unit) sharing one host interface",
      [](ArchParams& p) -> int& { return p.intersection_units; }));
  t.push_back(choice_key<Dispatch>(
      "dispatch", {{"static", Dispatch::by_index}, {"dynamic", Dispatch::first_idle}},
      "rays to intersection units: static (ray i on unit i mod N) or dynamic (the next ray "
      "to the first idle unit, one queue in the host interface)",
      [](ArchParams& p) -> Dispatch& { return p.dispatch; }));
  t.push_back(number_key<int>(
      "max_order", 2, 16, "",
      "register capacity: largest patch order k, l (the host refuses higher orders)",
      [](ArchParams& p) -> int& { return p.max_order; }));
  t.push_back(number_key<int>(
      "max_net", 2, 16, "point",
      "register capacity: control points per direction (the host splits larger nets)",
      [](ArchParams& p) -> int& { return p.max_net; }));
  // The technology file is read here, so a bad one is refused with the architecture: its
  // own errors name its lines, a file that cannot be read names this key's line.
  KeyDecl tech = text_key("tech", "technology file of the area and energy model: built-in name or YAML file",
                          [](ArchParams& p) -> std::string& { return p.tech; });
  tech.read = [](ArchParams& p, const YAML::Node& v, const std::string& file) {
    if (!v.IsScalar()) fail_at(file, v, "tech: expected a string");
    // A relative tech file in an arch file is relative to that file's folder, as `base:`
    // is (a --set value, whose `file` is no file on disk, stays relative to the cwd).
    std::string spec = v.Scalar();
    std::error_code ec;
    if (is_file_spec(spec) && fs::path(spec).is_relative() && fs::is_regular_file(file, ec)) {
      spec = (fs::path(file).parent_path() / spec).lexically_normal().string();
    }
    try {
      load_tech(spec);
    } catch (const TechError&) {
      throw;  // the tech file's own FILE:LINE
    } catch (const ArchError& e) {
      fail_at(file, v, std::string("tech: ") + e.what());
    }
    p.tech = spec;
  };
  t.push_back(std::move(tech));
  t.push_back(number_key<int>("host_interface.bus_bytes", 1, 64, "byte",
                              "host bus width per beat",
                              [](ArchParams& p) -> int& { return p.host_interface.bus_bytes; }));
  t.push_back(number_key<int>("host_interface.access_cycles", 1, 1000, "cycle",
                              "cycles per bus beat (address + data phase)",
                              [](ArchParams& p) -> int& { return p.host_interface.access_cycles; }));
  t.push_back(number_key<int>(
      "host_interface.patch_cache_entries", 0, kMaxPatchCacheEntries, "entry",
      "root patches kept on chip per unit (LRU); a cached patch's load writes no bus beats",
      [](ArchParams& p) -> int& { return p.host_interface.patch_cache_entries; }));
  t.push_back(number_key<int>("controller.state_cycles", 0, 1000, "cycle",
                              "cycles per Fig. 4 state transition (one per unit request)",
                              [](ArchParams& p) -> int& { return p.controller.state_cycles; }));
  t.push_back(choice_key<SubdivisionStructure>(
      "subdivision.structure",
      {{"stages", SubdivisionStructure::stages},
       {"tree", SubdivisionStructure::tree},
       {"pool", SubdivisionStructure::pool}},
      "subdivision in stages (Fig. 4, one subdivision unit per intersection unit), a tree of "
      "PEs evaluating the subpatch tree level by level (paper §3) or a pool of subdivision PEs "
      "sharing one queue of hit subpatches (issue 22, paper §6)",
      [](ArchParams& p) -> SubdivisionStructure& { return p.subdivision.structure; }));
  t.push_back(number_key<int>(
      "subdivision.pes", 1, 16, "", "pool: subdivision PEs per intersection unit (stages ignores it)",
      [](ArchParams& p) -> int& { return p.subdivision.pes; }));
  t.push_back(choice_key<PoolOrder>(
      "subdivision.pool_order", {{"nearest", PoolOrder::nearest}, {"depth_first", PoolOrder::depth_first}},
      "pool: an idle PE takes the nearest pending subpatch or the deepest (ties nearest)",
      [](ArchParams& p) -> PoolOrder& { return p.subdivision.pool_order; }));
  t.push_back(number_key<int>(
      "subdivision.pool_queue_entries", 4, 1 << 20, "entry",
      "pool, tree: work-queue entries in the stacks' storage (at least one subdivision's 4 children)",
      [](ArchParams& p) -> int& { return p.subdivision.pool_queue_entries; }));
  t.push_back(number_key<int>(
      "subdivision.tree_levels", 1, 4, "level",
      "tree: levels of PEs, 4^l at level l (stages and pool ignore it)",
      [](ArchParams& p) -> int& { return p.subdivision.tree_levels; }));
  t.push_back(unit_count_key(
      "subdivision.box_units",
      "box units: per subdivision unit 1, 2 or 4 (quadrant q on unit q mod N; 4 = Fig. 7); pool with "
      "unit_sharing shared: the pool's, 1..4P, granted to its PEs by a round-robin arbiter",
      [](ArchParams& p) -> int& { return p.subdivision.box_units; },
      [](ArchParams& p) -> SubdivisionUnitParams::KeyAt& { return p.subdivision.box_units_at; }));
  t.push_back(unit_count_key(
      "subdivision.ray_box_units",
      "ray-box units: per subdivision unit 1, 2 or 4 (quadrant q on unit q mod N; 4 = Fig. 7); pool "
      "with unit_sharing shared: the pool's, 1..4P, granted to its PEs by a round-robin arbiter",
      [](ArchParams& p) -> int& { return p.subdivision.ray_box_units; },
      [](ArchParams& p) -> SubdivisionUnitParams::KeyAt& { return p.subdivision.ray_box_units_at; }));
  t.push_back(choice_key<UnitSharing>(
      "subdivision.unit_sharing", {{"per_pe", UnitSharing::per_pe}, {"shared", UnitSharing::shared}},
      "pool: every PE its own box and ray-box units (per_pe) or the pool's box_units / "
      "ray_box_units shared through a round-robin arbiter (stages and tree ignore it)",
      [](ArchParams& p) -> UnitSharing& { return p.subdivision.unit_sharing; }));
  t.push_back(number_key<int>(
      "subdivision.arbiter_latency", 0, 1000, "cycle",
      "pool, unit_sharing shared: cycles per grant of a shared box or ray-box unit (the unit is "
      "held meanwhile)",
      [](ArchParams& p) -> int& { return p.subdivision.arbiter_latency; }));
  const std::string bu = "subdivision.bisecting_unit.";
  auto dp = [](ArchParams& p) -> DatapathParams& { return p.subdivision.bisecting_unit.datapath; };
  t.push_back(choice_key<BisectionAlgorithm>(
      bu + "algorithm", {{"serial", BisectionAlgorithm::serial}, {"parallel", BisectionAlgorithm::parallel}},
      "Table 1 row: serial (one CU, Fig. 10) or parallel (k CUs, Fig. 9) subdivision",
      [dp](ArchParams& p) -> BisectionAlgorithm& { return dp(p).algorithm; }));
  t.push_back(choice_key<UnitKind>(
      bu + "unit", {{"serial", UnitKind::serial}, {"parallel", UnitKind::parallel}, {"classic", UnitKind::classic}},
      "computational unit: serial (2 mul, 2 add, Fig. 12), parallel (6 mul, 2 add, Fig. 11) "
      "or classic (Oslo with a divider, Table 2)",
      [dp](ArchParams& p) -> UnitKind& { return dp(p).unit; }));
  t.push_back(number_key<int>(bu + "cus", 0, kMaxOrder, "",
                              "computational units; 0 = 1 (serial) or k (parallel)",
                              [dp](ArchParams& p) -> int& { return dp(p).cus; }));
  t.push_back(number_key<int>(bu + "lanes", 1, datapath::kMaxLanes, "", "coordinate lanes computed side by side",
                              [dp](ArchParams& p) -> int& { return dp(p).lanes; }));
  t.push_back(number_key<int>(bu + "mul_latency", 1, 1000, "cycle", "multiplier latency",
                              [dp](ArchParams& p) -> int& { return dp(p).mul_latency; }));
  t.push_back(number_key<int>(bu + "add_latency", 1, 1000, "cycle", "adder latency",
                              [dp](ArchParams& p) -> int& { return dp(p).add_latency; }));
  t.push_back(number_key<int>(bu + "div_latency", 1, 1000, "cycle",
                              "divider latency (classic unit)",
                              [dp](ArchParams& p) -> int& { return dp(p).div_latency; }));
  t.push_back(number_key<int>(bu + "cmp_latency", 1, 1000, "cycle", "comparator latency",
                              [dp](ArchParams& p) -> int& { return dp(p).cmp_latency; }));
  t.push_back(bool_key(bu + "pipelined", "operators accept a new operation every cycle",
                       [dp](ArchParams& p) -> bool& { return dp(p).pipelined; }));
  t.push_back(bool_key(bu + "precomputed_knots",
                       "midpoint bisection's knot factors come from a table",
                       [dp](ArchParams& p) -> bool& { return dp(p).precomputed_knots; }));
  t.push_back(choice_key<LoadPath>(
      bu + "load_path", {{"through_cu", LoadPath::through_cu}, {"direct", LoadPath::direct}},
      "round-0 loads: through_cu (the paper's accounting) or direct",
      [dp](ArchParams& p) -> LoadPath& { return dp(p).load_path; }));
  t.push_back(number_key<int>(bu + "move_cycles", 0, 1000, "cycle",
                              "cycles per copied control point (register move)",
                              [dp](ArchParams& p) -> int& { return dp(p).move_cycles; }));
  t.push_back(choice_key<Accounting>(
      bu + "accounting", {{"cycles", Accounting::cycles}, {"paper", Accounting::paper}},
      "times a bisection by the cycle schedule (cycles) or Table 1 steps (paper)",
      [](ArchParams& p) -> Accounting& { return p.subdivision.bisecting_unit.accounting; }));
  t.push_back(number_key<int>("subdivision.box_unit.divide_cycles", 1, 1000, "cycle",
                              "divider latency for P = p.xyz / p.w",
                              [](ArchParams& p) -> int& { return p.subdivision.box_unit.divide_cycles; }));
  t.push_back(number_key<int>("subdivision.box_unit.compare_cycles", 0, 1000, "cycle",
                              "min/max comparator cycles per control point",
                              [](ArchParams& p) -> int& { return p.subdivision.box_unit.compare_cycles; }));
  t.push_back(bool_key("subdivision.box_unit.pipelined", "the divider accepts one point per cycle",
                       [](ArchParams& p) -> bool& { return p.subdivision.box_unit.pipelined; }));
  t.push_back(number_key<int>("subdivision.ray_box_unit.cycles", 0, 1000, "cycle",
                              "cycles per slab test of one box",
                              [](ArchParams& p) -> int& { return p.subdivision.ray_box_unit.cycles; }));
  t.push_back(number_key<int>("subdivision.sorter.cycles_per_compare", 0, 1000, "cycle",
                              "cycles per compare-exchange (5 in the 4-input network)",
                              [](ArchParams& p) -> int& { return p.subdivision.sorter.cycles_per_compare; }));
  add_stack_keys(t, "control_point_stack", "control-point entries held on chip",
                 [](ArchParams& p) -> StackParams& { return p.control_point_stack; });
  t.push_back(choice_key<CpSpill>(
      "control_point_stack.spill",
      {{"store", CpSpill::store}, {"recompute", CpSpill::recompute}, {"preorder", CpSpill::preorder}},
      "entries a full chip pushes out: store (off chip), recompute (from the root along their "
      "path), preorder (no entries held: every one recomputed)",
      [](ArchParams& p) -> CpSpill& { return p.control_point_stack.spill; }));
  add_stack_keys(t, "path_stack", "path entries held on chip",
                 [](ArchParams& p) -> StackParams& { return p.path_stack; });
  t.push_back(number_key<I64>("offchip_memory.size_bytes", 1, I64{1} << 40, "byte",
                              "off-chip memory size",
                              [](ArchParams& p) -> I64& { return p.offchip_memory.size_bytes; }));
  t.push_back(number_key<int>("offchip_memory.latency_cycles", 0, kIntMax, "cycle",
                              "first-beat latency of a burst",
                              [](ArchParams& p) -> int& { return p.offchip_memory.latency_cycles; }));
  t.push_back(number_key<int>("offchip_memory.bytes_per_cycle", 1, 1 << 16, "byte/cycle",
                              "burst bandwidth",
                              [](ArchParams& p) -> int& { return p.offchip_memory.bytes_per_cycle; }));
  // Defaults: the values of a default-constructed ArchParams (the paper's design).
  const ArchParams defaults;
  for (KeyDecl& d : t) {
    const nlohmann::json v = d.value(defaults);
    d.info.default_value = v.is_string() ? v.get<std::string>() : v.dump();
  }
  return t;
}

const std::vector<KeyDecl>& table() {
  static const std::vector<KeyDecl> t = make_table();
  return t;
}

const KeyDecl* find_key(const std::string& key) {
  for (const KeyDecl& d : table())
    if (d.info.key == key) return &d;
  return nullptr;
}

bool is_section(const std::string& path) {
  const std::string prefix = path + ".";
  for (const KeyDecl& d : table())
    if (d.info.key.compare(0, prefix.size(), prefix) == 0) return true;
  return false;
}

// Reads the mapping `node` at `path` ("" = the document): every key must be a declared key
// or a section of them, once.
void read_map(const YAML::Node& node, const std::string& path, const std::string& file,
              ArchParams& p) {
  const std::string subject = path.empty() ? "document" : path;
  read_dotted_map<ArchError>(node, file, subject, path,
                             [&](const YAML::Node& name, const YAML::Node& value,
                                 const std::string& key) {
    if (key == "base") return;  // read first, by read_arch
    if (const KeyDecl* d = find_key(key)) {
      d->read(p, value, file);
    } else if (is_section(key)) {
      read_map(value, key, file, p);
    } else {
      fail_at(file, name, "unknown key '" + key + "'");
    }
  });
}

void validate_stack(const StackParams& s, const std::string& name, const ArchParams& p,
                    const std::string& source) {
  auto fail = [&](const std::string& problem) {
    throw ArchError(source + ": " + name + ": " + problem);
  };
  if (s.high_watermark > s.onchip_entries)
    fail("high_watermark " + std::to_string(s.high_watermark) + " exceeds onchip_entries " +
         std::to_string(s.onchip_entries));
  if (s.low_watermark >= s.high_watermark)
    fail("low_watermark " + std::to_string(s.low_watermark) + " must be below high_watermark " +
         std::to_string(s.high_watermark));
  if (s.block_entries > s.high_watermark)
    fail("block_entries " + std::to_string(s.block_entries) + " exceeds high_watermark " +
         std::to_string(s.high_watermark));
  if (s.offchip_base >= p.offchip_memory.size_bytes)
    fail("offchip_base lies outside offchip_memory.size_bytes");
  // A recomputed entry is rebuilt when it is needed: there is no burst to start early.
  if (s.spill != CpSpill::store && s.low_watermark > 0)
    fail("low_watermark " + std::to_string(s.low_watermark) +
         " needs spill store (recompute and preorder rebuild an entry only when it is read)");
  if (s.spill != CpSpill::store && p.subdivision.structure != SubdivisionStructure::stages)
    fail("spill recompute and preorder need subdivision.structure stages (Fig. 4's stacks)");
}

// box_units / ray_box_units against the structure, at the key's FILE:LINE: a pool sharing
// its units has 1..4P (P = pes), a subdivision unit of its own 1, 2 or 4 (quadrant q on
// unit q mod N must cover the four quadrants evenly).
void validate_unit_count(const ArchParams& p, int units, const SubdivisionUnitParams::KeyAt& at,
                         const std::string& name, const std::string& source) {
  const SubdivisionUnitParams& s = p.subdivision;
  // Worded as a rule across keys (not "KEY: ..."): a sweep then records the points that
  // break it as failed instead of refusing the value alone (sweep/plan.cpp check_value).
  const std::string key = "subdivision." + name + " " + std::to_string(units);
  std::string problem;
  if (s.structure == SubdivisionStructure::pool && s.unit_sharing == UnitSharing::shared) {
    if (units > 4 * s.pes)
      problem = "a pool sharing its units has at most 4 x subdivision.pes (" + std::to_string(4 * s.pes) +
                "): " + key;
  } else if (units != 1 && units != 2 && units != 4) {
    problem = "a subdivision unit of its own has 1, 2 or 4 (1..4P only in a pool with unit_sharing "
              "shared): " + key;
  }
  if (problem.empty()) return;
  if (at.line > 0) throw ArchError(InputError::at(at.file, at.line, problem).what());
  throw ArchError(source + ": " + problem);
}

// The JSON tree of dotted keys: "a.b.c" -> {"a": {"b": {"c": v}}}.
void put(nlohmann::json& j, const std::string& key, nlohmann::json v) {
  nlohmann::json* node = &j;
  std::size_t begin = 0;
  for (std::size_t dot; (dot = key.find('.', begin)) != std::string::npos; begin = dot + 1)
    node = &(*node)[key.substr(begin, dot - begin)];
  (*node)[key.substr(begin)] = std::move(v);
}

void emit_json(YAML::Emitter& out, const nlohmann::json& j) {
  if (j.is_object()) {
    out << YAML::BeginMap;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out << YAML::Key << it.key() << YAML::Value;
      emit_json(out, *it);
    }
    out << YAML::EndMap;
  } else if (j.is_string()) {
    out << j.get<std::string>();
  } else {
    out << j.dump();  // numbers round-trip (nlohmann writes doubles with 17 digits)
  }
}

// The name a file is known by in a chain of bases: its canonical path when it exists.
std::string chain_name(const std::string& source) {
  std::error_code ec;
  if (!fs::exists(source, ec)) return source;
  const fs::path canonical = fs::weakly_canonical(source, ec);
  return ec ? source : canonical.string();
}

// Where a base is read from: configs/arch/NAME.yaml for a built-in, else the file (relative
// to the folder of `source`); `chain` is the name the cycle check knows it by.
struct BaseText {
  std::string source, text, chain;
};

BaseText base_text(const YAML::Node& base, const std::string& source) {
  if (!base.IsScalar() || base.Scalar().empty())
    fail_at(source, base, "base: expected a built-in architecture name or an arch YAML file");
  const std::string spec = base.Scalar();
  if (!is_file_spec(spec)) {
    const std::string name = "configs/arch/" + spec + ".yaml";
    if (const std::string* text = builtin_arch_text(spec)) return {name, *text, name};
    std::vector<std::string> names;
    for (const auto& [n, text] : builtin_arch_configs()) names.push_back(n);
    fail_at(source, base, "base: unknown architecture '" + spec + "' (built in: " +
                              name_list(names) + "; or an arch YAML file)");
  }
  const fs::path path = fs::path(spec).is_absolute() ? fs::path(spec)
                                                     : fs::path(source).parent_path() / spec;
  BaseText b{path.lexically_normal().string(), "", ""};
  try {
    b.text = read_text_file(b.source);
  } catch (const InputError& e) {
    fail_at(source, base, std::string("base: ") + e.what());
  }
  b.chain = chain_name(b.source);
  return b;
}

// `text` with its chain of bases; `chain` holds the files being read (cycle check).
ArchParams read_arch(const std::string& text, const std::string& source,
                     std::vector<std::string>& chain) {
  const YAML::Node root = load_yaml_as<ArchError>(text, source);
  ArchParams p;
  if (!root.IsDefined() || root.IsNull()) return p;
  if (root.IsMap()) {
    if (const YAML::Node base = root["base"]) {
      const BaseText b = base_text(base, source);
      if (std::find(chain.begin(), chain.end(), b.chain) != chain.end()) {
        std::string cycle;
        for (const std::string& c : chain) cycle += c + " -> ";
        fail_at(source, base, "base cycle: " + cycle + b.chain);
      }
      chain.push_back(b.chain);
      p = read_arch(b.text, b.source, chain);
      chain.pop_back();
    }
  }
  read_map(root, "", source, p);
  return p;
}

}  // namespace

const std::string* builtin_arch_text(const std::string& name) {
  for (const auto& [n, text] : builtin_arch_configs())
    if (n == name) return &text;
  return nullptr;
}

ArchParams parse_arch_params(const std::string& yaml_text, const std::string& source_name,
                             bool cross_checks) {
  std::vector<std::string> chain = {chain_name(source_name)};
  ArchParams p = read_arch(yaml_text, source_name, chain);
  if (cross_checks) validate(p, source_name);
  return p;
}

std::vector<std::string> arch_files(const std::string& spec) {
  // A built-in architecture's chain is built in (configs/arch bases on configs/arch).
  if (!is_file_spec(spec)) return {};
  // The `base:` of each (file, text), parsed once: a sweep lists every point's inputs.
  static KeptResults<std::string> bases(256);
  std::vector<std::string> files = {spec};
  std::string source = spec, text = read_text_file_as<ArchError>(spec);
  std::set<std::string> seen = {chain_name(source)};
  for (;;) {
    const std::string base = bases.get(source + '\0' + text, [&] {
      const YAML::Node root = load_yaml_as<ArchError>(text, source);
      return root.IsMap() && root["base"] && root["base"].IsScalar() ? root["base"].Scalar() : std::string();
    });
    if (!is_file_spec(base)) return files;  // none, or a built-in
    const BaseText b = base_text(YAML::Node(base), source);
    if (!seen.insert(b.chain).second) return files;
    files.push_back(b.source);
    source = b.source;
    text = b.text;
  }
}

ArchParams load_arch_params(const std::string& file) {
  return parse_arch_params(read_text_file_as<ArchError>(file), file);
}

void validate(const ArchParams& p, const std::string& source_name) {
  // A single span has max_order points: a net of fewer cannot hold every patch's pieces.
  if (p.max_net < p.max_order)
    throw ArchError(source_name + ": max_net " + std::to_string(p.max_net) +
                    " is below max_order " + std::to_string(p.max_order) +
                    " (one span of order k has k control points)");
  validate_stack(p.control_point_stack, "control_point_stack", p, source_name);
  validate_stack(p.path_stack, "path_stack", p, source_name);
  validate_unit_count(p, p.subdivision.box_units, p.subdivision.box_units_at, "box_units", source_name);
  validate_unit_count(p, p.subdivision.ray_box_units, p.subdivision.ray_box_units_at, "ray_box_units",
                      source_name);
  if (p.control_point_stack.offchip_base == p.path_stack.offchip_base)
    throw ArchError(source_name +
                    ": control_point_stack and path_stack share one offchip_base");
}

nlohmann::json to_json(const ArchParams& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const KeyDecl& d : table()) put(j, d.info.key, d.value(p));
  return j;
}

std::string arch_yaml(const ArchParams& params) {
  YAML::Emitter out;
  emit_json(out, to_json(params));
  std::string text;
  std::istringstream lines(out.c_str());
  for (std::string line; std::getline(lines, line);) text += line + "\n";  // each line ended
  return text;
}

std::vector<ArchKey> arch_keys() {
  std::vector<ArchKey> keys;
  for (const KeyDecl& d : table()) keys.push_back(d.info);
  return keys;
}

std::string arch_keys_markdown() {
  std::string o = "| key | type | default | values | unit | meaning |\n|---|---|---|---|---|---|\n";
  for (const ArchKey& k : arch_keys()) {
    std::string values = k.domain;
    for (std::size_t at = 0; (at = values.find('|', at)) != std::string::npos; at += 2)
      values.replace(at, 1, "\\|");
    o += "| `arch." + k.key + "` | " + k.type + " | `" + k.default_value + "` | " + values + " | " +
         k.unit + " | " + k.meaning + " |\n";
  }
  return o;
}

}  // namespace rbsim::tlm
