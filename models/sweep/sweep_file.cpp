#include "sweep/sweep_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "scene/input_error.h"
#include "scene/settings.h"
#include "scene/yaml_input.h"
#include "sweep/columns.h"

namespace rbsim::sweep {
namespace {

namespace fs = std::filesystem;

// More points than this is a mistake in the file (a grid of many long axes), not a sweep.
constexpr std::size_t kMaxPoints = 100000;

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)), dir_(fs::path(path_).parent_path()) {}
  [[noreturn]] void fail(const YAML::Node& node, const std::string& problem) const {
    throw InputError::at(path_, yaml_line(node), problem);
  }
  [[noreturn]] void fail_line(int line, const std::string& problem) const {
    throw InputError::at(path_, line, problem);
  }
  const std::string& path() const { return path_; }

  // Map-ness (null is not a map here), duplicate keys and, unless `allowed` is empty,
  // unknown keys (yaml_input.h).
  void check_map(const YAML::Node& map, const std::string& what,
                 const std::vector<std::string>& allowed) const {
    rbsim::check_map(map, path_, what, allowed, false);
  }

  // A point key: checked by name here, by value where it is known (settings now, arch
  // keys against the base architecture when the sweep is planned).
  Assignment assignment(const YAML::Node& key, const YAML::Node& value,
                        const std::string& what) const {
    Assignment a;
    a.key = key.Scalar();
    a.line = yaml_line(value);
    if (value.IsSequence()) {  // a vec3 setting: "[x, y, z]"
      std::string text;
      for (const auto& item : value) {
        if (!item.IsScalar()) fail(item, fmt::format("{}: {}: expected a value", what, a.key));
        text += (text.empty() ? "" : ", ") + item.Scalar();
      }
      a.value = "[" + text + "]";
    } else if (value.IsScalar()) {
      a.value = value.Scalar();
    } else {
      fail(value, fmt::format("{}: {}: expected a value", what, a.key));
    }
    check_key(a, key, what);
    if (a.key == "arch") {
      if (is_file_spec(a.value)) a.value = absolute(a.value);  // a name stays a name
    } else if (a.key == "scene") {
      a.value = absolute(a.value);
    }
    return a;
  }

  // A `--set` key the sweep file spells another way (sample: {fraction: F} is
  // render.sample.fraction=F), its value checked as `value`'s line.
  Assignment setting(const std::string& key, const YAML::Node& value, const std::string& what) const {
    if (!value.IsScalar()) fail(value, fmt::format("{}: expected a value", what));
    Assignment a{key, value.Scalar(), yaml_line(value)};
    check_key(a, value, what);
    return a;
  }

  std::string absolute(const std::string& p) const {
    const fs::path path(p);
    // Absolute: the value is read again relative to the sweep file's folder (a scene axis
    // becomes the base config's `scene:`), and by points run from any working directory.
    return fs::absolute(path.is_absolute() ? path : dir_ / path).lexically_normal().string();
  }

 private:
  void check_key(const Assignment& a, const YAML::Node& key, const std::string& what) const {
    if (a.key == "arch" || a.key == "scene") {
      if (a.value.empty()) fail(key, fmt::format("{}: {}: expected a name or path", what, a.key));
      return;
    }
    if (a.key.rfind("arch.", 0) == 0) {
      if (a.key.size() == 5) fail(key, fmt::format("{}: 'arch.': expected arch.KEY", what));
      return;  // the architecture parser checks the key and its value (plan.cpp)
    }
    const Setting* s = settings_registry().find(a.key);
    if (s == nullptr) {
      fail(key, fmt::format("{}: unknown key '{}' (a `--set` key, arch.KEY, arch or scene; "
                            "rbsim run --list-keys lists them)",
                            what, a.key));
    }
    Settings scratch;
    try {
      s->parse(scratch, a.value);
    } catch (const SettingError& e) {
      fail_line(a.line, fmt::format("{}: {}: {}", what, a.key, e.what()));
    }
  }

  std::string path_;
  fs::path dir_;
};

// The lines of an inline `run:` map: the node's own text with every other line blanked, so
// the run config parser's FILE:LINE errors are this file's lines.
std::string inline_block(const std::string& text, const YAML::Node& key, const YAML::Node& value) {
  const int first = value.Mark().line, column = value.Mark().column;
  const int key_column = key.Mark().column;
  std::istringstream in(text);
  std::string out, line;
  for (int n = 0; std::getline(in, line); ++n) {
    if (n < first) {
      out += "\n";
    } else if (n == first) {
      out += std::string(static_cast<std::size_t>(column), ' ') +
             line.substr(std::min<std::size_t>(line.size(), static_cast<std::size_t>(column))) + "\n";
    } else {
      const std::size_t indent = line.find_first_not_of(' ');
      const bool inside = indent == std::string::npos || line[indent] == '#' ||
                          static_cast<int>(indent) > key_column;
      if (!inside) break;
      out += line + "\n";
    }
  }
  return out;
}

