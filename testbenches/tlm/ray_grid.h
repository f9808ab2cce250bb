// A pinhole grid of rays from outside a set of patches towards their centre: the ray batch
// of the whole-chip testbenches and of bench/bench_chip (so the bench's figures compare
// with docs/tlm.md's). No gtest here, so the bench can include it.
#pragma once

#include <vector>

#include "scene/query.h"

namespace rbsim::tlm {

inline std::vector<Ray> grid_rays(const std::vector<RationalPatch>& patches, int nx, int ny) {
  Scene scene;
  scene.add_shape(ShapeKind::patch, patches);
  const Vec3 c = 0.5 * (scene.bounds.lo + scene.bounds.hi);
  const Vec3 e = scene.bounds.extent();
  const Vec3 eye = c + Vec3(0.3 * e.x, -3.0 * (e.y + e.x), 0.4 * e.z);
  std::vector<Ray> rays;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Vec3 target = c + Vec3(((i + 0.5) / nx - 0.5) * 1.2 * e.x, 0.0,
                                   ((j + 0.5) / ny - 0.5) * 1.2 * e.z);
      Ray r;
      r.origin = eye;
      r.direction = target - eye;
      rays.push_back(r);
    }
  return rays;
}

}  // namespace rbsim::tlm
