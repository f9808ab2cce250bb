#include "engine/trace_engine.h"

#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace rbsim {

const char* to_string(RayKind kind) {
  switch (kind) {
    case RayKind::primary: return "primary";
    case RayKind::shadow: return "shadow";
    case RayKind::reflection: return "reflection";
  }
  return "?";
}

GoldenEngine::GoldenEngine(const Scene& scene, const IntersectParams& params,
                           const QueryOptions& options)
    : scene_(scene), params_(params), options_(options) {}

void GoldenEngine::trace(const std::vector<RayQuery>& batch, std::vector<TraceResult>& results) {
  results.assign(batch.size(), TraceResult{});
  IntersectParams params = params_;
  const PatchIntersector golden = [&](int patch, const Ray& ray, RayCounters& counters) {
    return intersect_patch(scene_.patches[static_cast<std::size_t>(patch)], ray, params,
                           counters);
  };
  for (std::size_t i = 0; i < batch.size(); ++i) {
    params.hit = batch[i].policy;
    TraceResult& r = results[i];
    static_cast<SceneHit&>(r) =
        intersect_scene(scene_, batch[i].ray, params, r.counters, golden, options_, &r.host);
  }
}

EngineReport GoldenEngine::report() const {
  EngineReport r;
  r.model = "golden";
  r.stats_text = "golden model: untimed, no unit or stack model (cycles, units, spills: 0)\n";
  return r;
}

namespace {
std::map<RenderModel, TraceEngineFactory>& factories() {
  static std::map<RenderModel, TraceEngineFactory> f;
  return f;
}
}  // namespace

void register_trace_engine(RenderModel model, TraceEngineFactory factory) {
  factories()[model] = std::move(factory);
}

bool has_trace_engine(RenderModel model) {
  return model == RenderModel::golden || factories().count(model) != 0;
}

StackTraffic& operator+=(StackTraffic& a, const StackTraffic& b) {
  a.spills += b.spills;
  a.fills += b.fills;
  a.offchip_read_bytes += b.offchip_read_bytes;
  a.offchip_write_bytes += b.offchip_write_bytes;
  a.stall_cycles += b.stall_cycles;
  return a;
}

namespace {

std::map<std::string, EngineTextMerger>& text_mergers() {
  static std::map<std::string, EngineTextMerger> m;
  return m;
}

// A worker's elapsed cycles: its own figure; else recovered from a unit's utilization
// (busy / elapsed in double: elapsed < 2^53, so rounding busy / utilization gives it back
// exactly); else the sum of its rays' cycles.
std::uint64_t elapsed_of(const EngineReport& r, std::uint64_t ray_cycles) {
  if (r.elapsed_cycles != 0) return r.elapsed_cycles;
  const UnitUsage* best = nullptr;
  for (const auto& [path, u] : r.units) {
    if (u.utilization > 0.0 && (best == nullptr || u.busy_cycles > best->busy_cycles)) best = &u;
  }
  if (best == nullptr) return ray_cycles;
  return static_cast<std::uint64_t>(
      std::llround(static_cast<double>(best->busy_cycles) / best->utilization));
}

}  // namespace

void register_engine_text_merger(const std::string& model, EngineTextMerger merger) {
  text_mergers()[model] = std::move(merger);
}

EngineReport merge_engine_reports(const std::vector<EngineReport>& parts,
                                  const std::vector<std::uint64_t>& ray_cycles) {
  EngineReport m;
  if (parts.empty()) return m;
  m.model = parts.front().model;
  m.clock_hz = parts.front().clock_hz;
  m.elapsed_cycles = 0;
  bool same_text = true;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const EngineReport& p = parts[i];
    for (const auto& [path, u] : p.units) m.units[path].busy_cycles += u.busy_cycles;
    m.cp += p.cp;
    m.path += p.path;
    m.host_interface_bytes += p.host_interface_bytes;
    for (const auto& [name, n] : p.counters) m.counters[name] += n;
    m.elapsed_cycles += elapsed_of(p, i < ray_cycles.size() ? ray_cycles[i] : 0);
    same_text = same_text && p.stats_text == parts.front().stats_text;
  }
  for (auto& [path, u] : m.units) {
    u.utilization = m.elapsed_cycles > 0 ? static_cast<double>(u.busy_cycles) /
                                               static_cast<double>(m.elapsed_cycles)
                                         : 0.0;
  }
  const auto merger = text_mergers().find(m.model);
  m.stats_text = same_text                      ? parts.front().stats_text
                 : merger != text_mergers().end() ? merger->second(parts)
                                                  : format_engine_report(m);
  return m;
}

std::string format_engine_report(const EngineReport& r) {
  std::string o = fmt::format("model {}  elapsed {} cycles  clock {} Hz\n", r.model,
                              r.elapsed_cycles, r.clock_hz);
  for (const auto& [path, u] : r.units) {
    o += fmt::format("{:<40} busy {:>14}  utilization {:.6f}\n", path, u.busy_cycles,
                     u.utilization);
  }
  const auto stack = [&](const char* name, const StackTraffic& t) {
    o += fmt::format("{} stack  spills {}  fills {}  offchip read {} B  write {} B  stall {} cycles\n",
                     name, t.spills, t.fills, t.offchip_read_bytes, t.offchip_write_bytes,
                     t.stall_cycles);
  };
  stack("cp", r.cp);
  stack("path", r.path);
  o += fmt::format("host interface {} B\n", r.host_interface_bytes);
  return o;
}

std::unique_ptr<TraceEngine> make_trace_engine(const EngineSetup& setup, RenderModel& used) {
  const RenderModel wanted = setup.settings.render.model;
  const auto it = factories().find(wanted);
  if (wanted != RenderModel::golden && it != factories().end()) {
    used = wanted;
    return it->second(setup);
  }
  used = RenderModel::golden;
  return std::make_unique<GoldenEngine>(setup.scene, setup.settings.intersect,
                                        setup.settings.skip);
}

}  // namespace rbsim
