#include "sweep/layout.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "scene/input_error.h"
#include "scene/output_file.h"

namespace rbsim::sweep {

Job Layout::job(const std::string& id, PointKind kind) const {
  Job j;
  j.id = id;
  j.config = dir_ / "configs" / (id + ".yaml");
  j.out = dir_ / (kind == PointKind::reference ? "reference" : "points") / id;
  j.log = dir_ / "logs" / (id + ".log");
  j.failed = dir_ / "failed" / (id + ".txt");
  return j;
}

bool finished(const fs::path& run_folder) {
  std::ifstream in(run_folder / "report.json");
  if (!in) return false;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    return j.is_object() && j.contains("frame") && !j.value("partial", false);
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

namespace {

nlohmann::json point_json(const PlannedPoint& p) {
  return {{"id", p.id},           {"kind", to_string(p.kind)}, {"line", p.line},
          {"values", p.axis_values}, {"error", p.error},       {"checks", p.checks},
          {"width", p.width},     {"height", p.height},        {"lt", p.lt},
          {"workload", p.workload}, {"design", p.design},
          {"config_hash", p.config_hash}, {"inputs_hash", p.inputs_hash},
          {"sim_build", p.sim_build}, {"reused", p.reused},
          {"sampled", p.sampled}, {"picture", p.picture}};
}

PlannedPoint point_from(const nlohmann::json& j, const fs::path& manifest) {
  PlannedPoint p;
  p.id = j.at("id").get<std::string>();
  const std::string kind = j.at("kind").get<std::string>();
  const std::optional<PointKind> known = value_of(kPointKindNames, kind);
  if (!known) {
    throw InputError(manifest.string(),
                     fmt::format("malformed sweep manifest: point {}: unknown kind '{}'", p.id, kind));
  }
  p.kind = *known;
  p.line = j.at("line").get<int>();
  p.axis_values = j.at("values").get<std::vector<std::string>>();
  p.error = j.at("error").get<std::string>();
  p.checks = j.at("checks").get<std::string>();
  p.width = j.at("width").get<int>();
  p.height = j.at("height").get<int>();
  p.lt = j.at("lt").get<bool>();
  // Manifests of sweeps before workloads: one workload, every point its own design.
  p.workload = j.value("workload", std::string(kBaseWorkload));
  p.design = j.value("design", p.id);
  p.sampled = j.value("sampled", false);
  p.picture = j.value("picture", std::string());
  // Provenance (absent in the manifests of older sweeps: their rows are then stale).
  if (j.contains("sim_build")) {
    p.config_hash = j.at("config_hash").get<std::string>();
    p.inputs_hash = j.at("inputs_hash").get<std::string>();
    p.sim_build = j.at("sim_build").get<std::string>();
    p.reused = j.at("reused").get<bool>();
  }
  return p;
}

void write_if_changed(const fs::path& path, const std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (in) {
    std::ostringstream old;
    old << in.rdbuf();
    if (old.str() == text) return;
  }
  AtomicOutputFile out(path.string());
  out.write(text);
  out.commit();
}

}  // namespace

nlohmann::json manifest_json(const SweepPlan& plan, const SweepFile& sweep) {
  nlohmann::json points = nlohmann::json::array();
  for (const PlannedPoint& p : plan.points) points.push_back(point_json(p));
  nlohmann::json j = {{"format", "rbsim-sweep 1"},
                      {"sweep_file", sweep.path},
                      {"axes", plan.axes},
                      {"duplicates", plan.duplicates},
                      {"workloads", plan.workloads},
                      {"objectives", plan.objectives},
                      {"baseline_design", plan.baseline_design},
                      {"points", points}};
  nlohmann::json references = nlohmann::json::array();
  for (const PlannedPoint& r : plan.references) references.push_back(point_json(r));
  j["references"] = references;
  return j;
}

SweepPlan read_manifest(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot read (not a sweep folder: no sweep.json)");
  SweepPlan plan;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const auto format = j.find("format");
    if (format == j.end() || *format != "rbsim-sweep 1") {
      throw InputError(path.string(), "not an rbsim sweep manifest");
    }
    plan.axes = j.at("axes").get<std::vector<std::string>>();
    plan.duplicates = j.at("duplicates").get<int>();
    for (const nlohmann::json& p : j.at("points")) plan.points.push_back(point_from(p, path));
    plan.workloads = j.value("workloads", std::vector<std::string>{kBaseWorkload});
    plan.objectives = j.value("objectives", default_objectives());
    const auto first = std::find_if(plan.points.begin(), plan.points.end(),
                                    [](const PlannedPoint& p) { return p.kind == PointKind::point; });
    plan.baseline_design = j.value("baseline_design", first == plan.points.end() ? "" : first->design);
    if (j.contains("references")) {
      for (const nlohmann::json& r : j.at("references")) plan.references.push_back(point_from(r, path));
    } else if (!j.at("reference").is_null()) {  // a sweep of one workload, before workloads
      plan.references.push_back(point_from(j.at("reference"), path));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), fmt::format("malformed sweep manifest: {}", e.what()));
  }
  return plan;
}

void write_plan(const Layout& layout, const SweepPlan& plan, const SweepFile& sweep) {
  for (const char* sub : {"configs", "points", "logs", "failed"}) fs::create_directories(layout.dir() / sub);
  if (!plan.references.empty()) fs::create_directories(layout.dir() / "reference");
  const auto write_config = [&](const PlannedPoint& p) {
    if (p.error.empty()) write_if_changed(layout.job(p.id, p.kind).config, p.config_text);
  };
  for (const PlannedPoint& r : plan.references) write_config(r);
  for (const PlannedPoint& p : plan.points) write_config(p);
  write_if_changed(layout.dir() / "sweep.yaml", sweep.text);
  write_if_changed(layout.manifest(), manifest_json(plan, sweep).dump(1) + "\n");
}

void remove_dead_temporaries(const Layout& layout) {
  for (const char* sub : {"points", "reference", "configs", "failed"}) {
    std::error_code ec;
    for (fs::directory_iterator it(layout.dir() / sub, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.find(".tmp-") == std::string::npos && name.find(".old-") == std::string::npos) continue;
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}

std::vector<std::pair<const PlannedPoint*, Job>> runnable(const Layout& layout, const SweepPlan& plan) {
  std::vector<std::pair<const PlannedPoint*, Job>> jobs;
  std::set<std::string> ids;  // two workloads of the same content share a reference
  for (const PlannedPoint& r : plan.references) {
    if (ids.insert(r.id).second) jobs.emplace_back(&r, layout.job(r.id, PointKind::reference));
  }
  for (const PlannedPoint& p : plan.points) {
    if (p.error.empty()) jobs.emplace_back(&p, layout.job(p.id, p.kind));
  }
  return jobs;
}

}  // namespace rbsim::sweep
