#include "tlm/chip_engine.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "scene/input_error.h"
#include "sim/stats.h"
#include "tlm/top.h"

namespace rbsim::tlm {

namespace {

namespace fs = std::filesystem;

bool is_file_spec(const std::string& spec) {
  const std::string ext = fs::path(spec).extension().string();
  return spec.find('/') != std::string::npos || ext == ".yaml" || ext == ".yml";
}

const std::string* builtin_text(const std::string& name) {
  for (const auto& [n, text] : builtin_arch_configs())
    if (n == name) return &text;
  return nullptr;
}

std::string read_arch_text(const std::string& spec, const std::string& source) {
  if (!is_file_spec(spec)) {
    if (const std::string* text = builtin_text(spec)) return *text;
    if (!fs::exists(spec)) {
      std::string names;
      for (const auto& [n, text] : builtin_arch_configs()) names += (names.empty() ? "" : ", ") + n;
      throw ArchError(spec + ": unknown architecture (built in: " + names +
                      "; or an arch YAML file)");
    }
  }
  std::ifstream in(source);
  if (!in) throw ArchError(source + ":1: cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The overlaid tree is re-emitted before parsing, so a line number in the parser's message
// would point into that text, not into anything the user wrote: the override is the place.
[[noreturn]] void rethrow_at(const ArchError& e, const std::string& where) {
  const std::string msg = e.what();
  const std::string prefix = where + ":";
  std::string problem = msg;
  if (msg.rfind(prefix, 0) == 0) {
    problem = msg.substr(prefix.size());
    std::size_t digits = 0;
    while (digits < problem.size() && std::isdigit(static_cast<unsigned char>(problem[digits])))
      ++digits;
    if (digits > 0 && problem.compare(digits, 1, ":") == 0) problem = problem.substr(digits + 1);
    if (!problem.empty() && problem[0] == ' ') problem = problem.substr(1);
  }
  throw ArchError(where + ": " + problem);
}

// Sets KEY (dotted path) to the scalar VALUE in `root`, creating missing sections; a key
// the parser does not know stays in the tree and the parser rejects it.
void overlay(YAML::Node& root, const std::string& key, const std::string& value,
             const std::string& where) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  for (const std::string& p : parts)
    if (p.empty()) throw ArchError(where + ": empty key component in '" + key + "'");
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node node = root;
  std::string path;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    path += (path.empty() ? "" : ".") + parts[i];
    YAML::Node child = node[parts[i]];
    if (child.IsDefined() && !child.IsMap())
      throw ArchError(where + ": '" + path + "' is a value, not a section");
    if (!child.IsDefined()) {
      node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child = node[parts[i]];
    }
    node.reset(child);
  }
  const YAML::Node leaf = node[parts.back()];
  if (leaf.IsDefined() && leaf.IsMap())
    throw ArchError(where + ": '" + key + "' is a section; set one of its keys");
  node[parts.back()] = value;
}

// Keys and meanings in the order of arch_params.h (defaults come from ArchParams{}).
const std::vector<std::pair<const char*, const char*>>& meanings() {
  static const std::vector<std::pair<const char*, const char*>> m = {
      {"name", "design name (reports and stats)"},
      {"clock_mhz", "chip clock in MHz: cycles to seconds (a 1987 2-um CMOS process)"},
      {"quantum_ns", "LT: the quantum keeper's global quantum in ns (no cycle count depends on it)"},
      {"intersection_units",
       "intersection units (controller, stacks, subdivision unit) sharing one host interface"},
      {"host_interface.bus_bytes", "host bus width in bytes per beat"},
      {"host_interface.access_cycles", "cycles per bus beat (address + data phase)"},
      {"controller.state_cycles", "cycles per Fig. 4 state transition (one per unit request)"},
      {"subdivision.bisecting_unit.algorithm",
       "Table 1 row: serial (one CU, Fig. 10) or parallel (k CUs, Fig. 9) subdivision"},
      {"subdivision.bisecting_unit.unit",
       "computational unit: serial (2 mul, 2 add, Fig. 12), parallel (6 mul, 2 add, Fig. 11) "
       "or classic (Oslo with a divider, Table 2)"},
      {"subdivision.bisecting_unit.cus", "computational units; 0 = 1 (serial) or k (parallel)"},
      {"subdivision.bisecting_unit.lanes", "coordinate lanes computed side by side (1..4)"},
      {"subdivision.bisecting_unit.mul_latency", "multiplier latency in cycles"},
      {"subdivision.bisecting_unit.add_latency", "adder latency in cycles"},
      {"subdivision.bisecting_unit.div_latency", "divider latency in cycles (classic unit)"},
      {"subdivision.bisecting_unit.cmp_latency", "comparator latency in cycles"},
      {"subdivision.bisecting_unit.pipelined", "operators accept a new operation every cycle"},
      {"subdivision.bisecting_unit.precomputed_knots",
       "midpoint bisection's knot factors come from a table"},
      {"subdivision.bisecting_unit.load_path",
       "round-0 loads: through_cu (the paper's accounting) or direct"},
      {"subdivision.bisecting_unit.move_cycles", "cycles per copied control point (register move)"},
      {"subdivision.bisecting_unit.accounting",
       "times a bisection by the cycle schedule (cycles) or Table 1 steps (paper)"},
      {"subdivision.box_unit.divide_cycles", "divider latency for P = p.xyz / p.w"},
      {"subdivision.box_unit.compare_cycles", "min/max comparator cycles per control point"},
      {"subdivision.box_unit.pipelined", "the divider accepts one point per cycle"},
      {"subdivision.ray_box_unit.cycles", "cycles per slab test of one box"},
      {"subdivision.sorter.cycles_per_compare",
       "cycles per compare-exchange (5 in the 4-input network)"},
      {"control_point_stack.onchip_entries", "control-point entries held on chip"},
      {"control_point_stack.block_entries", "entries moved per spill or fill burst"},
      {"control_point_stack.high_watermark", "a push finding this many entries on chip spills"},
      {"control_point_stack.low_watermark",
       "a pop leaving fewer on chip prefetches a block (0 = fill on demand)"},
      {"control_point_stack.offchip_base", "byte address of the stack's off-chip region"},
      {"path_stack.onchip_entries", "path entries held on chip"},
      {"path_stack.block_entries", "entries moved per spill or fill burst"},
      {"path_stack.high_watermark", "a push finding this many entries on chip spills"},
      {"path_stack.low_watermark",
       "a pop leaving fewer on chip prefetches a block (0 = fill on demand)"},
      {"path_stack.offchip_base", "byte address of the stack's off-chip region"},
      {"offchip_memory.size_bytes", "off-chip memory size in bytes"},
      {"offchip_memory.latency_cycles", "first-beat latency of a burst"},
      {"offchip_memory.bytes_per_cycle", "burst bandwidth"},
  };
  return m;
}

void flatten(const nlohmann::json& j, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object())
      flatten(*it, key, out);
    else
      out[key] = it->is_string() ? it->get<std::string>() : it->dump();
  }
}

