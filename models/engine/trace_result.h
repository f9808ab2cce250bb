// The per-ray record every engine returns: the scene hit and what it cost. The golden
// engine fills the hit and the counters; the chip (models/tlm) fills the same record with
// its cycles and stack traffic, so the renderer, `rbsim rays` and the tests read one type
// whichever model traced the ray. Plain data: the hardware blocks include it without the
// engine interface.
#pragma once

#include <cstdint>

#include "golden/intersect.h"
#include "scene/query.h"

namespace rbsim {

// Per-stack figures an engine with a stack model reports (golden: zeros).
struct StackTraffic {
  std::int64_t spills = 0, fills = 0;
  std::int64_t offchip_read_bytes = 0, offchip_write_bytes = 0;
  std::int64_t stall_cycles = 0;
};

// Stack traffic adds across workers (--jobs); a merged run's figures equal one process's.
StackTraffic& operator+=(StackTraffic& a, const StackTraffic& b);
StackTraffic operator-(const StackTraffic& a, const StackTraffic& b);

// The scene hit (query.h: t, u, v, patch, point, normal not flipped toward the ray) and
// what it cost.
struct TraceResult : SceneHit {
  RayCounters counters;      // chip work of this ray
  QueryCounters query;       // host work of this ray (BVH), apart from the chip's
  std::uint64_t cycles = 0;  // simulated chip cycles of this ray, first to last operation (golden: 0)
  StackTraffic cp, path;     // stack traffic of this ray (golden: zeros)
};

}  // namespace rbsim
