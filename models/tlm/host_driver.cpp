#include "tlm/host_driver.h"

#include "sim/unit.h"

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
