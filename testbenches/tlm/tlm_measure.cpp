// Measures the chip (LT or AT, N intersection units) against the golden scene query on a
// pinhole grid: cycles per ray, simulated elapsed cycles (all units), wall time of both.
// Not a test (timings are not assertions); docs/tlm.md quotes it.
//   tlm_measure ARCH [NX=64] [teapot|sphere] [lt|at] [UNITS=1]
//   (NX x 3/4 NX rays, configs/arch/ARCH.yaml)
#include <chrono>
#include <cstdio>
#include <string>
#include "chip/chip_session.h"
#include "scene/query.h"
#include "golden/teaset.h"
#include "golden/shapes.h"
using namespace rbsim;
int sc_main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "baseline";
  const int nx = argc > 2 ? std::stoi(argv[2]) : 64, ny = nx * 3 / 4;
  const std::string shape = argc > 3 ? argv[3] : "teapot";
  const std::string mode_name = argc > 4 ? argv[4] : "lt";
  const auto mode = mode_name == "at" ? rbsim::tlm::TimingMode::at : rbsim::tlm::TimingMode::lt;
  std::vector<RationalPatch> patches = shape == "teapot" ? teapot() : make_sphere(Vec3(0.0), 1.0);
  Scene scene; scene.add_shape(ShapeKind::patch, patches);
  const Vec3 c = 0.5 * (scene.bounds.lo + scene.bounds.hi), e = scene.bounds.extent();
  const Vec3 eye = c + Vec3(0.3 * e.x, -3.0 * (e.y + e.x), 0.4 * e.z);
  std::vector<Ray> rays;
  for (int j = 0; j < ny; ++j) for (int i = 0; i < nx; ++i) {
    Ray r; r.origin = eye;
    r.direction = c + Vec3(((i + 0.5) / nx - 0.5) * 1.2 * e.x, 0.0, ((j + 0.5) / ny - 0.5) * 1.2 * e.z) - eye;
    rays.push_back(r);
  }
  IntersectParams params;
  if (name == "classic_oslo") params.subdivision.oslo = OsloVariant::classic;
  auto t0 = std::chrono::steady_clock::now();
  int hits = 0;
  for (const Ray& r : rays) { RayCounters k; hits += intersect_scene(scene, r, params, k).hit; }
  auto t1 = std::chrono::steady_clock::now();
  auto arch = rbsim::tlm::load_arch_params(std::string(RBSIM_SOURCE_DIR) + "/configs/arch/" + name + ".yaml");
  if (argc > 5) arch.intersection_units = std::stoi(argv[5]);
  const auto chip = rbsim::tlm::run_chip(patches, rays, params, arch, mode, "");
  const double elapsed = sc_core::sc_time_stamp().to_seconds() * arch.clock_mhz * 1e6;
  auto t2 = std::chrono::steady_clock::now();
  double cyc = 0, maxc = 0; long nodes = 0;
  for (auto& r : chip) { cyc += r.cycles; maxc = std::max(maxc, (double)r.cycles); nodes += r.counters.nodes; }
  const double g = std::chrono::duration<double>(t1 - t0).count(), s = std::chrono::duration<double>(t2 - t1).count();
  std::printf("%s %s %s x%d: %zu rays, %d hits, %ld nodes; golden %.3f s (%.0f rays/s), chip %.3f s (%.0f rays/s, %.1fx); mean %.0f cycles/ray, max %.0f, %.1f us/ray at %.0f MHz; elapsed %.0f cycles, %.0f simulated cycles per host second\n",
    name.c_str(), shape.c_str(), mode_name.c_str(), arch.intersection_units, rays.size(), hits, nodes, g, rays.size() / g, s, rays.size() / s, s / g, cyc / rays.size(), maxc, cyc / rays.size() / arch.clock_mhz, arch.clock_mhz, elapsed, elapsed / s);
  return 0;
}
