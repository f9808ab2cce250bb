#include "chip/chip_engine.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "scene/input_error.h"
#include "sim/stats.h"
#include "config/kept_results.h"
#include "tlm/top.h"

namespace rbsim::tlm {

namespace {

namespace fs = std::filesystem;


std::string read_arch_text(const std::string& spec, const std::string& source) {
  if (!is_file_spec(spec)) {
    if (const std::string* text = builtin_arch_text(spec)) return *text;
    if (!fs::exists(spec)) {
      std::string names;
      for (const auto& [n, text] : builtin_arch_configs()) names += (names.empty() ? "" : ", ") + n;
      throw ArchError(spec + ": unknown architecture (built in: " + names +
                      "; or an arch YAML file)");
    }
  }
  try {
    return read_text_file(source);
  } catch (const InputError& e) {
    throw ArchError(e.what());
  }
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
  // The overrides apply to the resolved keys, where a base would change nothing.
  if (key == "base")
    throw ArchError(where + ": base names a file's starting architecture, not a key (choose "
                            "the architecture with --arch or a run config's arch:)");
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

// One statistics group as the engine report reads it: its path, role and scalars (none:
// nullopt) and its formulas' inputs. Two views: a group of a stats state (JSON: one
// process's, or the merge of its workers') and a live group (a sampled frame reads the
// chip after every trace() call, and the state's JSON of every statistic cost more than a
// small batch's rays: 7 % of a sampled 4-unit frame).
class StateGroup {
 public:
  StateGroup(const nlohmann::json& g, double elapsed) : g_(g), in_(g["stats"], elapsed) {}
  std::string path() const { return g_["path"].get<std::string>(); }
  std::string role() const { return g_["role"].get<std::string>(); }
  std::optional<std::int64_t> scalar(const char* name) const {
    for (const nlohmann::json& s : g_["stats"])
      if (s["name"] == name && s["kind"] == "scalar") return s["value"].get<std::int64_t>();
    return std::nullopt;
  }
  const sim::stats::FormulaInputs& inputs() const { return in_; }

 private:
  const nlohmann::json& g_;
  sim::stats::StateInputs in_;
};

// A live group's scalars as a formula's inputs (StateInputs reads the state's JSON).
class LiveInputs : public sim::stats::FormulaInputs {
 public:
  LiveInputs(const sim::stats::Group& g, double elapsed) : g_(g), elapsed_(elapsed) {}
  double scalar(const std::string& name) const override {
    const auto* s = dynamic_cast<const sim::stats::Scalar*>(g_.find(name));
    return s != nullptr ? static_cast<double>(s->value()) : 0.0;
  }
  double elapsed_cycles() const override { return elapsed_; }

 private:
  const sim::stats::Group& g_;
  double elapsed_;
};

class LiveGroup {
 public:
  LiveGroup(const sim::stats::Group& g, double elapsed) : g_(g), in_(g, elapsed) {}
  const std::string& path() const { return g_.path(); }
  const std::string& role() const { return g_.role(); }
  std::optional<std::int64_t> scalar(const char* name) const {
    const auto* s = dynamic_cast<const sim::stats::Scalar*>(g_.find(name));
    return s != nullptr ? std::optional<std::int64_t>(s->value()) : std::nullopt;
  }
  const sim::stats::FormulaInputs& inputs() const { return in_; }

 private:
  const sim::stats::Group& g_;
  LiveInputs in_;
};

// Adds one group to the engine report: a group with busy cycles is a unit (utilization by
// the stats' own rule), the stacks and the host interface are found by their roles.
template <class View>
void add_group(EngineReport& r, const View& g) {
  const auto value = [&g](const char* name) { return g.scalar(name).value_or(0); };
  if (const std::optional<std::int64_t> busy = g.scalar("busy_cycles"))
    r.units[g.path()] = {static_cast<std::uint64_t>(*busy),
                         sim::stats::evaluate(sim::stats::utilization_rule(), g.inputs())};
  const auto traffic = [&] {
    return StackTraffic{value("spills"), value("fills"), value("offchip_bytes_read"),
                        value("offchip_bytes_written"), value("stall_cycles")};
  };
  const std::string role = g.role();
  if (role == ControlPointStack::kRole) r.cp += traffic();
  if (role == PathStack::kRole) r.path += traffic();
  if (role == HostInterface::kRole) {
    r.host_interface_bytes += value("bytes_read") + value("bytes_written");
    // The cache's counters exist with its entries.
    if (const std::optional<std::int64_t> hits = g.scalar("patch_cache_hits"))
      add_patch_cache(r.patch_cache, {*hits, value("patch_cache_misses")});
  }
  // The chip's own savings of the skip switches (report.h skip_savings), summed over units.
  for (const char* name : {"pipeline_events", "process_events_replayed", "bezier_cycles_saved",
                           "polynomial_cycles_saved", "division_cycles_saved"})
    r.counters[name] += value(name);
}

EngineReport report_header(std::uint64_t elapsed, const std::string& model, double clock_hz) {
  EngineReport r;
  r.model = model;
  r.clock_hz = clock_hz;
  r.elapsed_cycles = elapsed;
  return r;
}

// The engine report of a stats state, with its text and the state itself.
EngineReport report_of_state(const nlohmann::json& state, std::uint64_t elapsed,
                             const std::string& model, double clock_hz) {
  EngineReport r = report_header(elapsed, model, clock_hz);
  for (const nlohmann::json& g : state) add_group(r, StateGroup(g, static_cast<double>(elapsed)));
  r.stats_text = sim::stats::text_of_state(state);
  r.state = state.dump();
  return r;
}

// The area and energy of `model` evaluated on the counts of `state` (the report's own):
// report.json's area and energy, stats.txt's top.area and top.energy groups.
void add_cost(EngineReport& r, const nlohmann::json& state, const CostModel& model) {
  const AreaEnergy cost = evaluate(model, op_counts_of_state(state, r.elapsed_cycles));
  nlohmann::json with_cost = state;
  append_stats_groups(with_cost, cost);
  r.stats_text = sim::stats::text_of_state(with_cost);
  r.area_energy = to_json(cost).dump();
  r.cost_model = to_json(model).dump();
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
  if (!is_file_spec(spec) && builtin_arch_text(spec)) return "configs/arch/" + spec + ".yaml";
  return spec;
}

namespace {

ArchParams resolve_arch_text(const std::string& text, const std::string& source,
                             const std::vector<std::string>& overrides) {
  ArchParams params = parse_arch_params(text, source);  // the file's own errors, with lines
  if (overrides.empty()) return params;
  // All overrides together first: a rule across keys (a stack's high_watermark within its
  // onchip_entries) holds for the result, not after each one (a sweep sets both keys).
  // They overlay the file's resolved keys (its `base:` chain applied), so a base named
  // relative to the file is not read again from elsewhere.
  const std::string resolved = arch_yaml(params);
  YAML::Node all = YAML::Load(resolved);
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
  YAML::Node root = YAML::Load(resolved);  // written by arch_yaml, so it loads
  for (std::size_t k = 0; k < overrides.size(); ++k) {
    const std::string& o = overrides[k];
    const std::string where = "--set arch." + o;
    const std::size_t eq = o.find('=');
    if (eq == std::string::npos) throw ArchError(where + ": expected arch.KEY=VALUE");
    overlay(root, o.substr(0, eq), o.substr(eq + 1), where);
    YAML::Emitter out;
    out << root;
    try {
      // Cross-key checks once every override is in (max_net may follow max_order).
      params = parse_arch_params(out.c_str(), where, k + 1 == overrides.size());
    } catch (const TechError&) {
      throw;  // names the tech file's line, not the override's
    } catch (const ArchError& e) {
      rethrow_at(e, where);
    }
  }
  return params;
}

}  // namespace

ArchParams resolve_arch(const std::string& spec, const std::vector<std::string>& overrides) {
  // Kept per (source, text, overrides): the sweep planner resolves every point's arch twice
  // (chip_limits, check_chip_engine), each a few YAML parses.
  static KeptResults<ArchParams> kept(4096);
  const std::string source = arch_source_name(spec);
  const std::string text = read_arch_text(spec, source);
  // '\0' cannot occur in a source name or an override (argv, YAML scalars).
  std::string key = source + '\0' + text;
  for (const std::string& o : overrides) key += '\0' + o;
  return kept.get(key, [&] { return resolve_arch_text(text, source, overrides); });
}

std::string list_keys() {
  std::vector<KeyRow> rows = settings_registry().rows();
  for (const ArchKey& k : arch_keys())
    rows.push_back({"arch." + k.key, k.type, k.default_value, k.domain,
                    k.unit.empty() ? k.meaning : k.meaning + " [" + k.unit + "]"});
  return format_key_rows(rows);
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
  session_.run(rays_, policies_, results);  // the chip fills the engine's record itself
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
  // Utilization over the simulated time of the whole session (every batch).
  const nlohmann::json state = sim::stats::Registry::global().state();
  EngineReport r = report_of_state(state, session_.cycles(), to_string(session_.mode()),
                                   session_.arch().clock_mhz * 1e6);
  add_cost(r, state, session_.cost_model());
  return r;
}

EngineReport ChipEngine::usage() const {
  // report_of_state's figures, read from the live groups in place (LiveGroup).
  EngineReport r = report_header(session_.cycles(), to_string(session_.mode()),
                                 session_.arch().clock_mhz * 1e6);
  for (const sim::stats::Group* g : sim::stats::Registry::global().groups())
    add_group(r, LiveGroup(*g, static_cast<double>(r.elapsed_cycles)));
  return r;
}

InputError input_error(const ArchError& e) {
  const std::string msg = e.what();
  const std::size_t colon = msg.find(": ");
  if (colon == std::string::npos) return InputError("arch", msg);
  return InputError(msg.substr(0, colon), msg.substr(colon + 2));
}

ChipLimits chip_limits(const std::string& arch, const std::vector<std::string>& arch_sets) {
  try {
    const ArchParams params = resolve_arch(arch, arch_sets);
    return ChipLimits{params.max_order, params.max_net};
  } catch (const ArchError& e) {
    throw input_error(e);
  }
}

void register_chip_engines() {
  for (const RenderModel model : {RenderModel::lt, RenderModel::at}) {
    // --jobs: the workers' statistics merge into those of one process tracing every ray
    // (sim::stats::merge_states: formulas recomputed over the summed simulated cycles), and
    // the report is made from the merged statistics as ChipEngine::report makes its own.
    register_engine_merger(
        to_string(timing_mode(model)), [](const std::vector<EngineReport>& parts) {
          std::vector<nlohmann::json> states;
          std::vector<std::uint64_t> elapsed;
          std::uint64_t total = 0;
          for (const EngineReport& p : parts) {
            states.push_back(nlohmann::json::parse(p.state));
            elapsed.push_back(p.elapsed_cycles);
            total += p.elapsed_cycles;
          }
          const nlohmann::json merged = sim::stats::merge_states(states, elapsed);
          EngineReport r = report_of_state(merged, total, parts.front().model, parts.front().clock_hz);
          if (!parts.front().cost_model.empty())
            add_cost(r, merged, cost_model_from_json(nlohmann::json::parse(parts.front().cost_model)));
          return r;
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
