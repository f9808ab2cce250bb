#include "sweep/plan.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "chip/chip_engine.h"
#include "chip/run_setup.h"
#include "scene/content_hash.h"
#include "scene/input_error.h"
#include "render/run_config.h"
#include "scene/scene.h"
#include "sweep/provenance.h"

namespace rbsim::sweep {
namespace {

bool is_arch_key(const std::string& key) { return key.rfind("arch.", 0) == 0; }

// "--set arch.K=V: problem" (resolve_arch's message for an override) without its prefix.
std::string override_problem(const std::string& message) {
  const std::size_t colon = message.find(": ");
  return message.rfind("--set ", 0) == 0 && colon != std::string::npos ? message.substr(colon + 2)
                                                                      : message;
}

// The value of `key` in a resolved point: what the results table shows in its column.
std::string axis_value(const RunConfig& config, const tlm::ArchParams& arch,
                       const std::string& key) {
  if (key == "arch") return config.arch;
  if (key == "scene") return config.scene_path.empty() ? "inline" : config.scene_path;
  if (is_arch_key(key)) {
    const nlohmann::json* node = nullptr;
    const nlohmann::json j = tlm::to_json(arch);
    node = &j;
    std::istringstream parts(key.substr(5));
    for (std::string part; std::getline(parts, part, '.');) {
      if (!node->is_object() || !node->contains(part)) return "";
      node = &(*node)[part];
    }
    return node->is_string() ? node->get<std::string>() : node->dump();
  }
  const Setting* s = settings_registry().find(key);
  return s != nullptr ? s->format(config.settings) : "";
}

class Resolver {
 public:
  Resolver(const SweepFile& sweep, std::vector<std::string> axes, HasRun has_run)
      : sweep_(sweep), axes_(std::move(axes)), has_run_(std::move(has_run)),
        base_(with_run_sets(run_files(sweep.base_text, sweep.base_source), {})) {
    // A run config workload's own errors are its file's lines, before anything runs.
    for (const Workload& w : sweep.workloads) {
      if (!w.run.empty()) with_run_sets(run_files(w.run_text, w.run), {});
    }
  }

  // Single values: a bad one is the sweep file's error, whatever it is combined with.
  void check_value(const Assignment& a) {
    if (!checked_.insert(a.key + "=" + a.value).second) return;
    try {
      if (a.key == "arch") {
        tlm::resolve_arch(a.value);
      } else if (is_arch_key(a.key)) {
        tlm::resolve_arch(base_.arch, {a.key.substr(5) + "=" + a.value});
      }
    } catch (const tlm::ArchError& e) {
      const std::string message = e.what();
      // A cross-field rule (a watermark above a stack's entries) names other keys: the
      // combination decides, so the points that break it are recorded as failed.
      const std::string problem = override_problem(message);
      if (is_arch_key(a.key) && problem.rfind(a.key.substr(5) + ":", 0) != 0 &&
          problem.rfind("unknown key", 0) != 0) {
        return;
      }
      // An arch file's own error names its own line; everything else is this line's.
      if (a.key == "arch" && message.rfind(a.value + ":", 0) == 0 && message.size() > a.value.size() + 1 &&
          std::isdigit(static_cast<unsigned char>(message[a.value.size() + 1]))) {
        throw InputError(a.value, message.substr(a.value.size() + 1));
      }
      throw InputError::at(sweep_.path, a.line,
                           fmt::format("{}: {}", a.key, a.key == "arch" ? message : override_problem(message)));
    }
    if (a.key == "scene") scene_text(a);
  }