// splitmix64: the same numbers on every platform (std's distributions are not).
std::uint64_t next_random(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct Range {
  std::string key;
  bool integer = true;
  double lo = 0, hi = 0;
  int line = 0;
};

Range read_range(const Reader& r, const YAML::Node& key, const YAML::Node& value) {
  Range range;
  range.key = key.Scalar();
  range.line = yaml_line(value);
  const std::string what = "random: ranges: " + range.key;
  if (!value.IsSequence() || value.size() != 2 || !value[0].IsScalar() || !value[1].IsScalar()) {
    r.fail(value, what + ": expected [LO, HI]");
  }
  long long ilo = 0, ihi = 0;
  const bool ints = parse_integer(value[0].Scalar(), ilo) && parse_integer(value[1].Scalar(), ihi);
  if (!parse_finite_double(value[0].Scalar(), range.lo) ||
      !parse_finite_double(value[1].Scalar(), range.hi)) {
    r.fail(value, what + ": LO and HI must be numbers");
  }
  if (range.lo > range.hi) r.fail(value, what + ": LO is above HI");
  if (range.key == "arch" || range.key == "scene") r.fail(key, what + ": not a number key");
  if (const Setting* s = settings_registry().find(range.key)) {
    if (s->type != SettingType::integer && s->type != SettingType::real) {
      r.fail(key, fmt::format("{}: a {} key takes no range (use grid or points)", what,
                              to_string(s->type)));
    }
    range.integer = s->type == SettingType::integer;
    if (range.integer && !ints) r.fail(value, what + ": an integer key needs integer bounds");
  } else if (range.key.rfind("arch.", 0) != 0) {
    r.fail(key, fmt::format("{}: unknown key '{}'", what, range.key));
  } else {
    range.integer = ints;  // an arch key's type is its parser's; integer bounds draw integers
  }
  return range;
}

std::string draw(const Range& range, std::uint64_t& state) {
  const std::uint64_t bits = next_random(state);
  if (range.integer) {
    const auto lo = static_cast<long long>(range.lo), hi = static_cast<long long>(range.hi);
    const auto span = static_cast<std::uint64_t>(hi - lo) + 1;
    return std::to_string(lo + static_cast<long long>(bits % span));
  }
  const double unit = static_cast<double>(bits >> 11) * 0x1.0p-53;
  // Six significant digits: the table shows exactly the value that ran.
  return fmt::format("{:.6g}", range.lo + (range.hi - range.lo) * unit);
}

void add_axis(SweepFile& sweep, const std::string& key) {
  if (std::find(sweep.axes.begin(), sweep.axes.end(), key) == sweep.axes.end()) {
    sweep.axes.push_back(key);
  }
}

void read_objectives(const Reader& r, const YAML::Node& node, SweepFile& sweep) {
  if (!node.IsSequence() || node.size() == 0) r.fail(node, "objectives: expected a list of results.csv columns");
  sweep.objectives.clear();
  for (const auto& item : node) {
    if (!item.IsScalar()) r.fail(item, "objectives: expected a results.csv column name");
    const std::string column = item.Scalar();
    const std::string problem = objective_problem(column);
    if (!problem.empty()) r.fail(item, "objectives: " + problem);
    if (std::find(sweep.objectives.begin(), sweep.objectives.end(), column) != sweep.objectives.end()) {
      r.fail(item, fmt::format("objectives: '{}' is listed twice", column));
    }
    // The image error exists only against a reference frame.
    if (column.rfind("image_", 0) == 0 || column == "patch_mismatch_pixels") {
      if (!sweep.has_reference) r.fail(item, fmt::format("objectives: {} needs a reference: frame", column));
    }
    sweep.objectives.push_back(column);
  }
}

// "scenes/order2.yaml" -> "order2".
std::string stem_of(const std::string& path) { return fs::path(path).stem().string(); }

void read_workloads(const Reader& r, const YAML::Node& node, SweepFile& sweep) {
  if (!node.IsSequence() || node.size() == 0) {
    r.fail(node, "workloads: expected a list of scene files ({scene: F} or {run: F} with name: N)");
  }
  // A point's scene is its workload's: a scene axis would mix the two.
  for (const Assignment& a : sweep.set) {
    if (a.key == "scene") r.fail_line(a.line, "set: scene: the sweep has workloads: (list the scene there)");
  }
  for (std::size_t n = 0; n < sweep.points.size(); ++n) {
    for (const Assignment& a : sweep.points[n]) {
      if (a.key == "scene") r.fail_line(a.line, "scene: the sweep has workloads: (a point's scene is its workload's)");
    }
  }
  for (const auto& item : node) {
    Workload w;
    w.line = yaml_line(item);
    std::string file;
    if (item.IsScalar()) {
      w.scene = file = item.Scalar();
    } else if (item.IsMap()) {
      r.check_map(item, "workloads", {"scene", "run", "name", "set"});
      const YAML::Node scene = item["scene"], run = item["run"], name = item["name"], set = item["set"];
      if (static_cast<bool>(scene) == static_cast<bool>(run)) {
        r.fail(item, "workloads: give one of scene: FILE or run: FILE");
      }
      const YAML::Node& which = scene ? scene : run;
      if (!which.IsScalar() || which.Scalar().empty()) r.fail(which, "workloads: expected a file");
      (scene ? w.scene : w.run) = file = which.Scalar();
      if (name) {
        if (!name.IsScalar() || name.Scalar().empty()) r.fail(name, "workloads: name: expected a name");
        w.name = name.Scalar();
      }
      // A workload's conditions (a depth, a frame size) that are not the design's: the
      // front is per workload, so points at two depths are never compared.
      if (set) {
        r.check_map(set, "workloads: set", {});
        for (const auto& kv : set) {
          Assignment a = r.assignment(kv.first, kv.second, "workloads: set");
          if (a.key == "scene") r.fail_line(a.line, "workloads: set: scene: give the scene as scene: FILE");
          for (std::size_t n = 0; n < sweep.points.size(); ++n) {
            for (const Assignment& b : sweep.points[n]) {
              if (b.key == a.key) {
                r.fail_line(b.line, fmt::format("{}: workload {} sets it too (line {}): a key is the "
                                                "design's or the workload's, not both",
                                                b.key, w.name.empty() ? stem_of(file) : w.name, a.line));
              }
            }
          }
          w.set.push_back(std::move(a));
        }
      }
    } else {
      r.fail(item, "workloads: expected a scene file or a map {scene: F} / {run: F}");
    }
    if (file.empty()) r.fail(item, "workloads: expected a file");
    if (w.name.empty()) w.name = stem_of(file);
    if (!w.scene.empty()) w.scene = r.absolute(w.scene);
    if (!w.run.empty()) {
      w.run = r.absolute(w.run);
      try {
        w.run_text = read_text_file(w.run);
      } catch (const InputError& e) {
        r.fail(item, "workloads: " + e.problem());
      }
    }
    for (const Workload& other : sweep.workloads) {
      if (other.name == w.name) {
        r.fail(item, fmt::format("workloads: two workloads named '{}' (line {}; give one a name:)",
                                 w.name, other.line));
      }
    }
    sweep.workloads.push_back(std::move(w));
  }
}

// The design whose keys (set: and its own, as the file writes them) include every
// KEY: VALUE of `baseline:`; exactly one must.
// sample: {fraction: F, seed: S}: every point a sampled frame (render.sample), for
// screening; the reference and the image error's pictures stay whole frames. A point or
// `set:` that sets render.sample itself would be a second, conflicting say.
void read_sample(const Reader& r, const YAML::Node& node, SweepFile& sweep) {
  r.check_map(node, "sample", {"fraction", "seed"});
  if (!node["fraction"]) r.fail(node, "sample: missing key 'fraction' (the share of pixels traced, (0, 1])");
  sweep.sample_line = yaml_line(node);
  sweep.sample.push_back(r.setting("render.sample.fraction", node["fraction"], "sample: fraction"));
  if (node["seed"]) sweep.sample.push_back(r.setting("render.sample.seed", node["seed"], "sample: seed"));
  const auto conflict = [&](const Assignment& a, const char* where) {
    if (a.key.rfind("render.sample", 0) == 0) {
      r.fail_line(a.line, fmt::format("{}: {}: the sweep's sample: (line {}) sets the sampling of "
                                      "every point",
                                      where, a.key, sweep.sample_line));
    }
  };
  for (const Assignment& a : sweep.set) conflict(a, "set");
  for (const auto& point : sweep.points) {
    for (const Assignment& a : point) conflict(a, "point");
  }
  for (const Assignment& a : sweep.reference) conflict(a, "reference");
  for (const Workload& w : sweep.workloads) {
    for (const Assignment& a : w.set) conflict(a, "workloads: set");
  }
}

void read_baseline(const Reader& r, const YAML::Node& node, SweepFile& sweep) {
  r.check_map(node, "baseline", {});
  if (node.size() == 0) r.fail(node, "baseline: expected KEY: VALUE naming one design");
  sweep.baseline_line = yaml_line(node);
  for (const auto& kv : node) sweep.baseline.push_back(r.assignment(kv.first, kv.second, "baseline"));
  std::vector<std::size_t> matches;
  for (std::size_t n = 0; n < sweep.points.size(); ++n) {
    std::vector<Assignment> keys = sweep.set;
    keys.insert(keys.end(), sweep.points[n].begin(), sweep.points[n].end());
    const auto value_of = [&](const std::string& key) -> const std::string* {
      const std::string* v = nullptr;
      for (const Assignment& a : keys) {
        if (a.key == key) v = &a.value;  // the point's own keys come last and win
      }
      return v;
    };
    const bool all = std::all_of(sweep.baseline.begin(), sweep.baseline.end(), [&](const Assignment& b) {
      const std::string* v = value_of(b.key);
      return v != nullptr && *v == b.value;
    });
    if (all) matches.push_back(n);
  }
  if (matches.empty()) r.fail(node, "baseline: no point of the sweep has these values");
  if (matches.size() > 1) {
    r.fail(node, fmt::format("baseline: {} points have these values (the first two from lines {} "
                             "and {}); add keys so that one design matches",
                             matches.size(), sweep.point_lines[matches[0]], sweep.point_lines[matches[1]]));
  }
  sweep.baseline_point = matches.front();
}

}  // namespace

