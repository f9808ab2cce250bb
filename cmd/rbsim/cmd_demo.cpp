// `rbsim demo`: the default `tools/run` job until a frame renderer exists. Builds the
// teapot scene in memory, shoots a pinhole grid of primary rays at it and prints a summary
// of the per-ray counters, then the same batch under each hit policy.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "commands.h"
#include "engine/trace_engine.h"
#include "scene/input_error.h"
#include "scene/query.h"
#include "scene/settings.h"
#include "golden/teaset.h"

namespace rbsim::cmd {
namespace {

struct DemoOptions {
  int width = 64;
  int height = 48;
  std::vector<std::string> sets;
  bool ascii = false;
};

// A pinhole camera looking at the scene bounds from the front-left, above (the teapot is
// z-up, spout along +x). The box's bounding sphere is loose for the teapot, so the view
// spans 0.7 of its radius vertically (about the teapot's width across the 4:3 frame).
std::vector<Ray> pinhole_grid(const Scene& scene, int width, int height) {
  const Vec3 center = 0.5 * (scene.bounds.lo + scene.bounds.hi);
  const double radius = 0.5 * scene.bounds.diagonal();
  const double fov = 40.0 * 3.14159265358979323846 / 180.0;
  const Vec3 view = glm::normalize(Vec3(-0.6, 1.0, -0.45));
  const Vec3 eye = center - view * (0.7 * radius / std::tan(0.5 * fov));
  const Vec3 right = glm::normalize(glm::cross(view, Vec3(0.0, 0.0, 1.0)));
  const Vec3 up = glm::cross(right, view);
  const double half = std::tan(0.5 * fov);
  const double aspect = static_cast<double>(width) / height;
  std::vector<Ray> rays;
  rays.reserve(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double sx = (2.0 * (x + 0.5) / width - 1.0) * half * aspect;
      const double sy = (1.0 - 2.0 * (y + 0.5) / height) * half;
      Ray ray;
      ray.origin = eye;
      ray.direction = view + sx * right + sy * up;
      rays.push_back(ray);
    }
  }
  return rays;
}

struct BatchStats {
  std::vector<SceneHit> hits;
  RayCounters total;
  RayCounters max;
  std::int64_t hit_count = 0;
  double seconds = 0.0;
};

// One batch through the golden engine (the door every command takes to a model), each ray
// under `policy`.
BatchStats run_batch(const Scene& scene, const std::vector<Ray>& rays, const Settings& settings,
                     HitPolicy policy) {
  Settings golden = settings;
  golden.render.model = RenderModel::golden;  // the demo is the golden model's
  RenderModel used = RenderModel::golden;
  const std::unique_ptr<TraceEngine> engine =
      make_trace_engine(EngineSetup{scene, golden, "baseline", ""}, used);
  std::vector<RayQuery> batch(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) batch[i] = {rays[i], policy};
  std::vector<TraceResult> results;
  BatchStats stats;
  const auto start = std::chrono::steady_clock::now();
  engine->trace(batch, results);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats.hits.reserve(rays.size());
  for (const TraceResult& r : results) {
    const RayCounters& c = r.counters;
    stats.hits.push_back(r);
    stats.hit_count += r.hit ? 1 : 0;
    stats.total += c;
    stats.max.nodes = std::max(stats.max.nodes, c.nodes);
    stats.max.bisections = std::max(stats.max.bisections, c.bisections);
    stats.max.cp_max_depth = std::max(stats.max.cp_max_depth, c.cp_max_depth);
    stats.max.path_max_depth = std::max(stats.max.path_max_depth, c.path_max_depth);
  }
  return stats;
}

void print_ascii(const BatchStats& stats, const std::vector<Ray>& rays, int width) {
  // Shade by |cos| between the normal and the ray (normals are not flipped).
  const char* ramp = ".:-=+*#%@";
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const SceneHit& h = stats.hits[i];
    char c = ' ';
    if (h.hit) {
      const double cosine = std::abs(glm::dot(h.normal, glm::normalize(rays[i].direction)));
      c = ramp[std::min(8, static_cast<int>(cosine * 9.0))];
    }
    std::cout << c;
    if ((i + 1) % static_cast<std::size_t>(width) == 0) std::cout << '\n';
  }
}

