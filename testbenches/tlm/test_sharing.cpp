// Shared box / ray-box units (arch.subdivision.box_units, ray_box_units) and the patch
// cache (arch.host_interface.patch_cache_entries): hits bit-identical to the golden model
// in LT and AT with every option, cycles that follow the units, a stats group per
// instantiated unit, and a cache that saves host-bus bytes and cycles on coherent rays.
// Each configuration runs in a forked child (SystemC elaborates once per process).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "chip_fixtures.h"
#include "golden/teaset.h"
#include "scene/query.h"
#include "chip/chip_session.h"

namespace rbsim::tlm {
namespace {

using testing::expect_golden;
using testing::grid_rays;
using testing::text_from_child;

struct ChipRun {
  bool golden = false;      // every ray equal to the golden query (expect_golden in the child)
  int hits = 0;
  std::uint64_t cycles = 0;  // summed over the rays
  nlohmann::json stats;      // stats.json of the run
};

// One run_chip in a child: the golden comparison there, its verdict and stats back here.
ChipRun run_in_child(const std::vector<RationalPatch>& patches, const std::vector<Ray>& rays,
                 const IntersectParams& params, const ArchParams& a, TimingMode mode) {
  const std::string text = text_from_child([&] {
    const auto dir = testing::temp_dir("sharing");
    const auto chip = run_chip(patches, rays, params, a, mode, dir.string());
    nlohmann::json j;
    j["hits"] = expect_golden(patches, rays, params, chip);
    j["golden"] = !::testing::Test::HasFailure();
    std::uint64_t cycles = 0;
    for (const TraceResult& r : chip) cycles += r.cycles;
    j["cycles"] = cycles;
    j["stats"] = testing::read_json(dir / "stats.json");
    std::filesystem::remove_all(dir);
    return j.dump();
  });
  ChipRun r;
  if (text.empty()) {
    ADD_FAILURE() << "the child produced nothing";
    return r;
  }
  const nlohmann::json j = nlohmann::json::parse(text);
  r.golden = j["golden"].get<bool>();
  r.hits = j["hits"].get<int>();
  r.cycles = j["cycles"].get<std::uint64_t>();
  r.stats = j["stats"];
  return r;
}

std::int64_t value(const nlohmann::json& stats, const std::string& group, const std::string& name) {
  return stats.at(group).at(name).at("value").get<std::int64_t>();
}

// The units of kind `kind` ("box_unit", "ray_box_unit"): their count must be `units`, and
// their busy cycles add up to the returned total.
std::int64_t busy_of(const ChipRun& r, const std::string& kind, int units) {
  std::int64_t total = 0;
  for (int i = 0; i < units; ++i) {
    const std::string group = "top.subdivision." + kind + "_" + std::to_string(i);
    EXPECT_TRUE(r.stats.contains(group)) << group;
    if (r.stats.contains(group)) total += value(r.stats, group, "busy_cycles");
  }
  EXPECT_FALSE(r.stats.contains("top.subdivision." + kind + "_" + std::to_string(units)))
      << units << " " << kind << "s instantiated, a stats group beyond them";
  return total;
}

ArchParams shared(int box_units, int ray_box_units) {
  ArchParams a;
  a.subdivision.box_units = box_units;
  a.subdivision.ray_box_units = ray_box_units;
  return a;
}

// The teapot, every ray subdivided deep: many box tests per ray.
void check_shared_units(TimingMode mode) {
  const std::vector<RationalPatch> patches = teapot();
  const std::vector<Ray> rays = grid_rays(patches, 12, 9);
  IntersectParams params;
  params.max_depth = 9;
  struct Config {
    int box, ray_box;
  };
  const std::vector<Config> configs = {{4, 4}, {2, 2}, {1, 1}, {4, 1}, {1, 4}};
  std::vector<ChipRun> runs;
  for (const Config& c : configs) {
    SCOPED_TRACE("box_units " + std::to_string(c.box) + " ray_box_units " + std::to_string(c.ray_box));
    runs.push_back(run_in_child(patches, rays, params, shared(c.box, c.ray_box), mode));
    EXPECT_TRUE(runs.back().golden) << "hits differ from the golden model (see the child's output)";
    EXPECT_GT(runs.back().hits, 15);
    std::cout << "box_units " << c.box << " ray_box_units " << c.ray_box << ": cycles "
              << runs.back().cycles << ", hits " << runs.back().hits << "\n";
  }
  ASSERT_EQ(runs.size(), configs.size());
  const ChipRun& four = runs[0];
  const ChipRun& two = runs[1];
  const ChipRun& one = runs[2];
  // Removing units never makes a frame faster; one of each is strictly slower than four.
  EXPECT_LE(four.cycles, two.cycles);
  EXPECT_LE(two.cycles, one.cycles);
  EXPECT_LT(four.cycles, one.cycles);
  // Either kind alone shared to one unit is slower too (each kind's sharing is timed).
  EXPECT_LT(four.cycles, runs[3].cycles);
  EXPECT_LT(four.cycles, runs[4].cycles);
  EXPECT_LE(runs[3].cycles, one.cycles);
  EXPECT_LE(runs[4].cycles, one.cycles);
  // The same boxes are computed however many units share them: the busy cycles move, their
  // sum stays; one unit does all of it.
  const std::int64_t box_work = busy_of(four, "box_unit", 4);
  const std::int64_t ray_box_work = busy_of(four, "ray_box_unit", 4);
  EXPECT_GT(box_work, 0);
  EXPECT_GT(ray_box_work, 0);
  for (std::size_t i = 1; i < runs.size(); ++i) {
    EXPECT_EQ(busy_of(runs[i], "box_unit", configs[i].box), box_work) << "config " << i;
    EXPECT_EQ(busy_of(runs[i], "ray_box_unit", configs[i].ray_box), ray_box_work) << "config " << i;
  }
  EXPECT_EQ(value(one.stats, "top.subdivision.box_unit_0", "busy_cycles"), box_work);
  // Two units: each does about half (unit 0 also the root box tests), twice a unit of four.
  const std::int64_t two_unit1 = value(two.stats, "top.subdivision.box_unit_1", "busy_cycles");
  const std::int64_t four_unit1 = value(four.stats, "top.subdivision.box_unit_1", "busy_cycles");
  const std::int64_t four_unit3 = value(four.stats, "top.subdivision.box_unit_3", "busy_cycles");
  EXPECT_EQ(two_unit1, four_unit1 + four_unit3);
  // Utilization follows: a shared unit is busier.
  EXPECT_GT(value(two.stats, "top.subdivision.box_unit_1", "busy_cycles") * 1.0 / two.cycles,
            four_unit1 * 1.0 / four.cycles);
}

TEST(SharedUnits, LtHitsGoldenCyclesAndUtilizationFollowTheUnits) {
  check_shared_units(TimingMode::lt);
}

TEST(SharedUnits, AtHitsGoldenCyclesAndUtilizationFollowTheUnits) {
  check_shared_units(TimingMode::at);
}

// Rays of a tile are coherent: neighbouring rays test the same root patches.
void check_patch_cache(TimingMode mode) {
  const std::vector<RationalPatch> patches = teapot();
  const std::vector<Ray> rays = grid_rays(patches, 12, 9);
  IntersectParams params;
  params.max_depth = 6;
  const ChipRun none = run_in_child(patches, rays, params, ArchParams{}, mode);
  ArchParams cached;
  cached.host_interface.patch_cache_entries = 4;
  const ChipRun four = run_in_child(patches, rays, params, cached, mode);
  EXPECT_TRUE(none.golden);
  EXPECT_TRUE(four.golden) << "hits differ from the golden model with a patch cache";
  EXPECT_EQ(none.hits, four.hits);
  const std::string hi = "top.host_interface";
  // Without a cache there are no cache statistics (the default's stats stay as they were).
  EXPECT_FALSE(none.stats.at(hi).contains("patch_cache_hits"));
  const std::int64_t hits = value(four.stats, hi, "patch_cache_hits");
  const std::int64_t misses = value(four.stats, hi, "patch_cache_misses");
  EXPECT_EQ(hits + misses, value(four.stats, "top.controller", "patches"));
  EXPECT_EQ(value(four.stats, "top.controller", "patches"),
            value(none.stats, "top.controller", "patches"));
  std::cout << "patch cache 4: hits " << hits << " misses " << misses << ", bytes written "
            << value(four.stats, hi, "bytes_written") << " vs " << value(none.stats, hi, "bytes_written")
            << ", cycles " << four.cycles << " vs " << none.cycles << "\n";
  EXPECT_GT(hits, 0);
  EXPECT_GT(misses, 0);
  EXPECT_LT(value(four.stats, hi, "bytes_written"), value(none.stats, hi, "bytes_written"));
  EXPECT_LT(value(four.stats, hi, "busy_cycles"), value(none.stats, hi, "busy_cycles"));
  EXPECT_LT(four.cycles, none.cycles);
  EXPECT_EQ(value(four.stats, hi, "errors"), 0);
}

TEST(PatchCache, LtCoherentRaysHitSaveBusBytesAndCycles) { check_patch_cache(TimingMode::lt); }

TEST(PatchCache, AtCoherentRaysHitSaveBusBytesAndCycles) { check_patch_cache(TimingMode::at); }

// Several units: each bank has its own entries (the rays are dealt round-robin).
TEST(PatchCache, TwoUnitsAtStayGoldenAndHit) {
  const std::vector<RationalPatch> patches = teapot();
  const std::vector<Ray> rays = grid_rays(patches, 10, 8);
  IntersectParams params;
  params.max_depth = 6;
  ArchParams a;
  a.intersection_units = 2;
  a.host_interface.patch_cache_entries = 16;
  a.subdivision.box_units = 2;
  a.subdivision.ray_box_units = 1;
  const ChipRun r = run_in_child(patches, rays, params, a, TimingMode::at);
  EXPECT_TRUE(r.golden);
  EXPECT_GT(value(r.stats, "top.host_interface", "patch_cache_hits"), 0);
  EXPECT_EQ(value(r.stats, "top.host_interface", "patch_cache_hits") +
                value(r.stats, "top.host_interface", "patch_cache_misses"),
            value(r.stats, "top.controller", "patches") +
                value(r.stats, "top.unit1.controller", "patches"));
}

}  // namespace
}  // namespace rbsim::tlm
