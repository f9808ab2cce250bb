#include "tlm/host_driver.h"

#include "sim/unit.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rbsim::tlm {

HostDriver::HostDriver(sc_core::sc_module_name name)
    : sc_core::sc_module(name), socket("socket") {}

void HostDriver::access(::tlm::tlm_command command, std::uint64_t address, void* data,
                        std::size_t bytes, sc_core::sc_time& delay, int unit) {
  sim::PooledPayload trans;
  address += static_cast<std::uint64_t>(unit) * reg::kBankStride;
  sim::init_payload(*trans, command, address, data, bytes);
  socket->b_transport(*trans, delay);
  if (trans->is_response_error())
    throw std::runtime_error(std::string(name()) + ": host access at " +
                             std::to_string(address) + " failed: " + trans->get_response_string());
}

void HostDriver::load_patch(const RationalPatch& p, sc_core::sc_time& delay, int unit) {
  const std::size_t points = p.points.size();
  if (p.count_u + p.order_u > reg::kMaxKnots || p.count_v + p.order_v > reg::kMaxKnots ||
      points > static_cast<std::size_t>(reg::kMaxPoints))
    throw std::invalid_argument(std::string(name()) + ": patch of " + std::to_string(p.count_u) +
                                " x " + std::to_string(p.count_v) +
                                " points exceeds the register map");
  if (cache_entries_ > 0 && cached(p, unit)) return;
  const std::uint32_t shape[5] = {static_cast<std::uint32_t>(p.order_u),
                                  static_cast<std::uint32_t>(p.order_v),
                                  static_cast<std::uint32_t>(p.count_u),
                                  static_cast<std::uint32_t>(p.count_v),
                                  p.factors.empty() ? 0u : 1u};
  std::uint32_t shape_copy[5];
  std::memcpy(shape_copy, shape, sizeof shape);
  access(::tlm::TLM_WRITE_COMMAND, reg::kOrderU, shape_copy, sizeof shape_copy, delay, unit);
  // The payload's data pointer is not const: the words go through the unit's buffer.
  if (static_cast<std::size_t>(unit) >= words_.size()) words_.resize(static_cast<std::size_t>(unit) + 1);
  std::vector<double>& words = words_[static_cast<std::size_t>(unit)];
  words.assign(p.knots_u.begin(), p.knots_u.end());
  access(::tlm::TLM_WRITE_COMMAND, reg::kKnotsU, words.data(), words.size() * 8, delay, unit);
  words.assign(p.knots_v.begin(), p.knots_v.end());
  access(::tlm::TLM_WRITE_COMMAND, reg::kKnotsV, words.data(), words.size() * 8, delay, unit);
  words.clear();
  for (const HPoint& q : p.points) words.insert(words.end(), {q.x, q.y, q.z, q.w});
  access(::tlm::TLM_WRITE_COMMAND, reg::kPoints, words.data(), words.size() * 8, delay, unit);
  if (!p.factors.empty()) {
    words.assign(p.factors.begin(), p.factors.end());
    access(::tlm::TLM_WRITE_COMMAND, reg::kFactors, words.data(), words.size() * 8, delay, unit);
  }
}

namespace {
template <class T>
bool same_words(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
// Bit for bit, as the registers would hold it.
bool same_patch(const RationalPatch& a, const RationalPatch& b) {
  return a.order_u == b.order_u && a.order_v == b.order_v && a.count_u == b.count_u &&
         a.count_v == b.count_v && same_words(a.knots_u, b.knots_u) &&
         same_words(a.knots_v, b.knots_v) && same_words(a.points, b.points) &&
         same_words(a.factors, b.factors);
}
}  // namespace

bool HostDriver::cached(const RationalPatch& p, int unit) {
  const std::size_t u = static_cast<std::size_t>(unit);
  if (u >= cache_.size()) cache_.resize(u + 1);
  if (u >= cache_control_.size()) cache_control_.resize(u + 1, 0);
  std::vector<CachedPatch>& lru = cache_[u];
  const auto hit = std::find_if(lru.begin(), lru.end(),
                                [&](const CachedPatch& c) { return same_patch(c.patch, p); });
  if (hit != lru.end()) {
    std::rotate(lru.begin(), hit, hit + 1);  // now the most recently used
    cache_control_[u] = static_cast<std::uint32_t>(lru.front().entry + 1) << reg::kCacheEntryShift;
    return true;
  }
  // A miss takes a free entry, or the least recently used one's.
  int entry = static_cast<int>(lru.size());
  if (entry == cache_entries_) {
    entry = lru.back().entry;
    lru.pop_back();
  }
  lru.insert(lru.begin(), CachedPatch{p, entry});
  cache_control_[u] = (static_cast<std::uint32_t>(entry + 1) << reg::kCacheEntryShift) | reg::kCacheKeep;
  return false;
}

void HostDriver::load_ray(const Ray& r, sc_core::sc_time& delay, int unit, bool with_cone) {
  // CONE lies right below RAY: with the cone, one burst from CONE.
  double words[10] = {r.cone_width,   r.cone_spread,  r.origin.x, r.origin.y,
                      r.origin.z,     r.direction.x,  r.direction.y,
                      r.direction.z,  r.t_min,        r.t_max};
  static_assert(reg::kCone + 16 == reg::kRay, "CONE is the 16 bytes below RAY");
  if (with_cone) {
    access(::tlm::TLM_WRITE_COMMAND, reg::kCone, words, sizeof words, delay, unit);
  } else {
    access(::tlm::TLM_WRITE_COMMAND, reg::kRay, words + 2, sizeof words - 16, delay, unit);
  }
}

void HostDriver::start(sc_core::sc_time& delay, int unit, bool with_cone) {
  std::uint32_t control = with_cone ? 3u : 1u;
  const std::size_t u = static_cast<std::size_t>(unit);
  if (u < cache_control_.size()) {
    control |= cache_control_[u];
    cache_control_[u] = 0;
  }
  access(::tlm::TLM_WRITE_COMMAND, reg::kControl, &control, sizeof control, delay, unit);
}

std::uint32_t HostDriver::status(sc_core::sc_time& delay, int unit) {
  std::uint32_t s = 0;
  access(::tlm::TLM_READ_COMMAND, reg::kStatus, &s, sizeof s, delay, unit);
  return s;
}

HostResult HostDriver::read_result(sc_core::sc_time& delay, int unit) {
  std::uint8_t block[reg::kCounters + 40 - reg::kResult];
  access(::tlm::TLM_READ_COMMAND, reg::kResult, block, sizeof block, delay, unit);
  HostResult r;
  std::uint64_t hit = 0;
  std::memcpy(&hit, block, 8);
  r.hit = hit != 0;
  std::memcpy(&r.t, block + 8, 8);
  std::memcpy(&r.u, block + 16, 8);
  std::memcpy(&r.v, block + 24, 8);
  std::memcpy(r.counters.data(), block + (reg::kCounters - reg::kResult), 40);
  return r;
}

}  // namespace rbsim::tlm
