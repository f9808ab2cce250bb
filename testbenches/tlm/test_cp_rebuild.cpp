// arch.control_point_stack.spill recompute (the path-only spill) and preorder (no
// control-point stack), issue 22 item 4: a dropped control-point entry is rebuilt from the
// root patch along its path on the bisecting units. The hits stay bit-identical to the
// golden query (the Controller also checks every rebuilt entry against the golden one bit
// for bit), no control point leaves the chip, LT and AT give the same cycles, and a small
// search's rebuilds cost what its path lengths and the unit latencies say (hand schedule).
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "chip_fixtures.h"
#include "chip/chip_session.h"
#include "golden/patch.h"
#include "golden/teaset.h"
#include "scene/chip_fit.h"
#include "scene/query.h"

namespace rbsim::tlm {
namespace {

using testing::arch;
using testing::expect_golden;
using testing::grid_rays;
using testing::read_json;
using testing::temp_dir;
using testing::text_from_child;

// The small_stack shape of the study: 2 control-point entries, blocks of 1.
ArchParams small_cp_stack(CpSpill spill) {
  ArchParams a = arch("baseline");
  a.control_point_stack.onchip_entries = 2;
  a.control_point_stack.high_watermark = 2;
  a.control_point_stack.block_entries = 1;
  a.control_point_stack.spill = spill;
  return a;
}

IntersectParams format_params(NumberFormat format) {
  IntersectParams p;
  p.max_depth = 10;
  p.path_length = 2;  // four control-point levels below depth 10: rebuilds replay restores
  p.subdivision.arith.format = format;
  return p;
}

// Runs the teapot on `a` in `mode` (in this process) and checks it against the golden query;
// returns the chip's stats.
nlohmann::json run_teapot(const ArchParams& a, const IntersectParams& params, TimingMode mode,
                          const std::string& tag) {
  const std::vector<RationalPatch> patches = teapot();
  const std::vector<Ray> rays = grid_rays(patches, 12, 9);
  const auto dir = temp_dir(tag);
  const auto chip = run_chip(patches, rays, params, a, mode, dir.string());
  EXPECT_GT(expect_golden(patches, rays, params, chip), 20);
  nlohmann::json stats = read_json(dir / "stats.json");
  std::filesystem::remove_all(dir);
  return stats;
}

std::int64_t value(const nlohmann::json& stats, const char* group, const char* name) {
  return stats[group][name]["value"].get<std::int64_t>();
}

struct RebuildCase {
  const char* name;
  CpSpill spill;
  NumberFormat format;
};
void PrintTo(const RebuildCase& c, std::ostream* os) { *os << c.name; }

class Rebuild : public ::testing::TestWithParam<RebuildCase> {};
TEST_P(Rebuild, BitIdenticalWithoutControlPointTraffic) {
  const RebuildCase& c = GetParam();
  const auto stats =
      run_teapot(small_cp_stack(c.spill), format_params(c.format), TimingMode::lt, c.name);
  const char* cp = "top.control_point_stack";
  EXPECT_GT(value(stats, cp, "dropped_entries"), 0);
  EXPECT_GT(value(stats, cp, "rebuilds"), 0);
  EXPECT_GT(value(stats, cp, "recomputed_subdivisions"), 0);  // not only the root's
  EXPECT_GT(value(stats, cp, "recompute_cycles"), 0);
  EXPECT_EQ(value(stats, cp, "offchip_bytes_written"), 0);
  EXPECT_EQ(value(stats, cp, "offchip_bytes_read"), 0);
  EXPECT_EQ(value(stats, cp, "spills"), 0);
  EXPECT_EQ(value(stats, cp, "fills"), 0);
  // The rebuilds are the only misses, and their cycles the cp stack's only stalls.
  EXPECT_EQ(value(stats, cp, "misses"), value(stats, cp, "rebuilds"));
  EXPECT_EQ(value(stats, cp, "stall_cycles"), value(stats, cp, "recompute_cycles"));
  if (c.spill == CpSpill::preorder) {
    EXPECT_EQ(value(stats, cp, "max_onchip_depth"), 0);
    EXPECT_EQ(value(stats, cp, "dropped_entries"), value(stats, cp, "pushes"));
  }
}
INSTANTIATE_TEST_SUITE_P(
    Chip, Rebuild,
    ::testing::Values(RebuildCase{"RecomputeFp64", CpSpill::recompute, NumberFormat::fp64},
                      RebuildCase{"RecomputeFixed", CpSpill::recompute, NumberFormat::fixed},
                      RebuildCase{"PreorderFp64", CpSpill::preorder, NumberFormat::fp64},
                      RebuildCase{"PreorderFixed", CpSpill::preorder, NumberFormat::fixed}),
    [](const ::testing::TestParamInfo<RebuildCase>& row) { return std::string(row.param.name); });

// LT and AT: the same elapsed cycles and rebuild cycles (each run in its own process).
TEST(Rebuild, LtAndAtGiveTheSameCycles) {
  for (CpSpill spill : {CpSpill::recompute, CpSpill::preorder}) {
    std::string text[2];
    for (int m = 0; m < 2; ++m) {
      const TimingMode mode = m == 0 ? TimingMode::lt : TimingMode::at;
      text[m] = text_from_child([&] {
        const auto stats = run_teapot(small_cp_stack(spill), format_params(NumberFormat::fp64),
                                      mode, "ltat");
        return std::to_string(value(stats, "top.controller", "ray_cycles")) + " " +
               std::to_string(value(stats, "top.control_point_stack", "recompute_cycles"));
      });
    }
    EXPECT_FALSE(text[0].empty());
    EXPECT_EQ(text[0], text[1]);
  }
}

// The hand schedule of preorder: with no control-point entry held, every read of the
// control-point top (the first restore after a path pop that left the last subdivision's
// registers) first rebuilds the entry at the popped entry's base depth from the root: base /
// path_length levels of path_length restores each, i.e. `base` restores, each one unit
// request (state_cycles + the restore's latency on bisect_u then a v unit, the same as a
// golden restore of the same patch). Nothing else changes: the elapsed cycles exceed those
// of a 16-entry stack that never spills by exactly the rebuilds' cycles, in lt and at.
class ExpectedRebuilds : public Units {
 public:
  std::int64_t restores = 0;  // what preorder's rebuilds replay
  std::int64_t reads = 0;     // control-point top reads (one rebuild each)
  int path_length = 0;
  void on_path_pop_entry(const PathEntry& e) override {
    popped_ = e;
    read_pending_ = true;
  }
  void on_cp_push_entry(const RationalPatch&, int) override {}

