// Scene build and frame time against patch count: loads a scene file (YAML parse, the
// shape builders, root boxes), splits it to the baseline's 5 x 5 registers as a run does,
// builds the host BVH once, then traces a W x H frame of primary rays through the golden
// scene query. Prints one JSON line:
//   {"patches_in", "patches" (after the split), "load_s", "fit_s", "bvh_s", "ready_s",
//    "peak_rss_mib", "bvh_nodes", "frame_s", "candidates_per_ray", "bvh_nodes_per_ray"}
// No timing is asserted anywhere (the machine is shared): tools/bench-scene tabulates it.
//   bench_scene SCENE.yaml [WIDTH HEIGHT] [CAMERA_X CAMERA_Y CAMERA_Z]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <glm/geometric.hpp>

#include "scene/chip_fit.h"
#include "scene/input_error.h"
#include "scene/scene.h"

using namespace rbsim;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 4 && argc != 7) {
    std::fprintf(stderr, "usage: bench_scene SCENE.yaml [WIDTH HEIGHT] [CAM_X CAM_Y CAM_Z]\n");
    return 2;
  }
  try {
    const int width = argc >= 4 ? std::atoi(argv[2]) : 64;
    const int height = argc >= 4 ? std::atoi(argv[3]) : 48;
    const auto t0 = std::chrono::steady_clock::now();
    Scene scene = load_scene(argv[1]);
    const double load_s = seconds_since(t0);
    // The run's split to the baseline registers (chip_fit.h), as `rbsim run` does.
    const auto tf = std::chrono::steady_clock::now();
    const FitReport fit = fit_scene_to_chip(scene, ChipLimits{}, argv[1]);
    const double fit_s = seconds_since(tf);
    const auto t1 = std::chrono::steady_clock::now();
    const Bvh& bvh = scene.bvh();
    const double bvh_s = seconds_since(t1);

    // A pinhole looking at the scene's centre from outside its box (or from the given
    // point), the frame spanning the box.
    const Vec3 centre = 0.5 * (scene.bounds.lo + scene.bounds.hi);
    const double diag = scene.bounds.diagonal();
    const Vec3 eye = argc == 7 ? Vec3(std::atof(argv[4]), std::atof(argv[5]), std::atof(argv[6]))
                               : centre + Vec3(0.3, -1.0, 0.6) * diag;
    const Vec3 forward = glm::normalize(centre - eye);
    const Vec3 right = glm::normalize(glm::cross(forward, Vec3(0.0, 0.0, 1.0)));
    const Vec3 up = glm::cross(right, forward);
    const double half = 0.5 * diag / glm::length(centre - eye);
    IntersectParams params;
    QueryCounters query;
    RayCounters counters;
    const auto t2 = std::chrono::steady_clock::now();
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        Ray ray;
        ray.origin = eye;
        const double sx = (2.0 * (x + 0.5) / width - 1.0) * half;
        const double sy = (1.0 - 2.0 * (y + 0.5) / height) * half * height / width;
        ray.direction = glm::normalize(forward + sx * right + sy * up);
        intersect_scene(scene, ray, params, counters,
                        [&](int p, const Ray& r, RayCounters& c) {
                          return intersect_patch(scene.patches[static_cast<std::size_t>(p)], r,
                                                 params, c);
                        },
                        QueryOptions{}, &query);
      }
    }
    const double frame_s = seconds_since(t2);
    const double rays = static_cast<double>(width) * height;
    std::printf(
        "{\"patches_in\": %d, \"patches\": %zu, \"load_s\": %.4f, \"fit_s\": %.4f, "
        "\"bvh_s\": %.4f, \"ready_s\": %.4f, "
        "\"peak_rss_mib\": %.1f, \"bvh_nodes\": %zu, \"frame_s\": %.4f, "
        "\"candidates_per_ray\": %.3f, \"bvh_nodes_per_ray\": %.3f}\n",
        fit.patches_in, scene.patches.size(), load_s, fit_s, bvh_s, load_s + fit_s + bvh_s,
        peak_rss_mib(), bvh.nodes.size(),
        frame_s, static_cast<double>(query.candidates) / rays,
        static_cast<double>(query.bvh_nodes) / rays);
  } catch (const InputError& e) {
    std::fprintf(stderr, "rbsim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_scene: %s\n", e.what());
    return 1;
  }
  return 0;
}
