#include "engine/trace_engine.h"

#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

namespace rbsim {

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
        intersect_scene(scene_, batch[i].ray, params, r.counters, golden, options_, &r.query);
  }
}

void TraceEngine::write_stats(const std::string& dir) const {
  throw std::logic_error("this engine keeps no statistics to write to " + dir);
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

void add_patch_cache(std::optional<PatchCacheCounts>& a, const PatchCacheCounts& b) {
  if (!a) a.emplace();
  a->hits += b.hits;
  a->misses += b.misses;
}

StackTraffic operator-(const StackTraffic& a, const StackTraffic& b) {
  return {a.spills - b.spills, a.fills - b.fills, a.offchip_read_bytes - b.offchip_read_bytes,
          a.offchip_write_bytes - b.offchip_write_bytes, a.stall_cycles - b.stall_cycles};
}

namespace {

nlohmann::json traffic_json(const StackTraffic& t) {
  return {{"spills", t.spills},
          {"fills", t.fills},
          {"offchip_read_bytes", t.offchip_read_bytes},
          {"offchip_write_bytes", t.offchip_write_bytes},
          {"stall_cycles", t.stall_cycles}};
}

StackTraffic traffic_from(const nlohmann::json& j) {
  StackTraffic t;
  t.spills = j.at("spills").get<std::int64_t>();
  t.fills = j.at("fills").get<std::int64_t>();
  t.offchip_read_bytes = j.at("offchip_read_bytes").get<std::int64_t>();
  t.offchip_write_bytes = j.at("offchip_write_bytes").get<std::int64_t>();
  t.stall_cycles = j.at("stall_cycles").get<std::int64_t>();
  return t;
}

std::map<std::string, EngineMerger>& mergers() {
  static std::map<std::string, EngineMerger> m;
  return m;
}

}  // namespace

nlohmann::json host_interface_json(const EngineReport& r) {
  nlohmann::json j = {{"bytes", r.host_interface_bytes}};
  if (r.patch_cache) {
    j["patch_cache_hits"] = r.patch_cache->hits;
    j["patch_cache_misses"] = r.patch_cache->misses;
  }
  return j;
}

nlohmann::json to_json(const EngineReport& r) {
  nlohmann::json units = nlohmann::json::object();
  for (const auto& [path, u] : r.units)
    units[path] = {{"busy_cycles", u.busy_cycles}, {"utilization", u.utilization}};
  return {{"model", r.model},
          {"clock_hz", r.clock_hz},
          {"units", units},
          {"stacks", {{"cp", traffic_json(r.cp)}, {"path", traffic_json(r.path)}}},
          {"host_interface", host_interface_json(r)},
          {"counters", r.counters},
          {"elapsed_cycles", r.elapsed_cycles},
          {"stats_text", r.stats_text},
          {"state", r.state},
          {"area_energy", r.area_energy},
          {"cost_model", r.cost_model}};
}

EngineReport engine_report_from_json(const nlohmann::json& j) {
  EngineReport r;
  r.model = j.at("model").get<std::string>();
  r.clock_hz = j.at("clock_hz").get<double>();
  for (const auto& [path, u] : j.at("units").items())
    r.units[path] = {u.at("busy_cycles").get<std::uint64_t>(), u.at("utilization").get<double>()};
  r.cp = traffic_from(j.at("stacks").at("cp"));
  r.path = traffic_from(j.at("stacks").at("path"));
  const nlohmann::json& host = j.at("host_interface");
  r.host_interface_bytes = host.at("bytes").get<std::int64_t>();
  if (host.contains("patch_cache_hits"))
    r.patch_cache = PatchCacheCounts{host.at("patch_cache_hits").get<std::int64_t>(),
                                     host.at("patch_cache_misses").get<std::int64_t>()};
  r.counters = j.at("counters").get<std::map<std::string, std::int64_t>>();
  r.elapsed_cycles = j.at("elapsed_cycles").get<std::uint64_t>();
  r.stats_text = j.at("stats_text").get<std::string>();
  r.state = j.at("state").get<std::string>();
  r.area_energy = j.at("area_energy").get<std::string>();
  r.cost_model = j.at("cost_model").get<std::string>();
  return r;
}

void register_engine_merger(const std::string& model, EngineMerger merger) {
  if (merger)
    mergers()[model] = std::move(merger);
  else
    mergers().erase(model);
}

EngineReport merge_engine_reports(const std::vector<EngineReport>& parts) {
  if (parts.empty()) return EngineReport{};
  const auto merger = mergers().find(parts.front().model);
  if (merger != mergers().end()) return merger->second(parts);
  EngineReport m = parts.front();
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const EngineReport& p = parts[i];
    m.cp += p.cp;
    m.path += p.path;
    m.host_interface_bytes += p.host_interface_bytes;
    if (p.patch_cache) add_patch_cache(m.patch_cache, *p.patch_cache);
    for (const auto& [name, n] : p.counters) m.counters[name] += n;
    m.elapsed_cycles += p.elapsed_cycles;
    if (p.stats_text != m.stats_text)
      throw std::logic_error("engine " + m.model + ": workers' texts differ and no merger");
  }
  if (!m.units.empty())
    throw std::logic_error("engine " + m.model + " reports units but registered no merger");
  return m;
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
