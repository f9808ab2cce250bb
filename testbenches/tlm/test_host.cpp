// HostInterface and HostDriver: the register map round-trips a patch and a ray bit for
// bit, bus time follows ceil(bytes / bus_bytes) * access_cycles, and read-only or
// unmapped accesses fail. Each TEST elaborates one HostBench.
#include <cstring>
#include <memory>

#include <gtest/gtest.h>
#include <systemc>

#include "tlm/host_driver.h"
#include "tlm/host_interface.h"
#include "golden/teaset.h"

namespace rbsim::tlm {
namespace {

const sc_core::sc_time kPeriod(50.0, sc_core::SC_NS);

struct HostBench : sc_core::sc_module {
  HostDriver driver{"driver"};
  HostInterface registers;
  HostBench(sc_core::sc_module_name name, const HostInterfaceParams& p)
      : sc_core::sc_module(name), registers("registers", p, kPeriod) {
    driver.socket.bind(registers.socket);
  }
};

std::unique_ptr<HostBench> elaborate() {
  HostInterfaceParams p;
  p.bus_bytes = 4;
  p.access_cycles = 2;
  auto bench = std::make_unique<HostBench>("bench", p);
  sc_core::sc_start(sc_core::SC_ZERO_TIME);
  return bench;
}

std::int64_t cycles_of(const sc_core::sc_time& t) {
  return static_cast<std::int64_t>(t / kPeriod + 0.5);
}

TEST(HostInterface, PatchAndRayRoundTripWithBusTiming) {
  auto bench = elaborate();
  const RationalPatch patch = teapot()[7];
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  bench->driver.load_patch(patch, delay);
  // 4-byte beats, 2 cycles each: shape 20 B (5 beats), knots 2 x 64 B (16 beats each),
  // 16 points x 32 B (128 beats).
  EXPECT_EQ(cycles_of(delay), 2 * (5 + 16 + 16 + 128));
  const RationalPatch back = bench->registers.patch();
  EXPECT_EQ(back.order_u, patch.order_u);
  EXPECT_EQ(back.count_v, patch.count_v);
  EXPECT_EQ(back.knots_u, patch.knots_u);
  EXPECT_EQ(back.knots_v, patch.knots_v);
  ASSERT_EQ(back.points.size(), patch.points.size());
  EXPECT_EQ(std::memcmp(back.points.data(), patch.points.data(), patch.points.size() * sizeof(HPoint)), 0);
  EXPECT_TRUE(back.factors.empty());

  Ray ray;
  ray.origin = Vec3(0.1, -7.25, 1e-300);
  ray.direction = Vec3(-0.0, 1.0, 0.3);
  ray.t_max = 42.0;
  delay = sc_core::SC_ZERO_TIME;
  bench->driver.load_ray(ray, delay);
  EXPECT_EQ(cycles_of(delay), 2 * 16);
  const Ray r = bench->registers.ray();
  EXPECT_EQ(std::memcmp(&r.origin, &ray.origin, sizeof r.origin), 0);
  EXPECT_EQ(std::memcmp(&r.direction, &ray.direction, sizeof r.direction), 0);
  EXPECT_EQ(r.t_max, 42.0);

  EXPECT_FALSE(bench->registers.start_pending());
  bench->driver.start(delay);
  EXPECT_TRUE(bench->registers.start_pending());
  const sim::stats::Group& g = bench->registers.stats();
  EXPECT_EQ(g.scalar("writes"), 4 + 1 + 1);
  EXPECT_EQ(g.scalar("bytes_written"), 20 + 64 + 64 + 512 + 64 + 4);
}

// The Controller's register check: holds_patch is patch() compared bit for bit, without
// decoding; one flipped bit, a sign of zero, a shape field or the factor flag differs.
TEST(HostInterface, HoldsPatchIsTheBitForBitComparison) {
  auto bench = elaborate();
  RationalPatch patch = teapot()[7];
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  bench->driver.load_patch(patch, delay);
  EXPECT_TRUE(bench->registers.holds_patch(patch));
  RationalPatch other = patch;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &other.points[5].y, 8);
  bits ^= 1u;
  std::memcpy(&other.points[5].y, &bits, 8);
  EXPECT_FALSE(bench->registers.holds_patch(other));
  other = patch;
  other.knots_v.back() = -other.knots_v.back();
  EXPECT_FALSE(bench->registers.holds_patch(other));
  other = patch;
  other.factors.assign(other.points.size(), 1.0);  // same values, but a factor register set
  EXPECT_FALSE(bench->registers.holds_patch(other));
  other = patch;
  other.order_u = 3;
  EXPECT_FALSE(bench->registers.holds_patch(other));
  // Zero is loaded as +0.0 in the teapot's first knot; -0.0 compares equal but is not the
  // same bits.
  ASSERT_EQ(patch.knots_u.front(), 0.0);
  other = patch;
  other.knots_u.front() = -0.0;
  EXPECT_FALSE(bench->registers.holds_patch(other));
}

// skip.adaptive_depth's ray cone: written to CONE with RAY in one burst (16 bytes, 4 beats
// more) and valid for the chip only when the start says so (CONTROL bit 1); a later start
// without it means a ray without a cone, whatever CONE still holds.
TEST(HostInterface, ConeRegistersAreTheRaysWhenTheStartSaysSo) {
  auto bench = elaborate();
  Ray ray;
  ray.direction = Vec3(0.0, 1.0, 0.0);
  ray.cone_width = 1e-3;
  ray.cone_spread = 0.0021816615649929;
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  bench->driver.load_ray(ray, delay, 0, true);
  EXPECT_EQ(cycles_of(delay), 2 * (16 + 4));
  bench->driver.start(delay, 0, true);
  Ray r = bench->registers.ray();
  EXPECT_EQ(std::memcmp(&r.cone_width, &ray.cone_width, sizeof r.cone_width), 0);
  EXPECT_EQ(std::memcmp(&r.cone_spread, &ray.cone_spread, sizeof r.cone_spread), 0);
  bench->registers.clear_start();
  // The next pair's ray has no cone: RAY only, a plain start.
  delay = sc_core::SC_ZERO_TIME;
  bench->driver.load_ray(Ray{}, delay);
  EXPECT_EQ(cycles_of(delay), 2 * 16);
  bench->driver.start(delay);
  r = bench->registers.ray();
  EXPECT_EQ(r.cone_width, 0.0);
  EXPECT_EQ(r.cone_spread, 0.0);
  EXPECT_TRUE(bench->registers.start_pending());
  EXPECT_EQ(bench->registers.stats().scalar("bytes_written"), 80 + 4 + 64 + 4);
  EXPECT_EQ(bench->registers.stats().scalar("writes"), 4);
}

TEST(HostInterface, ResultRegistersAndStatus) {
  auto bench = elaborate();
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  EXPECT_EQ(bench->driver.status(delay), 0u);
  bench->registers.set_busy(true);
  EXPECT_EQ(bench->driver.status(delay), 1u);
  bench->registers.set_result(true, 2.5, 0.25, 0.75, {11, 1, 45, 33, 1234});
  EXPECT_EQ(bench->driver.status(delay), 0x6u);  // done, hit
  delay = sc_core::SC_ZERO_TIME;
  const HostResult r = bench->driver.read_result(delay);
  EXPECT_EQ(cycles_of(delay), 2 * 18);  // 72 bytes
  EXPECT_TRUE(r.hit);
  EXPECT_EQ(r.t, 2.5);
  EXPECT_EQ(r.u, 0.25);
  EXPECT_EQ(r.v, 0.75);
  EXPECT_EQ(r.counters[2], 45u);
  EXPECT_EQ(r.counters[4], 1234u);
}

TEST(HostInterface, ReadOnlyUnmappedAndOversizedAccessesFail) {
  auto bench = elaborate();
  RationalPatch big = teapot()[0];
  big.count_u = 20;
  big.count_v = 20;  // 400 points > 256
  big.points.resize(400);
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  EXPECT_THROW(bench->driver.load_patch(big, delay), std::invalid_argument);
  EXPECT_EQ(bench->registers.stats().scalar("writes"), 0);
  // Status and result are the chip's: a host write is a command error.
  ::tlm::tlm_generic_payload trans;
  std::uint32_t word = 7;
  trans.set_command(::tlm::TLM_WRITE_COMMAND);
  trans.set_data_ptr(reinterpret_cast<unsigned char*>(&word));
  trans.set_data_length(4);
  trans.set_streaming_width(4);
  for (std::uint64_t address : {reg::kStatus, reg::kResult + 8, reg::kId}) {
    trans.set_address(address);
    trans.set_response_status(::tlm::TLM_INCOMPLETE_RESPONSE);
    bench->driver.socket->b_transport(trans, delay);
    EXPECT_EQ(trans.get_response_status(), ::tlm::TLM_COMMAND_ERROR_RESPONSE) << address;
  }
  trans.set_address(reg::kSize - 2);
  bench->driver.socket->b_transport(trans, delay);
  EXPECT_EQ(trans.get_response_status(), ::tlm::TLM_ADDRESS_ERROR_RESPONSE);
  EXPECT_EQ(bench->registers.stats().scalar("errors"), 4);
  EXPECT_EQ(delay, sc_core::SC_ZERO_TIME);
}

}  // namespace
}  // namespace rbsim::tlm