std::int64_t scalar_or_zero(const sim::stats::Group& g, const char* name) {
  const auto* s = dynamic_cast<const sim::stats::Scalar*>(g.find(name));
  return s ? s->value() : 0;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

void add_stack(StackTraffic& t, const sim::stats::Group& g) {
  t.spills += scalar_or_zero(g, "spills");
  t.fills += scalar_or_zero(g, "fills");
  t.offchip_read_bytes += scalar_or_zero(g, "offchip_bytes_read");
  t.offchip_write_bytes += scalar_or_zero(g, "offchip_bytes_written");
  t.stall_cycles += scalar_or_zero(g, "stall_cycles");
}

}  // namespace

std::vector<std::string> take_arch_sets(std::vector<std::string>& sets) {
  static const std::string prefix = "arch.";
  std::vector<std::string> arch_sets;
  std::vector<std::string> rest;
  for (std::string& s : sets) {
    if (s.rfind(prefix, 0) == 0)
      arch_sets.push_back(s.substr(prefix.size()));
    else
      rest.push_back(std::move(s));
  }
  sets = std::move(rest);
  return arch_sets;
}

std::string arch_source_name(const std::string& spec) {
  if (!is_file_spec(spec) && builtin_text(spec)) return "configs/arch/" + spec + ".yaml";
  return spec;
}