  // The point (base + set + `point` + `extra` --set assignments) as a planned point; on a
  // workload that is a run config, that config is the base.
  PlannedPoint resolve(const std::vector<Assignment>& point, const std::vector<std::string>& extra,
                       PointKind kind, int line, const Workload* workload = nullptr) {
    PlannedPoint p;
    p.kind = kind;
    p.line = line;
    p.assignments = point;
    const bool run_workload = workload != nullptr && !workload->run.empty();
    const std::string& source = run_workload ? workload->run : sweep_.base_source;
    std::vector<std::string> sets, arch_sets;
    std::string arch, text = run_workload ? workload->run_text : sweep_.base_text, invalid = "invalid";
    std::vector<Assignment> all = sweep_.set;
    // The workload's own set: after the sweep's, before the point's.
    if (workload != nullptr) all.insert(all.end(), workload->set.begin(), workload->set.end());
    all.insert(all.end(), point.begin(), point.end());
    if (workload != nullptr && !workload->scene.empty()) all.push_back({"scene", workload->scene, workload->line});
    if (run_workload) invalid += "\nrun=" + workload->run;
    for (const Assignment& a : all) {
      check_value(a);
      invalid += "\n" + a.key + "=" + a.value;
      if (a.key == "arch") {
        arch = a.value;
      } else if (a.key == "scene") {
        text = scene_text(a);
      } else if (is_arch_key(a.key)) {
        arch_sets.push_back(a.key.substr(5) + "=" + a.value);
      } else {
        sets.push_back(a.key + "=" + a.value);
      }
    }
    sets.insert(sets.end(), extra.begin(), extra.end());
    for (const std::string& e : extra) invalid += "\n" + e;
    try {
      RunConfig config = with_run_sets(run_files(text, source), sets);
      config.arch_sets.insert(config.arch_sets.end(), arch_sets.begin(), arch_sets.end());
      if (!arch.empty()) config.arch = arch;
      // The id first (the resolved config, the content of the files it reads, the build):
      // a point that has run under it was valid, and its scene need not be split again.
      tlm::ArchParams params = tlm::resolve_run_arch(config);
      std::string resolved = resolved_config_yaml(config);
      const Provenance provenance = run_provenance(resolved, tlm::run_input_files(config), hashes_);
      const std::string id = point_id(provenance);
      // Through the door `rbsim run` takes (the split, the chip's check), so the point
      // folder's config.resolved.yaml is this text.
      if (!has_run_ || !has_run_(id, kind)) params = tlm::prepare_run(config);
      p.id = id;
      p.config_text = std::move(resolved);
      p.config_hash = provenance.config_hash;
      p.inputs_hash = provenance.inputs_hash;
      p.sim_build = provenance.sim_build;
      p.width = config.settings.camera.width;
      p.height = config.settings.camera.height;
      for (const std::string& key : axes_) p.axis_values.push_back(axis_value(config, params, key));
      p.lt = config.settings.render.model == RenderModel::lt;
      p.sampled = config.settings.render.sampled();
      // The split's registers: a sampled point's picture key (make_plan) needs them only.
      if (p.sampled) p.limits = tlm::chip_limits(config.arch, config.arch_sets);
    } catch (const InputError& e) {
      p.error = e.what();
      p.id = point_id(invalid);
      for (const std::string& key : axes_) {
        std::string value;
        for (const Assignment& a : point) {
          if (a.key == key) value = a.value;
        }
        p.axis_values.push_back(value);
      }
    }
    return p;
  }

 private:
  // The base run config with its scene replaced by the file `a` names (as if its `scene:`
  // named that file: the scene file's settings maps apply under the config's own).
  std::string scene_text(const Assignment& a) {
    const auto it = scenes_.find(a.value);
    if (it != scenes_.end()) return it->second;
    try {
      read_text_file(a.value);
    } catch (const InputError& e) {
      throw InputError::at(sweep_.path, a.line, "scene: " + e.problem());
    }
    YAML::Node root = YAML::Load(sweep_.base_text);
    root.remove("shapes");
    root["scene"] = a.value;
    YAML::Emitter out;
    out << root;
    const std::string text = std::string(out.c_str()) + "\n";
    run_files(text, sweep_.base_source);  // the scene read once: its own FILE:LINE errors stop the sweep
    return scenes_[a.value] = text;
  }

  // The run config files read once per text (the base's, or with a point's `scene`): a
  // point applies its sets to a copy.
  const RunConfig& run_files(const std::string& text, const std::string& source) {
    const std::string key = source + "\n" + text;
    const auto it = files_.find(key);
    if (it != files_.end()) return it->second;
    return files_.emplace(key, read_run_files(text, source)).first->second;
  }

