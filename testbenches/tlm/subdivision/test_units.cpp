// The SubdivisionUnit and its units against the golden kernels: outputs bit-identical,
// latencies equal to the datapath schedule and the unit parameters. Each TEST elaborates
// one UnitBench.
#include <array>
#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>

#include <gtest/gtest.h>
#include <systemc>

#include "sim/direct_target.h"
#include "datapath/schedule.h"
#include "tlm/subdivision/subdivision_unit.h"
#include "golden/teaset.h"
#include "sim/unit.h"

namespace rbsim::tlm {
namespace {

struct UnitBench : sc_core::sc_module {
  SubdivisionUnit unit;
  sim::UnitSocket<UnitBench> socket{"socket"};
  UnitBench(sc_core::sc_module_name name, const SubdivisionUnitParams& p)
      : sc_core::sc_module(name), unit("subdivision", p, sc_core::sc_time(50.0, sc_core::SC_NS)) {
    socket.bind(unit.target);
  }
};

const sc_core::sc_time kPeriod(50.0, sc_core::SC_NS);  // 20 MHz

// UnitSocket's own rules, against a target that does what the test says with each request.
struct ProbeTarget : sc_core::sc_module, sim::DirectTarget {
  sim::DirectTargetSocket target{"target"};
  std::function<void(::tlm::tlm_generic_payload&)> on_request;
  explicit ProbeTarget(sc_core::sc_module_name name) : sc_core::sc_module(name) {
    target.bind(*this);
  }
  void b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time&) override {
    on_request(trans);
  }
};

struct SocketBench : sc_core::sc_module {
  ProbeTarget probe{"probe"};
  sim::UnitSocket<SocketBench> socket{"socket"};
  explicit SocketBench(sc_core::sc_module_name name) : sc_core::sc_module(name) {
    socket.bind(probe.target);
  }
};

TEST(UnitSocket, OneRequestAtATimeAndFreeAgainAfterAnyEnd) {
  SocketBench bench("bench");
  sc_core::sc_start(sc_core::SC_ZERO_TIME);
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  int request = 7;
  const auto ok = [](::tlm::tlm_generic_payload& t) { t.set_response_status(::tlm::TLM_OK_RESPONSE); };
  // The payload carries the request itself.
  bench.probe.on_request = [&](::tlm::tlm_generic_payload& t) {
    EXPECT_EQ(t.get_data_ptr(), reinterpret_cast<unsigned char*>(&request));
    EXPECT_EQ(t.get_data_length(), sizeof request);
    EXPECT_EQ(t.get_command(), ::tlm::TLM_WRITE_COMMAND);
    ok(t);
  };
  EXPECT_NO_THROW(sim::transport(bench.socket, request, delay));
  // An error response is an exception naming the socket; the socket is free afterwards.
  bench.probe.on_request = [](::tlm::tlm_generic_payload& t) {
    t.set_response_status(::tlm::TLM_GENERIC_ERROR_RESPONSE);
  };
  EXPECT_THROW(sim::transport(bench.socket, request, delay), std::runtime_error);
  bench.probe.on_request = ok;
  EXPECT_NO_THROW(sim::transport(bench.socket, request, delay));
  // So it is after a target that throws.
  bench.probe.on_request = [](::tlm::tlm_generic_payload&) { throw std::logic_error("unit"); };
  EXPECT_THROW(sim::transport(bench.socket, request, delay), std::logic_error);
  bench.probe.on_request = ok;
  EXPECT_NO_THROW(sim::transport(bench.socket, request, delay));
  // A request on the socket while one is in flight is refused (the payload is shared).
  bool refused = false;
  bench.probe.on_request = [&](::tlm::tlm_generic_payload& t) {
    int inner = 0;
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    try {  // refused before it reaches the target
      sim::transport(bench.socket, inner, d);
    } catch (const std::logic_error&) {
      refused = true;
    }
    ok(t);
  };
  EXPECT_NO_THROW(sim::transport(bench.socket, request, delay));
  EXPECT_TRUE(refused);
}

std::unique_ptr<UnitBench> elaborate(const SubdivisionUnitParams& p = {}) {
  auto bench = std::make_unique<UnitBench>("bench", p);
  sc_core::sc_start(sc_core::SC_ZERO_TIME);
  return bench;
}

std::int64_t cycles_of(const sc_core::sc_time& t) {
  return static_cast<std::int64_t>(t / kPeriod + 0.5);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_identical(const RationalPatch& a, const RationalPatch& b) {
  ASSERT_EQ(a.count_u, b.count_u);
  ASSERT_EQ(a.count_v, b.count_v);
  ASSERT_EQ(a.knots_u.size(), b.knots_u.size());
  ASSERT_EQ(a.knots_v.size(), b.knots_v.size());
  ASSERT_EQ(a.factors.size(), b.factors.size());
  for (std::size_t i = 0; i < a.knots_u.size(); ++i) EXPECT_TRUE(same_bits(a.knots_u[i], b.knots_u[i]));
  for (std::size_t i = 0; i < a.knots_v.size(); ++i) EXPECT_TRUE(same_bits(a.knots_v[i], b.knots_v[i]));
  for (std::size_t i = 0; i < a.points.size(); ++i)
    for (int c = 0; c < 4; ++c) EXPECT_TRUE(same_bits(a.points[i][c], b.points[i][c])) << i;
  for (std::size_t i = 0; i < a.factors.size(); ++i) EXPECT_TRUE(same_bits(a.factors[i], b.factors[i]));
}

// Cycles of one bisection by the datapath schedule for the golden kernel's work.
std::int64_t bisection_cycles(const RationalPatch& in, bool along_u, bool low, bool high,
                              const SubdivisionOptions& o) {
  SubdivisionWork w;
  RationalPatch scratch;
  if (low) (along_u ? bisect_u : bisect_v)(in, Half::low, scratch, o, &w);
  if (high) (along_u ? bisect_u : bisect_v)(in, Half::high, scratch, o, &w);
  datapath::DatapathParams d;
  d.postponed_division = o.postpone_division;
  d.coords = takes_polynomial_path(in, o) ? 3 : 4;
  return datapath::time_bisection(d, along_u ? in.order_u : in.order_v, w.new_points,
                                  w.copied_points)
      .cycles;
}

// After a subdivide of `patch` into `quad`: the four lanes and the sort in one test_quad
// request (a ray at the patch's box), and the cycles until the sort is done.
template <typename Socket>
std::int64_t test_quad_cycles(Socket& socket, const RationalPatch& patch, const Quad& quad) {
  const Box box = box_of(patch);
  Ray ray;
  ray.origin = 0.5 * (box.lo + box.hi) - Vec3(0.0, 0.0, 10.0);
  ray.direction = Vec3(0.01, 0.02, 1.0);
  const RayBoxTester tester(ray);
  SortRequest sort;
  SubdivisionRequest r;
  r.kind = SubdivisionRequest::Kind::test_quad;
  r.lanes = &quad;
  r.tester = &tester;
  r.sort = &sort;
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  sim::transport(socket, r, delay);
  return cycles_of(delay);
}

TEST(SubdivisionUnit, QuadrantsAreTheGoldenSubpatchesAndTimedByTheSchedule) {
  auto bench = elaborate();
  SubdivisionOptions options;
  options.postpone_division = true;  // exercises the factors path of Fig. 6
  options.skip_bezier = false;  // the Oslo schedule (the teapot is Bézier)
  bench->unit.configure(options);
  const RationalPatch patch = teapot()[5];
  Quad quad;
  SubdivisionRequest r;
  r.kind = SubdivisionRequest::Kind::subdivide;
  r.patch = &patch;
  r.quad = &quad;
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  sim::transport(bench->socket, r, delay);

  Quad golden;
  subpatches_of(patch, golden, options);
  for (int d = 0; d < 4; ++d) {
    SCOPED_TRACE(d);
    expect_identical(quad[static_cast<std::size_t>(d)], golden[static_cast<std::size_t>(d)]);
  }
  // u bisection, then the two v bisections in parallel, each from the first row of its
  // half; the request returns at once and the sort waits for the pipeline (LT as AT).
  RationalPatch low_u, high_u;
  bisect_u(patch, Half::low, low_u, options);
  bisect_u(patch, Half::high, high_u, options);
  const std::int64_t u = bisection_cycles(patch, true, true, true, options);
  const std::int64_t v = std::max(bisection_cycles(low_u, false, true, true, options),
                                  bisection_cycles(high_u, false, true, true, options));
  EXPECT_GT(u, 0);
  EXPECT_EQ(cycles_of(delay), 0);
  EXPECT_EQ(bench->unit.bisect_u.stats().scalar("busy_cycles"), u);
  const std::int64_t sorted = test_quad_cycles(bench->socket, patch, quad);
  std::int64_t lane = 0;
  for (std::size_t l = 0; l < 4; ++l)
    lane = std::max(lane, bench->unit.box_units[l].stats().scalar("busy_cycles") +
                              bench->unit.ray_box_units[l].stats().scalar("busy_cycles"));
  const std::int64_t sort = bench->unit.sorter.stats().scalar("busy_cycles");
  // The last lane needs bisect_u's last row; the rows overlap, so the pipeline ends
  // before the units' latencies one after the other.
  EXPECT_GT(sorted - sort, u);
  EXPECT_LT(sorted - sort, u + v + lane);
  EXPECT_EQ(bench->unit.bisect_u.stats().scalar("operations"), 1);
  EXPECT_EQ(bench->unit.bisect_v0.stats().scalar("operations"), 1);
  EXPECT_EQ(bench->unit.bisect_v1.stats().scalar("operations"), 1);
  EXPECT_EQ(bench->unit.bisect_u.stats().path(), "bench.subdivision.bisect_u");
  SubdivisionWork w;
  subpatches_of(patch, golden, options, &w);
  EXPECT_EQ(bench->unit.bisect_u.stats().scalar("new_points") +
                bench->unit.bisect_v0.stats().scalar("new_points") +
                bench->unit.bisect_v1.stats().scalar("new_points"),
            w.new_points);
}

TEST(SubdivisionUnit, RestoreIsTheGoldenSubpatchOf) {
  auto bench = elaborate();
  bench->unit.configure(SubdivisionOptions{});
  const RationalPatch patch = teapot()[0];
  for (int digit = 0; digit < 4; ++digit) {
    SCOPED_TRACE(digit);
    RationalPatch out, golden, scratch;
    SubdivisionRequest r;
    r.kind = SubdivisionRequest::Kind::restore;
    r.patch = &patch;
    r.digit = digit;
    r.out = &out;
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    sim::transport(bench->socket, r, delay);
    subpatch_of(patch, digit, golden, scratch, SubdivisionOptions{});
    expect_identical(out, golden);
    EXPECT_GT(cycles_of(delay), 0);
  }
  // Each restore runs bisect_u once and one of the v units once.
  EXPECT_EQ(bench->unit.bisect_u.stats().scalar("operations"), 4);
  EXPECT_EQ(bench->unit.bisect_v0.stats().scalar("operations"), 2);
  EXPECT_EQ(bench->unit.bisect_v1.stats().scalar("operations"), 2);
}

TEST(SubdivisionUnit, BoxTestIsTheGoldenSlabTest) {
  SubdivisionUnitParams p;
  p.box_unit.divide_cycles = 12;
  p.box_unit.compare_cycles = 1;
  p.box_unit.pipelined = true;
  p.ray_box_unit.cycles = 6;
  auto bench = elaborate(p);
  const RationalPatch patch = teapot()[3];
  const Box box = box_of(patch);
  Ray ray;
  ray.origin = 0.5 * (box.lo + box.hi) - Vec3(0.0, 0.0, 10.0);
  ray.direction = Vec3(0.01, 0.02, 1.0);
  const RayBoxTester tester(ray);
  const RayBoxHit golden = tester.test(box);
  ASSERT_TRUE(golden.hit);
  for (int lane = 0; lane < 4; ++lane) {
    SubdivisionRequest r;
    r.kind = SubdivisionRequest::Kind::box_test;
    r.patch = &patch;
    r.tester = &tester;
    r.lane = lane;
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    sim::transport(bench->socket, r, delay);
    EXPECT_EQ(r.hit.hit, golden.hit);
    EXPECT_TRUE(same_bits(r.hit.t_near, golden.t_near));
    EXPECT_TRUE(same_bits(r.hit.t_far, golden.t_far));
    // 16 points through a pipelined divider: 12 + 15, one compare, then the slab test.
    EXPECT_EQ(cycles_of(delay), 12 + 15 + 1 + 6);
    EXPECT_EQ(bench->unit.box_units[static_cast<std::size_t>(lane)].stats().scalar("points"), 16);
    EXPECT_EQ(bench->unit.ray_box_units[static_cast<std::size_t>(lane)].stats().scalar("hits"), 1);
  }
}

TEST(SubdivisionUnit, SorterOrdersByTnearWithTiesInDigitOrder) {
  auto bench = elaborate();
  SortRequest s;
  s.hits[0] = RayBoxHit{true, 2.0, 3.0};
  s.hits[1] = RayBoxHit{false, 0.0, 0.0};
  s.hits[2] = RayBoxHit{true, 1.0, 3.0};
  s.hits[3] = RayBoxHit{true, 2.0, 4.0};
  SubdivisionRequest r;
  r.kind = SubdivisionRequest::Kind::sort;
  r.sort = &s;
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  sim::transport(bench->socket, r, delay);
  ASSERT_EQ(s.count, 3);
  EXPECT_EQ(s.order[0], 2);
  EXPECT_EQ(s.order[1], 0);  // tie with digit 3: the lower digit first
  EXPECT_EQ(s.order[2], 3);
  EXPECT_EQ(cycles_of(delay), kSortCompares);
  EXPECT_EQ(bench->unit.sorter.stats().scalar("sorted"), 3);
}

// Two subdivision units in one bench: Table 1's serial CU (Fig. 12) against the paper's
// choice (Fig. 11), same patch. Same quadrants bit for bit; the serial CU is slower.
struct TwoUnitBench : sc_core::sc_module {
  SubdivisionUnit parallel_cu;
  SubdivisionUnit serial_cu;
  sim::UnitSocket<TwoUnitBench> to_parallel{"to_parallel"};
  sim::UnitSocket<TwoUnitBench> to_serial{"to_serial"};
  TwoUnitBench(sc_core::sc_module_name name, const SubdivisionUnitParams& serial)
      : sc_core::sc_module(name),
        parallel_cu("parallel_cu", SubdivisionUnitParams{}, sc_core::sc_time(50.0, sc_core::SC_NS)),
        serial_cu("serial_cu", serial, sc_core::sc_time(50.0, sc_core::SC_NS)) {
    to_parallel.bind(parallel_cu.target);
    to_serial.bind(serial_cu.target);
  }
};

TEST(SubdivisionUnit, SerialComputationalUnitIsSlowerWithIdenticalResults) {
  SubdivisionUnitParams serial;
  serial.bisecting_unit.datapath.unit = datapath::UnitKind::serial;
  TwoUnitBench bench("bench", serial);
  SubdivisionOptions oslo;
  oslo.skip_bezier = false;  // the CUs' multipliers differ, not their adders
  bench.parallel_cu.configure(oslo);
  bench.serial_cu.configure(oslo);
  sc_core::sc_start(sc_core::SC_ZERO_TIME);
  const RationalPatch patch = teapot()[9];
  Quad qp, qs;
  SubdivisionRequest rp, rs;
  rp.kind = rs.kind = SubdivisionRequest::Kind::subdivide;
  rp.patch = rs.patch = &patch;
  rp.quad = &qp;
  rs.quad = &qs;
  sc_core::sc_time dp = sc_core::SC_ZERO_TIME, ds = sc_core::SC_ZERO_TIME;
  sim::transport(bench.to_parallel, rp, dp);
  sim::transport(bench.to_serial, rs, ds);
  for (std::size_t d = 0; d < 4; ++d) expect_identical(qp[d], qs[d]);
  // The subdivision's time shows when its lanes are sorted.
  EXPECT_GT(test_quad_cycles(bench.to_serial, patch, qs), test_quad_cycles(bench.to_parallel, patch, qp));
  EXPECT_GT(bench.serial_cu.bisect_u.stats().scalar("busy_cycles"),
            bench.parallel_cu.bisect_u.stats().scalar("busy_cycles"));
}

TEST(SubdivisionUnit, ArithmeticMustMatchTheComputationalUnit) {
  SubdivisionUnitParams p;
  p.bisecting_unit.datapath.unit = datapath::UnitKind::classic;
  auto bench = elaborate(p);
  EXPECT_THROW(bench->unit.configure(SubdivisionOptions{}), std::invalid_argument);
  SubdivisionOptions classic;
  classic.oslo = OsloVariant::classic;
  EXPECT_NO_THROW(bench->unit.configure(classic));
  classic.skip_bezier = true;  // de Casteljau runs on any CU's adders
  EXPECT_NO_THROW(bench->unit.configure(classic));
}

}  // namespace
}  // namespace rbsim::tlm