ArchParams resolve_arch(const std::string& spec, const std::vector<std::string>& overrides) {
  const std::string source = arch_source_name(spec);
  const std::string text = read_arch_text(spec, source);
  ArchParams params = parse_arch_params(text, source);  // the file's own errors, with lines
  if (overrides.empty()) return params;
  // All overrides together first: a rule across keys (a stack's high_watermark within its
  // onchip_entries) holds for the result, not after each one (a sweep sets both keys).
  YAML::Node all = YAML::Load(text);
  try {
    for (const std::string& o : overrides) {
      const std::size_t eq = o.find('=');
      if (eq == std::string::npos) throw ArchError("--set arch." + o + ": expected arch.KEY=VALUE");
      overlay(all, o.substr(0, eq), o.substr(eq + 1), "--set arch." + o);
    }
    YAML::Emitter out;
    out << all;
    return parse_arch_params(out.c_str(), "--set arch");
  } catch (const ArchError&) {
    // One at a time, so that the error names the override that breaks it.
  }
  YAML::Node root = YAML::Load(text);  // parsed above, so it loads
  for (const std::string& o : overrides) {
    const std::string where = "--set arch." + o;
    const std::size_t eq = o.find('=');
    if (eq == std::string::npos) throw ArchError(where + ": expected arch.KEY=VALUE");
    overlay(root, o.substr(0, eq), o.substr(eq + 1), where);
    YAML::Emitter out;
    out << root;
    try {
      params = parse_arch_params(out.c_str(), where);
    } catch (const ArchError& e) {
      rethrow_at(e, where);
    }
  }
  return params;
}

namespace {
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
}  // namespace

std::string arch_yaml(const ArchParams& params, int indent) {
  YAML::Emitter out;
  emit_json(out, to_json(params));
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  std::string text;
  std::istringstream lines(out.c_str());
  for (std::string line; std::getline(lines, line);) text += pad + line + "\n";
  return text;
}

std::vector<ArchKey> arch_keys() {
  std::map<std::string, std::string> defaults;
  flatten(to_json(ArchParams{}), "", defaults);
  std::vector<ArchKey> keys;
  for (const auto& [key, meaning] : meanings()) {
    const auto it = defaults.find(key);
    if (it == defaults.end()) continue;  // not a key of this build (a test catches it)
    keys.push_back({key, it->second, meaning});
    defaults.erase(it);
  }
  for (const auto& [key, value] : defaults) keys.push_back({key, value, ""});  // undocumented
  return keys;
}

std::string arch_keys_markdown() {
  std::string o = "| key | default | meaning |\n|---|---|---|\n";
  for (const ArchKey& k : arch_keys())
    o += "| `" + k.key + "` | " + k.default_value + " | " + k.meaning + " |\n";
  return o;
}

TimingMode timing_mode(RenderModel model) {
  switch (model) {
    case RenderModel::lt: return TimingMode::lt;
    case RenderModel::at: return TimingMode::at;
    case RenderModel::golden: break;
  }
  throw std::invalid_argument("the golden model has no timing mode");
}

ChipEngine::ChipEngine(const Scene& scene, const Settings& settings, const ArchParams& arch,
                       TimingMode mode)
    : session_(scene, settings.intersect, arch, mode, settings.skip) {}

void ChipEngine::trace(const std::vector<RayQuery>& batch, std::vector<TraceResult>& results) {
  rays_.resize(batch.size());
  policies_.resize(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    rays_[i] = batch[i].ray;
    policies_[i] = batch[i].policy;
  }
  session_.run(rays_, policies_, chip_);
  results.assign(batch.size(), TraceResult{});
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const ChipRayResult& c = chip_[i];
    TraceResult& r = results[i];
    static_cast<SceneHit&>(r) = c;
    r.counters = c.counters;
    r.host = c.host;
    r.cycles = c.cycles;
  }
}

void ChipEngine::finish() {
  session_.top().finish_traces();
  for (const auto& [from, to] : renames_) {
    // No VCD exists when the simulation never started (a run stopped before its first ray).
    if (fs::exists(from)) fs::rename(from, to);
  }
  renames_.clear();
}

