// Random rays aimed at a set of patches, shared by the intersect testbenches.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "golden/box.h"
#include "golden/intersect.h"
#include "golden/patch.h"
#include "golden/ray.h"

namespace rbsim::testing {

inline Box box_of_all(const std::vector<RationalPatch>& patches) {
  Box all = box_of(patches.front());
  for (const RationalPatch& p : patches) {
    const Box b = box_of(p);
    all.lo = glm::min(all.lo, b.lo);
    all.hi = glm::max(all.hi, b.hi);
  }
  return all;
}

// Origin on a sphere of 2x the scene's diagonal around its centre; direction towards a
// uniform point of the scene box grown by `grow` (a fraction of the diagonal), so that
// most rays hit and some graze or miss. Directions are not normalized (t in units of |d|).
class RaySampler {
 public:
  RaySampler(const Box& scene, unsigned seed, double grow = 0.1)
      : scene_(scene), rng_(seed), grow_(grow) {}

  Ray next() {
    const Vec3 centre = 0.5 * (scene_.lo + scene_.hi);
    const double size = scene_.diagonal();
    std::normal_distribution<double> n(0.0, 1.0);
    Vec3 dir(n(rng_), n(rng_), n(rng_));
    dir /= std::sqrt(glm::dot(dir, dir));
    Ray ray;
    ray.origin = centre + 2.0 * size * dir;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Vec3 lo = scene_.lo - grow_ * size;
    const Vec3 hi = scene_.hi + grow_ * size;
    const Vec3 target(lo.x + u(rng_) * (hi.x - lo.x), lo.y + u(rng_) * (hi.y - lo.y),
                      lo.z + u(rng_) * (hi.z - lo.z));
    ray.direction = (target - ray.origin) * (0.5 + u(rng_));
    return ray;
  }

  std::mt19937_64& rng() { return rng_; }

 private:
  Box scene_;
  std::mt19937_64 rng_;
  double grow_;
};

// Nearest hit over patches (a scene query reduced to the golden algorithm).
inline PatchHit nearest_over(const std::vector<RationalPatch>& patches, const Ray& ray,
                             const IntersectParams& params, RayCounters& counters,
                             int* patch_index = nullptr) {
  PatchHit best;
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const PatchHit h = intersect_patch(patches[i], ray, params, counters);
    if (h.hit && (!best.hit || h.t < best.t)) {
      best = h;
      if (patch_index != nullptr) *patch_index = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace rbsim::testing
