// Wall time of the golden model against the SystemC chip on the same teapot rays (goal:
// lt within 1.5x of golden). One process holds one ChipSession (SystemC elaborates
// once), and every iteration runs the whole ray batch through it again, so BM_Golden and
// BM_Chip of one run are side by side under the same machine load; the chip's model is
// --model=lt|at (default lt). tools/bench-chip runs lt and at back to back and prints the
// ratios. Counters: rays/s, and for the chip simulated cycles per host second.
//
// The rays are docs/tlm.md's measurement: a 64 x 48 pinhole grid at the teapot (3072 rays),
// default IntersectParams (depth 12, nearest, Newton), baseline architecture.
#include <systemc>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "chip/chip_engine.h"
#include "chip/chip_session.h"
#include "scene/query.h"
#include "ray_grid.h"
#include "golden/teaset.h"

namespace rbsim::tlm {
namespace {

const Scene& teapot_scene() {
  static const Scene scene = [] {
    Scene s;
    s.add_shape(ShapeKind::patch, teapot());
    return s;
  }();
  return scene;
}

// The whole-chip testbenches' grid, so the figures compare with docs/tlm.md's.
const std::vector<Ray>& teapot_rays() {
  static const std::vector<Ray> rays = grid_rays(teapot(), 64, 48);
  return rays;
}

TimingMode g_mode = TimingMode::lt;
std::string g_arch = "baseline";

void BM_Golden(benchmark::State& state) {
  const Scene& scene = teapot_scene();
  const std::vector<Ray>& rays = teapot_rays();
  const IntersectParams params;
  std::int64_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const Ray& ray : rays) {
      RayCounters counters;
      hits += intersect_scene(scene, ray, params, counters).hit ? 1 : 0;
    }
    benchmark::DoNotOptimize(hits);
  }
  state.counters["rays/s"] = benchmark::Counter(
      static_cast<double>(rays.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["hits"] = static_cast<double>(hits);
}

void BM_Chip(benchmark::State& state) {
  const std::vector<Ray>& rays = teapot_rays();
  static ChipSession session(teapot_scene(), IntersectParams{}, resolve_arch(g_arch), g_mode);
  std::vector<TraceResult> results;
  std::uint64_t cycles = 0;
  std::int64_t hits = 0;
  for (auto _ : state) {
    const std::uint64_t before = session.cycles();
    session.run(rays, {}, results);
    cycles += session.cycles() - before;
    benchmark::DoNotOptimize(results.data());
  }
  for (const TraceResult& r : results) hits += r.hit ? 1 : 0;
  state.SetLabel(to_string(g_mode));
  state.counters["rays/s"] = benchmark::Counter(
      static_cast<double>(rays.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cycles/s"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
  state.counters["cycles/ray"] =
      static_cast<double>(cycles) / static_cast<double>(state.iterations() * rays.size());
  state.counters["hits"] = static_cast<double>(hits);
}

BENCHMARK(BM_Golden)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Chip)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace rbsim::tlm

int sc_main(int argc, char* argv[]) {
  // Our flags first (--model=lt|at, --arch=NAME|FILE); the rest are Google Benchmark's.
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--model=", 0) == 0)
      rbsim::tlm::g_mode = a.substr(8) == "at" ? rbsim::tlm::TimingMode::at : rbsim::tlm::TimingMode::lt;
    else if (a.rfind("--arch=", 0) == 0)
      rbsim::tlm::g_arch = a.substr(7);
    else
      args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