EngineReport ChipEngine::report() const {
  EngineReport r;
  r.model = to_string(session_.mode());
  r.clock_hz = session_.arch().clock_mhz * 1e6;
  // Utilization over the simulated time of the whole session (every batch), the same
  // denominator as the model's own utilization formulas.
  const std::uint64_t elapsed = session_.cycles();
  r.elapsed_cycles = elapsed;
  for (const sim::stats::Group* g : sim::stats::Registry::global().groups()) {
    const std::string& path = g->path();
    if (dynamic_cast<const sim::stats::Scalar*>(g->find("busy_cycles"))) {
      UnitUsage u;
      u.busy_cycles = static_cast<std::uint64_t>(g->scalar("busy_cycles"));
      u.utilization = elapsed > 0 ? static_cast<double>(u.busy_cycles) / static_cast<double>(elapsed)
                                  : 0.0;
      r.units[path] = u;
    }
    if (ends_with(path, "control_point_stack")) add_stack(r.cp, *g);
    if (ends_with(path, "path_stack")) add_stack(r.path, *g);
    if (ends_with(path, "host_interface"))
      r.host_interface_bytes += scalar_or_zero(*g, "bytes_read") + scalar_or_zero(*g, "bytes_written");
    // The chip's own savings of the skip switches (report.h skip_savings), summed over units.
    for (const char* name : {"pipeline_events", "process_events_replayed", "bezier_cycles_saved",
                             "polynomial_cycles_saved", "division_cycles_saved"})
      r.counters[name] += scalar_or_zero(*g, name);
  }
  r.stats_text = session_.stats_text();
  // For the --jobs merger (register_chip_engines): the statistics as data.
  r.state = sim::stats::Registry::global().state().dump();
  return r;
}

InputError input_error(const ArchError& e) {
  const std::string msg = e.what();
  const std::size_t colon = msg.find(": ");
  if (colon == std::string::npos) return InputError("arch", msg);
  return InputError(msg.substr(0, colon), msg.substr(colon + 2));
}

ArchParams check_chip_engine(const Scene& scene, const Settings& settings,
                             const std::string& arch,
                             const std::vector<std::string>& arch_sets) {
  ArchParams params;
  try {
    if (settings.render.model == RenderModel::golden) {
      if (!arch_sets.empty()) params = resolve_arch(arch, arch_sets);
      return params;
    }
    params = resolve_arch(arch, arch_sets);
  } catch (const ArchError& e) {
    throw input_error(e);
  }
  const TimingMode mode = timing_mode(settings.render.model);
  try {
    check_chip_run(scene, settings.intersect, params, mode);
  } catch (const ArchError& e) {
    throw input_error(e);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("render.model=") + to_string(mode), e.what());
  }
  return params;
}

void register_chip_engines() {
  for (const RenderModel model : {RenderModel::lt, RenderModel::at}) {
    // --jobs: the workers' stats dumps merge into the dump of one process tracing every
    // ray (sim::stats::merged_text); utilization over the workers' summed simulated cycles.
    register_engine_text_merger(
        to_string(timing_mode(model)), [](const std::vector<EngineReport>& parts) {
          std::vector<nlohmann::json> states;
          std::vector<std::uint64_t> elapsed;
          for (const EngineReport& p : parts) {
            states.push_back(nlohmann::json::parse(p.state));
            elapsed.push_back(p.elapsed_cycles);
          }
          return sim::stats::merged_text(states, elapsed);
        });
    register_trace_engine(model, [model](const EngineSetup& s) -> std::unique_ptr<TraceEngine> {
      ArchParams arch = resolve_arch(s.arch, s.arch_sets);
      // render.trace_rays: the run folder gets trace.json and trace.vcd, written under
      // temporary names (the VCD writer appends ".vcd" itself) and renamed by finish(), as
      // every run output. Worker 0 only, so --jobs N leaves one trace of each.
      std::vector<std::pair<std::string, std::string>> renames;
      if (s.settings.render.trace_rays > 0 && !s.out_dir.empty() && s.worker == 0) {
        const fs::path dir(s.out_dir);
        arch.trace.first_rays = s.settings.render.trace_rays;
        arch.trace.json_path = (dir / "trace.json.tmp").string();
        arch.trace.vcd_path = (dir / "trace.tmp.vcd").string();
        renames = {{arch.trace.json_path, (dir / "trace.json").string()},
                   {arch.trace.vcd_path, (dir / "trace.vcd").string()}};
      }
      auto engine = std::make_unique<ChipEngine>(s.scene, s.settings, arch, timing_mode(model));
      engine->rename_traces(std::move(renames));
      return engine;
    });
  }
}

}  // namespace rbsim::tlm
