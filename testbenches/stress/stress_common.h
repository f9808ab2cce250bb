// Shared pieces of the numerical stress suite: the number formats every
// test runs in, ray generators with a known answer, and the checks every output must pass.
//
// Formats are selected through the settings registry (`arith.*` keys), exactly as a user
// would, so a format whose keys are not registered yet is skipped with a message instead
// of failing to compile.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <optional>
#include <ostream>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "golden/box.h"
#include "golden/intersect.h"
#include "golden/patch.h"
#include "scene/query.h"
#include "golden/ray.h"
#include "scene/settings.h"

namespace rbsim::stress {

// One datapath number format of the suite: its name (a gtest parameter name) and the
// `--set` assignments that select it.
struct FormatCase {
  std::string name;
  std::vector<std::pair<std::string, std::string>> keys;
};

// fp64 is the reference; fp32 runs with the stage-division remedy and with unit knots
// ("fp32 and fixed with the remedy included"); fixed with both remedies and with
// stage division alone (its root-parameter knot differences, 2^-depth, keep few bits: the
// box margin grows with 1/f for it, format_box_margin; HoleRepro in test_holes.cpp).
inline std::vector<FormatCase> stress_formats() {
  return {
      {"fp64", {}},
      {"fp32_stage", {{"arith.format", "fp32"}, {"arith.remedy", "stage_division"}}},
      {"fp32_unit", {{"arith.format", "fp32"}, {"arith.remedy", "unit_knots"}}},
      {"fixed_both", {{"arith.format", "fixed"}, {"arith.remedy", "both"}}},
      {"fixed_stage", {{"arith.format", "fixed"}, {"arith.remedy", "stage_division"}}},
  };
}

inline std::string format_name(const ::testing::TestParamInfo<FormatCase>& info) {
  return info.param.name;
}

// gtest prints the parameter into the ctest name (gtest_discover_tests): its name, not the
// object's bytes (pointers, so the names changed from build to build).
inline void PrintTo(const FormatCase& f, std::ostream* os) { *os << f.name; }

// The fast settings of the hole tests: moderate depth, box leaf estimate, first hit.
inline Settings fast_settings() {
  Settings s;
  s.intersect.max_depth = 10;
  s.intersect.leaf = LeafEstimate::box;
  s.intersect.hit = HitPolicy::first;
  return s;
}

// Applies a format's keys to `settings`; returns the reason when a key is not registered
// (the format has not landed) so the caller can GTEST_SKIP with it.
inline std::optional<std::string> apply_format(const FormatCase& format, Settings& settings) {
  const SettingRegistry& registry = settings_registry();
  for (const auto& [key, value] : format.keys) {
    if (registry.find(key) == nullptr) {
      return "format " + format.name + ": key " + key + " is not registered yet";
    }
    try {
      registry.set(settings, key, value);
    } catch (const SettingError& e) {
      return "format " + format.name + ": " + key + "=" + value + " not accepted yet (" +
             e.what() + ")";
    }
  }
  return std::nullopt;
}

#define RBSIM_STRESS_SETTINGS(var, base)                                   \
  Settings var = (base);                                                   \
  if (auto why = ::rbsim::stress::apply_format(GetParam(), var)) {         \
    GTEST_SKIP() << *why;                                                  \
  }

inline bool finite3(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Pass criterion 1: no NaN or Inf in any output of a hit (t, parameters, leaf box).
inline bool finite_hit(const PatchHit& h) {
  if (!h.hit) return true;
  return std::isfinite(h.t) && std::isfinite(h.u) && std::isfinite(h.v) &&
         finite3(h.leaf_box.lo) && finite3(h.leaf_box.hi);
}
inline bool finite_hit(const SceneHit& h) {
  if (!h.hit) return true;
  return std::isfinite(h.t) && std::isfinite(h.u) && std::isfinite(h.v) && finite3(h.point) &&
         finite3(h.normal);
}

inline Vec3 unit_vector(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 d(n(rng), n(rng), n(rng));
  return d / std::sqrt(glm::dot(d, d));
}

// The suite's ray counts are the (10^6 per format); RBSIM_STRESS_FRACTION=f (a
// development aid) runs a fraction 1/f of them and then fails the count check on purpose.
inline long scaled_ray_count(long n) {
  const char* f = std::getenv("RBSIM_STRESS_FRACTION");
  const long div = f == nullptr ? 1 : std::max(1L, std::atol(f));
  return std::max(1L, n / div);
}

// Runs body(i, rng) for i in [0, n) on two threads (the golden model is thread-safe: its
// workspace is thread_local), each with its own deterministic generator.
inline void parallel_rays(long n, unsigned seed,
                          const std::function<void(long, std::mt19937_64&)>& body) {
  const int threads = 2;
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) {
    pool.emplace_back([&, k] {
      std::mt19937_64 rng(seed * 7919u + static_cast<unsigned>(k));
      for (long i = k; i < n; i += threads) body(i, rng);
    });
  }
  for (std::thread& t : pool) t.join();
}

// Largest box diagonal of any subpatch `depth` levels below `patches` (measured at a
// coarse level and halved per further level, times 2 for the not yet linear coarse level,
// as in testbenches/golden/intersect/test_accuracy.cpp). The box leaf estimate is within
// one leaf diagonal of the exact hit: its t_near is that of a leaf box holding the hit.
double leaf_diagonal(const std::vector<RationalPatch>& patches, int depth);

}  // namespace rbsim::stress
