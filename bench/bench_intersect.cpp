// Rays per second of the golden subdivide-and-intersect (nearest hit, Newton leaves) on the
// teapot (all 32 patches per ray, nearest over patches) and a sphere, for max_depth 8, 12,
// 16, Fig. 3 recursive vs Fig. 4 staged, and the classic (Fig. 5) vs modified (Fig. 6)
// Oslo kernels. Counters report the per-ray work (test_intersect's IntersectAllocation
// asserts that this loop allocates nothing in steady state).
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "golden/intersect.h"
#include "golden/shapes.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

enum Scene { kTeapot = 0, kSphere = 1 };

const std::vector<RationalPatch>& scene_patches(int scene) {
  static const std::vector<RationalPatch> teapot_patches = teapot();
  static const std::vector<RationalPatch> sphere_patches = make_sphere(Vec3(0.0), 1.0);
  return scene == kTeapot ? teapot_patches : sphere_patches;
}

// Rays from a sphere around the scene towards uniform points of its box (fixed seed, so
// every configuration traces the same rays).
std::vector<Ray> scene_rays(const std::vector<RationalPatch>& patches, int count) {
  Box all = box_of(patches.front());
  for (const RationalPatch& p : patches) {
    const Box b = box_of(p);
    all.lo = glm::min(all.lo, b.lo);
    all.hi = glm::max(all.hi, b.hi);
  }
  const Vec3 centre = 0.5 * (all.lo + all.hi);
  const double size = all.diagonal();
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    Vec3 dir(n(rng), n(rng), n(rng));
    dir /= std::sqrt(glm::dot(dir, dir));
    Ray ray;
    ray.origin = centre + 2.0 * size * dir;
    const Vec3 target(all.lo.x + u(rng) * (all.hi.x - all.lo.x),
                      all.lo.y + u(rng) * (all.hi.y - all.lo.y),
                      all.lo.z + u(rng) * (all.hi.z - all.lo.z));
    ray.direction = target - ray.origin;
    rays.push_back(ray);
  }
  return rays;
}

// Args: scene, max_depth, algorithm (0 recursive, 1 staged), oslo (0 classic, 1 modified).
void BM_Intersect(benchmark::State& state) {
  const auto& patches = scene_patches(static_cast<int>(state.range(0)));
  IntersectParams params;
  params.max_depth = static_cast<int>(state.range(1));
  params.algorithm = state.range(2) == 0 ? Traversal::recursive : Traversal::staged;
  params.subdivision.oslo = state.range(3) == 0 ? OsloVariant::classic : OsloVariant::modified;
  params.hit = HitPolicy::nearest;
  params.leaf = LeafEstimate::newton;
  const std::vector<Ray> rays = scene_rays(patches, 1024);

  RayCounters counters;
  auto trace = [&](const Ray& ray) { return nearest_patch_hit(patches, ray, params, counters); };
  for (const Ray& ray : rays) trace(ray);  // warm the workspaces
  counters = RayCounters{};
  std::size_t next = 0;
  long hits = 0;
  for (auto _ : state) {
    const PatchHit h = trace(rays[next]);
    benchmark::DoNotOptimize(h);
    hits += h.hit;
    next = (next + 1) % rays.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["hit_rate"] = static_cast<double>(hits) / n;
  state.counters["nodes/ray"] = static_cast<double>(counters.nodes) / n;
  state.counters["leaves/ray"] = static_cast<double>(counters.leaves) / n;
  state.counters["resub/ray"] = static_cast<double>(counters.resubdivisions) / n;
}

void configurations(benchmark::internal::Benchmark* b) {
  b->ArgNames({"scene", "depth", "staged", "modified"});
  for (int scene : {kTeapot, kSphere}) {
    for (int depth : {8, 12, 16}) {
      for (int staged : {0, 1}) {
        for (int modified : {0, 1}) b->Args({scene, depth, staged, modified});
      }
    }
  }
}

BENCHMARK(BM_Intersect)->Apply(configurations)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rbsim

BENCHMARK_MAIN();