  const SweepFile& sweep_;
  std::vector<std::string> axes_;
  HasRun has_run_;
  ContentHashes hashes_;  // every input file hashed once
  std::map<std::string, RunConfig> files_;
  RunConfig base_;
  std::set<std::string> checked_;
  std::map<std::string, std::string> scenes_;
};

}  // namespace

std::string point_id(const std::string& text) { return scene::hash_hex(scene::fnv1a64(text)); }

const PlannedPoint* reference_of(const SweepPlan& plan, const std::string& workload) {
  for (const PlannedPoint& r : plan.references) {
    if (r.workload == workload) return &r;
  }
  return nullptr;
}

std::string design_id(const SweepFile& sweep, std::size_t point) {
  std::string text = "design";
  for (const Assignment& a : sweep.set) text += "\n" + a.key + "=" + a.value;
  for (const Assignment& a : sweep.points[point]) text += "\n" + a.key + "=" + a.value;
  return point_id(text);
}

SweepPlan make_plan(const SweepFile& sweep, int check_at, const HasRun& has_run,
                    const std::set<std::string>& refine) {
  SweepPlan plan;
  plan.axes = sweep.axes;
  Resolver resolver(sweep, plan.axes, has_run);  // a bad base config is its own FILE:LINE error
  // Every single value first: a typo anywhere stops the sweep before anything runs.
  for (const Assignment& a : sweep.set) resolver.check_value(a);
  for (const auto& point : sweep.points) {
    for (const Assignment& a : point) resolver.check_value(a);
  }
  for (const Assignment& a : sweep.reference) resolver.check_value(a);

  plan.objectives = sweep.objectives;
  for (const Workload& w : sweep.workloads) plan.workloads.push_back(w.name);
  if (plan.workloads.empty()) plan.workloads.push_back(kBaseWorkload);
  plan.baseline_design = design_id(sweep, sweep.baseline_point);
  std::set<std::string> seen;
  std::vector<std::string> sample;  // sample: as --set assignments of every point
  for (const Assignment& a : sweep.sample) sample.push_back(a.key + "=" + a.value);
  std::vector<PlannedPoint> pictures;
  // Every design on every workload, design by design.
  for (std::size_t n = 0; n < sweep.points.size(); ++n) {
    const std::string design = design_id(sweep, n);
    for (std::size_t w = 0; w < plan.workloads.size(); ++w) {
      const Workload* workload = sweep.workloads.empty() ? nullptr : &sweep.workloads[w];
      PlannedPoint p = resolver.resolve(sweep.points[n], sample, PointKind::point, sweep.point_lines[n], workload);
      p.workload = plan.workloads[w];
      p.design = design;
      if (!seen.insert(p.id).second) {
        ++plan.duplicates;
        continue;
      }
      if (p.sampled && sweep.has_reference && p.error.empty()) {
        // The picture: a hit depends on the scene, camera, render, intersect, arith and
        // skip keys and on the split, never on the chip's timing (its hits are the golden
        // model's bit for bit), so the timing keys are left out and the split kept.
        std::vector<Assignment> keys;
        for (const Assignment& a : p.assignments) {
          if (a.key != "arch" && !is_arch_key(a.key)) keys.push_back(a);
        }
        keys.push_back({"arch.max_order", std::to_string(p.limits.max_order), p.line});
        keys.push_back({"arch.max_net", std::to_string(p.limits.max_net), p.line});
        std::vector<std::string> whole = {"render.model=golden"};
        // Sampled by the base config itself: a fraction of 1 traces every pixel.
        if (sweep.sample.empty()) whole.push_back("render.sample.fraction=1");
        PlannedPoint picture = resolver.resolve(keys, whole, PointKind::picture, p.line, workload);
        picture.workload = p.workload;
        picture.design = p.design;
        if (picture.error.empty()) {
          p.picture = picture.id;
          if (seen.insert(picture.id).second) pictures.push_back(std::move(picture));
        }
      }
      const bool refined = p.sampled && refine.count(p.id) > 0;
      plan.points.push_back(std::move(p));
      if (refined) {
        PlannedPoint whole = resolver.resolve(sweep.points[n], {}, PointKind::point, sweep.point_lines[n], workload);
        whole.workload = plan.workloads[w];
        whole.design = design;
        if (seen.insert(whole.id).second) plan.points.push_back(std::move(whole));
      }
    }
  }
  plan.points.insert(plan.points.end(), std::make_move_iterator(pictures.begin()),
                     std::make_move_iterator(pictures.end()));
  // One reference frame per workload: a point's image error is against its own scene's.
  for (std::size_t w = 0; w < plan.workloads.size() && sweep.has_reference; ++w) {
    const Workload* workload = sweep.workloads.empty() ? nullptr : &sweep.workloads[w];
    PlannedPoint ref = resolver.resolve(sweep.reference, {}, PointKind::reference, sweep.reference_line, workload);
    ref.workload = plan.workloads[w];
    if (!ref.error.empty()) {
      throw InputError::at(sweep.path, sweep.reference_line,
                           (workload != nullptr ? "reference on workload " + ref.workload + ": " : "reference: ") +
                               ref.error);
    }
    for (const PlannedPoint& p : plan.points) {
      if (p.workload == ref.workload && p.error.empty() && (p.width != ref.width || p.height != ref.height)) {
        throw InputError::at(sweep.path, p.line,
                             fmt::format("a point renders {}x{}, the reference {}x{} (image error "
                                         "needs the same frame size)",
                                         p.width, p.height, ref.width, ref.height));
      }
    }
    plan.references.push_back(std::move(ref));
  }
  if (check_at > 0) {
    std::vector<std::size_t> lt;
    for (std::size_t n = 0; n < plan.points.size(); ++n) {
      if (plan.points[n].error.empty() && plan.points[n].lt) lt.push_back(n);
    }
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(check_at), lt.size());
    std::vector<std::size_t> picks;
    for (std::size_t i = 0; i < k; ++i) {
      picks.push_back(lt[k == 1 ? 0 : i * (lt.size() - 1) / (k - 1)]);
    }
    for (const std::size_t n : picks) {
      const PlannedPoint src = plan.points[n];
      // Re-resolve from the same assignments with render.model=at: the lt point's settings.
      const auto workload = std::find_if(sweep.workloads.begin(), sweep.workloads.end(),
                                         [&](const Workload& w) { return w.name == src.workload; });
      PlannedPoint at = resolver.resolve(src.assignments, {"render.model=at"}, PointKind::check_at, src.line,
                                         workload == sweep.workloads.end() ? nullptr : &*workload);
      at.checks = src.id;
      at.workload = src.workload;
      at.design = src.design;
      if (seen.insert(at.id).second) plan.points.push_back(std::move(at));
    }
  }
  return plan;
}

}  // namespace rbsim::sweep