SweepFile parse_sweep_text(const std::string& text, const std::string& path_in) {
  SweepFile sweep;
  sweep.path = fs::absolute(path_in).lexically_normal().string();
  sweep.text = text;
  const Reader r(path_in);
  // The strict reader's guards: one document, aliases expanded within the node limit.
  const YAML::Node root = load_yaml(text, path_in);
  if (root.IsNull()) throw InputError(path_in, "empty sweep file (expected run: and grid:, points: or random:)");
  r.check_map(root, "sweep", {"run", "set", "grid", "points", "random", "reference", "slurm",
                              "objectives", "workloads", "baseline", "sample"});

  const YAML::Node run = root["run"];
  if (!run) throw InputError(path_in, "sweep: missing key 'run' (the base run config)");
  if (run.IsScalar()) {
    sweep.base_source = r.absolute(run.Scalar());
    try {
      sweep.base_text = read_text_file(sweep.base_source);
    } catch (const InputError& e) {
      r.fail(run, "run: " + e.problem());
    }
  } else if (run.IsMap()) {
    for (const auto& kv : root) {
      if (kv.first.Scalar() == "run") sweep.base_text = inline_block(text, kv.first, kv.second);
    }
    sweep.base_source = sweep.path;
  } else {
    r.fail(run, "run: expected a run config file or a run config map");
  }

  // A point's own keys are applied after set: and override it.
  if (const YAML::Node set = root["set"]) {
    r.check_map(set, "set", {});
    for (const auto& kv : set) sweep.set.push_back(r.assignment(kv.first, kv.second, "set"));
  }

  if (const YAML::Node grid = root["grid"]) {
    r.check_map(grid, "grid", {});
    std::vector<std::vector<Assignment>> axes;
    std::size_t total = 1;
    for (const auto& kv : grid) {
      const std::string what = "grid: " + kv.first.Scalar();
      if (!kv.second.IsSequence() || kv.second.size() == 0) r.fail(kv.second, what + ": expected a list of values");
      std::vector<Assignment> values;
      for (const auto& v : kv.second) values.push_back(r.assignment(kv.first, v, "grid"));
      total *= values.size();
      if (total > kMaxPoints) r.fail(kv.first, fmt::format("grid: more than {} points", kMaxPoints));
      add_axis(sweep, kv.first.Scalar());
      axes.push_back(std::move(values));
    }
    // Full factorial, the last axis varying fastest.
    for (std::size_t n = 0; n < total && !axes.empty(); ++n) {
      std::vector<Assignment> point;
      std::size_t rest = n;
      for (std::size_t a = axes.size(); a-- > 0;) {
        point.push_back(axes[a][rest % axes[a].size()]);
        rest /= axes[a].size();
      }
      std::reverse(point.begin(), point.end());
      sweep.points.push_back(std::move(point));
      sweep.point_lines.push_back(yaml_line(grid));
    }
  }

  if (const YAML::Node points = root["points"]) {
    if (!points.IsSequence()) r.fail(points, "points: expected a list of maps");
    for (const auto& item : points) {
      r.check_map(item, "points", {});
      std::vector<Assignment> point;
      for (const auto& kv : item) {
        point.push_back(r.assignment(kv.first, kv.second, "points"));
        add_axis(sweep, kv.first.Scalar());
      }
      sweep.points.push_back(std::move(point));
      sweep.point_lines.push_back(yaml_line(item));
    }
  }

  if (const YAML::Node random = root["random"]) {
    r.check_map(random, "random", {"count", "seed", "ranges"});
    long long count = 0, seed = 0;
    if (!random["count"] || !random["count"].IsScalar() ||
        !parse_integer(random["count"].Scalar(), count) || count < 1 ||
        count > static_cast<long long>(kMaxPoints)) {
      r.fail(random["count"] ? random["count"] : random,
             fmt::format("random: count: expected an integer in 1..{}", kMaxPoints));
    }
    if (random["seed"] &&
        (!random["seed"].IsScalar() || !parse_integer(random["seed"].Scalar(), seed) || seed < 0)) {
      r.fail(random["seed"], "random: seed: expected an integer >= 0");
    }
    const YAML::Node ranges = random["ranges"];
    if (!ranges) r.fail(random, "random: missing key 'ranges'");
    r.check_map(ranges, "random: ranges", {});
    std::vector<Range> list;
    for (const auto& kv : ranges) {
      list.push_back(read_range(r, kv.first, kv.second));
      add_axis(sweep, kv.first.Scalar());
    }
    if (list.empty()) r.fail(ranges, "random: ranges: expected at least one key");
    std::uint64_t state = static_cast<std::uint64_t>(seed);
    for (long long n = 0; n < count; ++n) {
      std::vector<Assignment> point;
      for (const Range& range : list) point.push_back({range.key, draw(range, state), range.line});
      sweep.points.push_back(std::move(point));
      sweep.point_lines.push_back(yaml_line(random));
    }
  }
  if (sweep.points.size() > kMaxPoints) {
    throw InputError(path_in, fmt::format("sweep: more than {} points", kMaxPoints));
  }

  if (const YAML::Node reference = root["reference"]) {
    r.check_map(reference, "reference", {});
    sweep.has_reference = true;
    sweep.reference_line = yaml_line(reference);
    for (const auto& kv : reference) sweep.reference.push_back(r.assignment(kv.first, kv.second, "reference"));
  }

  if (const YAML::Node slurm = root["slurm"]) {
    r.check_map(slurm, "slurm", {"partition", "time", "cpus_per_task", "mem", "account", "args"});
    const auto text_of = [&](const char* key, std::string& out) {
      if (const YAML::Node n = slurm[key]) {
        if (!n.IsScalar() || n.Scalar().empty()) r.fail(n, fmt::format("slurm: {}: expected a value", key));
        out = n.Scalar();
      }
    };
    text_of("partition", sweep.slurm.partition);
    text_of("time", sweep.slurm.time);
    text_of("mem", sweep.slurm.mem);
    text_of("account", sweep.slurm.account);
    if (const YAML::Node n = slurm["cpus_per_task"]) {
      long long cpus = 0;
      if (!n.IsScalar() || !parse_integer(n.Scalar(), cpus) || cpus < 1 || cpus > 4096) {
        r.fail(n, "slurm: cpus_per_task: expected an integer in 1..4096");
      }
      sweep.slurm.cpus_per_task = static_cast<int>(cpus);
    }
    if (const YAML::Node n = slurm["args"]) {
      if (!n.IsSequence()) r.fail(n, "slurm: args: expected a list of sbatch arguments");
      for (const auto& a : n) {
        if (!a.IsScalar()) r.fail(a, "slurm: args: expected a list of sbatch arguments");
        sweep.slurm.args.push_back(a.Scalar());
      }
    }
  }

  if (sweep.points.empty()) {
    throw InputError(path_in, "sweep: no points (give grid:, points: or random:)");
  }
  if (const YAML::Node objectives = root["objectives"]) read_objectives(r, objectives, sweep);
  if (const YAML::Node workloads = root["workloads"]) read_workloads(r, workloads, sweep);
  if (const YAML::Node baseline = root["baseline"]) read_baseline(r, baseline, sweep);
  if (const YAML::Node sample = root["sample"]) read_sample(r, sample, sweep);
  return sweep;
}

SweepFile parse_sweep_file(const std::string& path) {
  return parse_sweep_text(read_text_file(path), path);
}

}  // namespace rbsim::sweep