 protected:
  KernelPath do_restore(const RationalPatch& patch, int digit, RationalPatch& out) override {
    if (read_pending_) {
      read_pending_ = false;
      ++reads;
      restores += popped_.depth - popped_.ndigits;  // the base depth: its levels' digits
    }
    return Units::do_restore(patch, digit, out);
  }
  KernelPath do_subdivide(const RationalPatch& patch, Quad& out) override {
    read_pending_ = false;  // the node popped was in the registers
    return Units::do_subdivide(patch, out);
  }

 private:
  PathEntry popped_;
  bool read_pending_ = false;
};

std::vector<Ray> few_rays(const std::vector<RationalPatch>& patches) { return grid_rays(patches, 5, 4); }

IntersectParams hand_params() {
  IntersectParams p;
  p.max_depth = 8;
  p.path_length = 2;
  return p;
}

// "ray_cycles recompute_cycles rebuilds recomputed_subdivisions" of one chip run.
std::string hand_run(CpSpill spill, TimingMode mode) {
  return text_from_child([&] {
    const std::vector<RationalPatch> patches = teapot();
    ArchParams a = arch("baseline");  // 16 entries: levels 0, 2, 4, 6 never spill
    a.control_point_stack.spill = spill;
    const auto dir = temp_dir("hand");
    run_chip(patches, few_rays(patches), hand_params(), a, mode, dir.string());
    const auto stats = read_json(dir / "stats.json");
    std::filesystem::remove_all(dir);
    const char* cp = "top.control_point_stack";
    std::string out = std::to_string(value(stats, "top.controller", "ray_cycles"));
    if (spill != CpSpill::store)
      for (const char* k : {"recompute_cycles", "rebuilds", "recomputed_subdivisions"})
        out += " " + std::to_string(value(stats, cp, k));
    return out;
  });
}

TEST(Rebuild, PreorderHandSchedule) {
  // The expected rebuilds from the golden traversal of the same (ray, patch) pairs.
  const std::vector<RationalPatch> patches = teapot();
  Scene scene;
  scene.add_shape(ShapeKind::patch, patches);
  fit_scene_to_chip(scene, ChipLimits{}, "hand");
  const IntersectParams params = hand_params();
  ExpectedRebuilds expected;
  expected.options = params.subdivision;
  for (const Ray& ray : few_rays(patches)) {
    RayCounters counters;
    intersect_scene(scene, ray, params, counters, &expected);
  }
  ASSERT_GT(expected.restores, 0);
  for (TimingMode mode : {TimingMode::lt, TimingMode::at}) {
    SCOPED_TRACE(mode == TimingMode::lt ? "lt" : "at");
    const std::string store = hand_run(CpSpill::store, mode);
    const std::string pre = hand_run(CpSpill::preorder, mode);
    long long store_cycles = 0, cycles = 0, rebuild_cycles = 0, rebuilds = 0, restores = 0;
    ASSERT_EQ(std::sscanf(store.c_str(), "%lld", &store_cycles), 1);
    ASSERT_EQ(std::sscanf(pre.c_str(), "%lld %lld %lld %lld", &cycles, &rebuild_cycles,
                          &rebuilds, &restores), 4);
    std::printf("preorder: %lld rebuilds, %lld restores, %lld cycles; store %lld cycles\n",
                rebuilds, restores, rebuild_cycles, store_cycles);
    EXPECT_EQ(rebuilds, expected.reads);
    EXPECT_EQ(restores, expected.restores);
    EXPECT_EQ(cycles - store_cycles, rebuild_cycles);
    // Every restore of a bicubic Bezier subpatch costs the same: one state and the unit's
    // u-then-v latency, so the rebuild cycles are restores x that cost.
    ASSERT_GT(restores, 0);
    EXPECT_EQ(rebuild_cycles % restores, 0) << rebuild_cycles << " / " << restores;
  }
}

// The key: the control-point stack's only; a prefetch or a pool with it is refused.
TEST(Rebuild, ArchKeyIsTheControlPointStacksAndChecked) {
  EXPECT_EQ(parse_arch_params("control_point_stack: {spill: preorder}\n", "a.yaml")
                .control_point_stack.spill,
            CpSpill::preorder);
  EXPECT_EQ(ArchParams{}.control_point_stack.spill, CpSpill::store);
  for (const char* bad : {"control_point_stack: {spill: recompute, low_watermark: 1}\n",
                          "control_point_stack: {spill: stored}\n",
                          "path_stack: {spill: recompute}\n",
                          "control_point_stack: {spill: preorder}\nsubdivision: {structure: pool}\n"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(parse_arch_params(bad, "a.yaml"), ArchError);
  }
}

}  // namespace
}  // namespace rbsim::tlm