int run_demo(const DemoOptions& o) {
  Settings settings;
  try {
    for (const std::string& s : o.sets) settings_registry().apply_assignment(settings, s);
  } catch (const InputError& e) {
    std::cerr << "rbsim: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  Scene scene;
  scene.add_shape(ShapeKind::teapot, teapot());
  const std::vector<Ray> rays = pinhole_grid(scene, o.width, o.height);
  const BatchStats s = run_batch(scene, rays, settings, settings.intersect.hit);
  const double n = static_cast<double>(rays.size());

  std::cout << fmt::format("rbsim demo: teapot ({} patches), {}x{} pinhole grid\n",
                           scene.patches.size(), o.width, o.height);
  std::cout << "settings:\n" << settings_registry().to_yaml(settings);
  std::cout << fmt::format("rays            {}\n", rays.size());
  std::cout << fmt::format("hits            {} ({:.1f}%)\n", s.hit_count, 100.0 * s.hit_count / n);
  std::cout << fmt::format("nodes/ray       mean {:.1f}  max {}\n", s.total.nodes / n, s.max.nodes);
  std::cout << fmt::format("bisections/ray  mean {:.1f}  max {}\n", s.total.bisections / n,
                           s.max.bisections);
  std::cout << fmt::format("box tests/ray   mean {:.1f}\n", s.total.box_tests / n);
  std::cout << fmt::format("leaves/ray      mean {:.2f}\n", s.total.leaves / n);
  std::cout << fmt::format("patches/ray     mean {:.2f} (host sort and early exit)\n",
                           s.total.patches_tested / n);
  std::cout << fmt::format("stack maxima    control-point {}  path {}\n", s.max.cp_max_depth,
                           s.max.path_max_depth);
  std::cout << fmt::format("resubdivisions  {}   newton fallbacks {} (rejected as misses {})\n",
                           s.total.resubdivisions, s.total.newton_fallbacks,
                           s.total.newton_rejections);
  std::cout << fmt::format("wall            {:.3f} s  ({:.0f} rays/s)\n", s.seconds,
                           n / std::max(s.seconds, 1e-9));

  // Hit policies on the same batch: `first` may report a hit behind the nearest one (its
  // leaf came first in box order); `any` needs fewer nodes (shadow rays).
  std::cout << "hit policy      hits   nodes/ray  rays/s    differs-from-nearest\n";
  BatchStats by_policy[3];
  const HitPolicy policies[] = {HitPolicy::nearest, HitPolicy::first, HitPolicy::any};
  const char* names[] = {"nearest", "first", "any"};
  for (int p = 0; p < 3; ++p) {
    by_policy[p] = policies[p] == settings.intersect.hit
                       ? s
                       : run_batch(scene, rays, settings, policies[p]);
    const BatchStats& b = by_policy[p];
    std::int64_t differs = 0;
    for (std::size_t i = 0; p > 0 && i < rays.size(); ++i) {
      const SceneHit& a = b.hits[i];
      const SceneHit& ref = by_policy[0].hits[i];
      differs += (a.hit != ref.hit || (a.hit && a.t != ref.t)) ? 1 : 0;
    }
    std::cout << fmt::format("  {:<12}  {:>5}  {:>9.1f}  {:>8.0f}  {}\n", names[p], b.hit_count,
                             b.total.nodes / n, n / std::max(b.seconds, 1e-9),
                             p == 0 ? std::string("-") : std::to_string(differs));
  }
  if (o.ascii) print_ascii(s, rays, o.width);
  return kExitOk;
}

}  // namespace

void add_demo_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<DemoOptions>();
  CLI::App* sub = app.add_subcommand("demo", "Built-in teapot ray batch with a summary");
  sub->add_option("--width", options->width, "grid width")->check(CLI::Range(1, 4096));
  sub->add_option("--height", options->height, "grid height")->check(CLI::Range(1, 4096));
  sub->add_option("--set", options->sets, "override a setting: KEY=VALUE (repeatable)");
  sub->add_flag("--ascii", options->ascii, "draw the hits as text, shaded by the normal");
  sub->callback([options, &run] { run = [options] { return run_demo(*options); }; });
}

}  // namespace rbsim::cmd
