// arch.subdivision.structure pool (issue 22): P subdivision PEs sharing one queue of hit
// subpatches. On the tea set and a real CAD model (NIST FTC-06) the hits are the golden
// model's bit for bit under `nearest` (patch, t, u, v, normal) and under `any` (hit and
// patch; (t, u, v) depend on which leaf comes first, so they are compared where the order
// is the golden one: one PE taking the deepest subpatch first, which is the staged
// depth-first order), and in fp32 and fixed point; LT and AT agree within 1 %; a 4-entry queue with 4 PEs (full at
// once, every PE waiting on the bus for its spills) ends; one pool PE against the stages.
// The tree (structure tree, L = 1..3) is checked the same way, plus its per-level PE-cycles.
// unit_sharing shared (the PEs share the pool's box and ray-box units through round-robin
// arbiters): golden in the same cases, LT = AT exactly, per_pe the pool as it was, a
// single shared box unit under 8 PEs and a full queue ends, fewer units never faster.
// Each configuration runs in a forked child (SystemC elaborates once per process).
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "chip_fixtures.h"
#include "golden/teaset.h"
#include "scene/chip_fit.h"
#include "scene/query.h"
#include "scene/scene.h"
#include "chip/chip_session.h"

namespace rbsim::tlm {
namespace {

using testing::grid_rays;
using testing::same_bits;
using testing::text_from_child;

struct PoolRun {
  std::vector<TraceResult> hits;  // hit, patch, t, u, v, normal and nodes only
  std::uint64_t elapsed = 0;
  nlohmann::json pool;  // top.subdivision_pool's (or _tree's) stats (null for the stages)
  std::vector<nlohmann::json> pes;  // top.subdivision_pool.peK_work, K = 0..P-1
  std::vector<nlohmann::json> levels;  // top.subdivision_tree.levelK_work, K = 1..L
  // unit_sharing shared: the pool's box_unit_K and ray_box_unit_K, K = 0.., and its two
  // arbiters (box_arbiter, ray_box_arbiter).
  std::vector<nlohmann::json> box_units, ray_box_units;
  nlohmann::json arbiters;
  std::int64_t box_operations = 0;  // every box unit's, PE 0's root lane included
};

std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
double from_bits(std::uint64_t b) {
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

PoolRun run_in_child(const Scene& scene, const std::vector<Ray>& rays,
                     const IntersectParams& params, const ArchParams& a, TimingMode mode) {
  const std::string text = text_from_child([&] {
    ChipSession session(scene, params, a, mode);
    const std::vector<TraceResult> chip = session.run(rays);
    nlohmann::json j;
    for (const TraceResult& r : chip)
      j["hits"].push_back({r.hit, r.patch, bits(r.t), bits(r.u), bits(r.v), bits(r.normal[0]),
                           bits(r.normal[1]), bits(r.normal[2]), r.counters.nodes});
    j["elapsed"] = session.cycles();
    const auto dir = testing::temp_dir("pool");
    session.write_stats(dir.string());
    const nlohmann::json stats = testing::read_json(dir / "stats.json");
    std::filesystem::remove_all(dir);
    const bool tree = a.subdivision.structure == SubdivisionStructure::tree;
    const std::string module = tree ? "top.subdivision_tree" : "top.subdivision_pool";
    j["pool"] = stats.contains(module) ? stats.at(module) : nlohmann::json();
    for (int pe = 0; pe < a.subdivision.pes; ++pe) {
      const std::string group = module + ".pe" + std::to_string(pe) + "_work";
      if (stats.contains(group)) j["pes"].push_back(stats.at(group));
    }
    for (const char* kind : {"box_unit_", "ray_box_unit_"})
      for (int k = 0; stats.contains(module + "." + kind + std::to_string(k)); ++k)
        j[kind].push_back(stats.at(module + "." + kind + std::to_string(k)));
    for (const char* arbiter : {"box_arbiter", "ray_box_arbiter"})
      if (stats.contains(module + "." + arbiter)) j["arbiters"][arbiter] = stats.at(module + "." + arbiter);
    std::int64_t box_operations = 0;
    for (const auto& [path, group] : stats.items())
      if (path.find("box_unit_") != std::string::npos && path.find("ray_box_unit_") == std::string::npos)
        box_operations += group.at("operations").at("value").get<std::int64_t>();
    j["box_operations"] = box_operations;
    for (int level = 1; tree && level <= a.subdivision.tree_levels; ++level) {
      const std::string group = module + ".level" + std::to_string(level) + "_work";
      if (stats.contains(group)) j["levels"].push_back(stats.at(group));
    }
    return j.dump();
  });
  PoolRun r;
  if (text.empty()) {
    ADD_FAILURE() << "the child produced nothing";
    return r;
  }
  const nlohmann::json j = nlohmann::json::parse(text);
  for (const nlohmann::json& h : j["hits"]) {
    TraceResult t;
    t.hit = h[0].get<bool>();
    t.patch = h[1].get<int>();
    t.t = from_bits(h[2].get<std::uint64_t>());
    t.u = from_bits(h[3].get<std::uint64_t>());
    t.v = from_bits(h[4].get<std::uint64_t>());
    for (int k = 0; k < 3; ++k) t.normal[k] = from_bits(h[5 + k].get<std::uint64_t>());
    t.counters.nodes = h[8].get<std::int64_t>();
    r.hits.push_back(t);
  }
  r.elapsed = j["elapsed"].get<std::uint64_t>();
  r.pool = j["pool"];
  if (j.contains("pes")) r.pes = j["pes"].get<std::vector<nlohmann::json>>();
  if (j.contains("levels")) r.levels = j["levels"].get<std::vector<nlohmann::json>>();
  if (j.contains("box_unit_")) r.box_units = j["box_unit_"].get<std::vector<nlohmann::json>>();
  if (j.contains("ray_box_unit_")) r.ray_box_units = j["ray_box_unit_"].get<std::vector<nlohmann::json>>();
  if (j.contains("arbiters")) r.arbiters = j.at("arbiters");
  r.box_operations = j.at("box_operations").get<std::int64_t>();
  return r;
}

ArchParams pool(int pes, PoolOrder order = PoolOrder::nearest, int queue_entries = 64) {
  ArchParams a;
  a.subdivision.structure = SubdivisionStructure::pool;
  a.subdivision.pes = pes;
  a.subdivision.pool_order = order;
  a.subdivision.pool_queue_entries = queue_entries;
  return a;
}

// A pool whose P PEs share `box` box units and `ray_box` ray-box units (unit_sharing shared).
ArchParams shared(int pes, int box, int ray_box, int latency = 1, int queue_entries = 64,
                  PoolOrder order = PoolOrder::nearest) {
  ArchParams a = pool(pes, order, queue_entries);
  a.subdivision.unit_sharing = UnitSharing::shared;
  a.subdivision.box_units = box;
  a.subdivision.ray_box_units = ray_box;
  a.subdivision.arbiter_latency = latency;
  return a;
}

ArchParams tree(int levels, int queue_entries = 64) {
  ArchParams a;
  a.subdivision.structure = SubdivisionStructure::tree;
  a.subdivision.tree_levels = levels;
  a.subdivision.pool_queue_entries = queue_entries;
  return a;
}

std::string design_name(const ArchParams& a) {
  if (a.subdivision.structure == SubdivisionStructure::tree) return " L=" + std::to_string(a.subdivision.tree_levels);
  std::string name = " P=" + std::to_string(a.subdivision.pes);
  if (a.subdivision.unit_sharing == UnitSharing::shared)
    name += " shared " + std::to_string(a.subdivision.box_units) + "/" + std::to_string(a.subdivision.ray_box_units);
  return name;
}

std::int64_t stat(const nlohmann::json& group, const std::string& name) {
  return group.at(name).at("value").get<std::int64_t>();
}

// The chip's hits against the golden scene query's; `exact`: t, u, v and the normal too
// (every structure, unit sharing and format under `nearest`: golden/pool_search.h).
// Returns the number of hits.
int expect_golden_hits(const Scene& scene, const std::vector<Ray>& rays,
                       const IntersectParams& params, const PoolRun& run, bool exact) {
  EXPECT_EQ(run.hits.size(), rays.size());
  int hits = 0;
  for (std::size_t i = 0; i < rays.size() && i < run.hits.size(); ++i) {
    SCOPED_TRACE("ray " + std::to_string(i));
    RayCounters counters;
    const SceneHit g = intersect_scene(scene, rays[i], params, counters);
    const TraceResult& c = run.hits[i];
    EXPECT_EQ(c.hit, g.hit);
    EXPECT_EQ(c.patch, g.patch);
    if (exact) {
      EXPECT_TRUE(same_bits(c.t, g.t)) << c.t << " vs " << g.t;
      EXPECT_TRUE(same_bits(c.u, g.u));
      EXPECT_TRUE(same_bits(c.v, g.v));
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(c.normal[k], g.normal[k]));
    }
    hits += g.hit ? 1 : 0;
  }
  return hits;
}

Scene teapot_scene() {
  Scene scene;
  scene.add_shape(ShapeKind::patch, teapot());
  fit_scene_to_chip(scene, ChipLimits{}, "test_pool");
  return scene;
}

// NIST FTC-06 from its STEP file (RBSIM_WITH_OCCT builds).
Scene nist_scene() {
  const std::string file = std::string(RBSIM_SOURCE_DIR) + "/data/cad/nist_ftc_06_asme1_rd.stp";
  Scene scene = parse_scene("shapes:\n  - step: {file: '" + file + "'}\n", "nist_ftc_06.yaml");
  fit_scene_to_chip(scene, ChipLimits{}, "test_pool");
  return scene;
}

// Golden and bit-identical under nearest and any, LT against AT, for each design (the
// pool's: P = 2, 4 nearest and P = 3 depth_first).
void check_structure(const std::string& name, const Scene& scene, const std::vector<Ray>& rays,
                     const std::vector<ArchParams>& designs = {pool(2), pool(4),
                                                               pool(3, PoolOrder::depth_first)},
                     bool same_cycles = false) {
  for (const HitPolicy hit : {HitPolicy::nearest, HitPolicy::any}) {
    IntersectParams params;
    params.max_depth = 8;
    params.hit = hit;
    for (const ArchParams& a : designs) {
      SCOPED_TRACE(name + (hit == HitPolicy::nearest ? " nearest" : " any") + design_name(a));
      const PoolRun lt = run_in_child(scene, rays, params, a, TimingMode::lt);
      const PoolRun at = run_in_child(scene, rays, params, a, TimingMode::at);
      const int hits = expect_golden_hits(scene, rays, params, lt, hit == HitPolicy::nearest);
      expect_golden_hits(scene, rays, params, at, hit == HitPolicy::nearest);
      EXPECT_GT(hits, 0) << "the rays hit nothing: the check is empty";
      std::cout << name << design_name(a) << ": elapsed LT " << lt.elapsed << " AT "
                << at.elapsed << "\n";
      EXPECT_NEAR(static_cast<double>(lt.elapsed), static_cast<double>(at.elapsed),
                  0.01 * static_cast<double>(at.elapsed));
      if (same_cycles) {
        EXPECT_EQ(lt.elapsed, at.elapsed) << "the PEs and lanes are processes in both modes";
      }
      ASSERT_TRUE(lt.pool.is_object());
      EXPECT_GT(stat(lt.pool, "traversals"), 0);
    }
  }
}

TEST(Pool, TeaSetIsGoldenAndLtAgreesWithAt) {
  const Scene scene = teapot_scene();
  check_structure("teapot", scene, grid_rays(scene.patches, 10, 8));
}

TEST(Pool, NistPartIsGoldenAndLtAgreesWithAt) {
#ifndef RBSIM_WITH_OCCT
  GTEST_SKIP() << "built without OpenCASCADE: no STEP reader";
#endif
  const Scene scene = nist_scene();
  check_structure("nist_ftc_06", scene, grid_rays(scene.patches, 8, 6));
}

// The number formats: the pool runs inside the golden format wrappers (unit domain,
// fixed-point pre-scaling), so fp32 and fixed point are golden too under `nearest`.
void check_formats(const ArchParams& design) {
  const Scene scene = teapot_scene();
  const std::vector<Ray> rays = grid_rays(scene.patches, 8, 6);
  for (const NumberFormat format : {NumberFormat::fp32, NumberFormat::fixed}) {
    SCOPED_TRACE(format == NumberFormat::fp32 ? "fp32" : "fixed");
    IntersectParams params;
    params.max_depth = 8;
    params.subdivision.arith.format = format;
    params.subdivision.arith.remedy = FactorRemedy::unit_knots;
    const PoolRun run = run_in_child(scene, rays, params, design, TimingMode::lt);
    EXPECT_GT(expect_golden_hits(scene, rays, params, run, true), 0);
  }
}

TEST(Pool, NumberFormatsAreGolden) { check_formats(pool(4)); }

// One PE taking the deepest subpatch first follows the staged order: the same leaves, so
// under `any` (and `first`) the same (t, u, v), and the same nodes subdivided.
TEST(Pool, OneDepthFirstPeIsTheStagedOrder) {
  const Scene scene = teapot_scene();
  const std::vector<Ray> rays = grid_rays(scene.patches, 8, 6);
  for (const HitPolicy hit : {HitPolicy::any, HitPolicy::first, HitPolicy::nearest}) {
    IntersectParams params;
    params.max_depth = 8;
    params.hit = hit;
    const PoolRun one = run_in_child(scene, rays, params, pool(1, PoolOrder::depth_first), TimingMode::lt);
    EXPECT_GT(expect_golden_hits(scene, rays, params, one, true), 0);
    for (std::size_t i = 0; i < rays.size() && i < one.hits.size(); ++i) {
      RayCounters counters;
      intersect_scene(scene, rays[i], params, counters);
      EXPECT_EQ(one.hits[i].counters.nodes, counters.nodes) << "ray " << i;
    }
  }
}

// P = 1: the pool subdivides only hit subpatches, as the stages do, on the same units; it
// saves the stacks' pushes and pops and pays no restores, so it is never slower, and the
// nearest order drops what the bound prunes.
TEST(Pool, OnePeAgainstTheStages) {
  const Scene scene = teapot_scene();
  const std::vector<Ray> rays = grid_rays(scene.patches, 8, 6);
  IntersectParams params;
  params.max_depth = 8;
  const PoolRun stages = run_in_child(scene, rays, params, ArchParams{}, TimingMode::lt);
  const PoolRun one = run_in_child(scene, rays, params, pool(1), TimingMode::lt);
  EXPECT_GT(expect_golden_hits(scene, rays, params, one, true), 0);
  EXPECT_TRUE(stages.pool.is_null()) << "the stages have no pool";
  std::cout << "stages " << stages.elapsed << " cycles, pool P=1 " << one.elapsed << "\n";
  EXPECT_LE(one.elapsed, stages.elapsed);
  EXPECT_GT(one.elapsed, stages.elapsed / 2) << "one PE does the same subdivisions";
  const PoolRun four = run_in_child(scene, rays, params, pool(4), TimingMode::lt);
  EXPECT_LT(four.elapsed, one.elapsed) << "four PEs share the work of a ray";
}

// The deadlock tests' frame (teapot, 8 x 6 rays, depth 10) on a design whose queue fills at
// once, in LT and in AT ([0], [1]): each run golden, and its queue spilled (else the test
// tests nothing).
std::array<PoolRun, 2> full_queue_runs(const ArchParams& design) {
  const Scene scene = teapot_scene();
  const std::vector<Ray> rays = grid_rays(scene.patches, 8, 6);
  IntersectParams params;
  params.max_depth = 10;
  std::array<PoolRun, 2> runs;
  for (const TimingMode mode : {TimingMode::lt, TimingMode::at}) {
    SCOPED_TRACE(mode == TimingMode::lt ? "lt" : "at");
    PoolRun& run = runs[mode == TimingMode::lt ? 0 : 1];
    run = run_in_child(scene, rays, params, design, mode);
    EXPECT_GT(expect_golden_hits(scene, rays, params, run, true), 0);
    if (!run.pool.is_object()) {
      ADD_FAILURE() << "no pool statistics";
      continue;
    }
    EXPECT_GT(stat(run.pool, "spills"), 0) << "the queue never filled: the test tests nothing";
  }
  return runs;
}

// Deadlock: a 4-entry queue (the least) with 4 PEs is full from the first subdivisions on,
// every PE waiting for the bus to spill; the frame ends, golden, in LT and AT alike.
TEST(Pool, FullQueueWithAllPesWaitingEnds) {
  for (const PoolRun& small : full_queue_runs(pool(4, PoolOrder::depth_first, 4))) {
    if (!small.pool.is_object()) continue;
    EXPECT_GT(stat(small.pool, "fills"), 0);
    ASSERT_EQ(small.pes.size(), 4u);
    for (const nlohmann::json& pe : small.pes) {
      EXPECT_GT(stat(pe, "idle_bus_cycles"), 0) << "a PE never waited for the bus";
      EXPECT_GT(stat(pe, "busy_cycles"), 0) << "a PE never worked";
    }
  }
}

// ---- unit_sharing shared (issue 22): the PEs share box_units / ray_box_units through
// round-robin arbiters. The decisions are the golden search's, so only time changes.

const std::vector<ArchParams> kSharedDesigns = {shared(2, 1, 1), shared(4, 2, 4, 0), shared(8, 4, 2, 2),
                                                shared(3, 3, 1, 1, 64, PoolOrder::depth_first)};

TEST(SharedUnits, TeaSetIsGoldenAndLtEqualsAt) {
  const Scene scene = teapot_scene();
  check_structure("teapot", scene, grid_rays(scene.patches, 10, 8), kSharedDesigns, true);
}

TEST(SharedUnits, NistPartIsGoldenAndLtEqualsAt) {
#ifndef RBSIM_WITH_OCCT
  GTEST_SKIP() << "built without OpenCASCADE: no STEP reader";
#endif
  const Scene scene = nist_scene();
  check_structure("nist_ftc_06", scene, grid_rays(scene.patches, 8, 6), kSharedDesigns, true);
}

TEST(SharedUnits, NumberFormatsAreGolden) { check_formats(shared(4, 2, 1)); }

// per_pe (the default) is the pool as main built it: these elapsed cycles were measured on
// main before the sharing existed (Pool.TeaSetIsGoldenAndLtAgreesWithAt's printout, 10 x 8
// tea-set rays, max_depth 8, nearest, lt).
TEST(SharedUnits, PerPeIsThePoolAsItWas) {
  const Scene scene = teapot_scene();
  const std::vector<Ray> rays = grid_rays(scene.patches, 10, 8);
  IntersectParams params;
  params.max_depth = 8;
  const ArchParams two = pool(2), four = pool(4), three = pool(3, PoolOrder::depth_first);
  EXPECT_EQ(two.subdivision.unit_sharing, UnitSharing::per_pe);
  EXPECT_EQ(run_in_child(scene, rays, params, two, TimingMode::lt).elapsed, 37654u);
  EXPECT_EQ(run_in_child(scene, rays, params, four, TimingMode::lt).elapsed, 37115u);
  EXPECT_EQ(run_in_child(scene, rays, params, three, TimingMode::at).elapsed, 37262u);
  const PoolRun per_pe = run_in_child(scene, rays, params, four, TimingMode::lt);
  EXPECT_TRUE(per_pe.box_units.empty()) << "per_pe has no pool-wide units";
  for (const nlohmann::json& pe : per_pe.pes) EXPECT_EQ(stat(pe, "idle_unit_cycles"), 0);
}

// One PE with a unit for each of its four lanes and a free arbiter: every lane is granted
// at its request, so the pool is per_pe's cycle for cycle, with the same box operations.
TEST(SharedUnits, OnePeWithFourFreeUnitsIsPerPe) {
  const Scene scene = teapot_scene();
  const std::vector<Ray> rays = grid_rays(scene.patches, 8, 6);
  IntersectParams params;
  params.max_depth = 8;
  const PoolRun own = run_in_child(scene, rays, params, pool(1), TimingMode::lt);
  const PoolRun free4 = run_in_child(scene, rays, params, shared(1, 4, 4, 0), TimingMode::lt);
  EXPECT_EQ(free4.elapsed, own.elapsed);
  EXPECT_EQ(free4.box_operations, own.box_operations);
  ASSERT_EQ(free4.pes.size(), 1u);
  EXPECT_EQ(stat(free4.pes[0], "idle_unit_cycles"), 0);
  const PoolRun slow = run_in_child(scene, rays, params, shared(1, 4, 4, 3), TimingMode::lt);
  EXPECT_GT(slow.elapsed, own.elapsed) << "3 cycles per grant cost time";
  EXPECT_GT(stat(slow.pes[0], "idle_unit_cycles"), 0);
}

// Fewer shared units are never faster on the same frame, and the per-unit stats add up:
// every box test runs on one shared unit (busy cycles sum to the boxes' cycles whatever
// N), each PE's cycles split into busy, no work, unit and bus waits.
TEST(SharedUnits, FewerUnitsAreNeverFaster) {
  const Scene scene = teapot_scene();
  const std::vector<Ray> rays = grid_rays(scene.patches, 8, 6);
  IntersectParams params;
  params.max_depth = 8;
  std::uint64_t more = 0;
  for (const int n : {16, 8, 4, 2, 1}) {
    SCOPED_TRACE("units " + std::to_string(n));
    const PoolRun run = run_in_child(scene, rays, params, shared(4, n, n), TimingMode::lt);
    EXPECT_GT(expect_golden_hits(scene, rays, params, run, true), 0);
    std::cout << "P=4 shared " << n << "/" << n << ": " << run.elapsed << " cycles\n";
    if (more > 0) {
      EXPECT_GE(run.elapsed, more) << "fewer units were faster";
    }
    more = run.elapsed;
    ASSERT_EQ(run.box_units.size(), static_cast<std::size_t>(n));
    ASSERT_EQ(run.ray_box_units.size(), static_cast<std::size_t>(n));
    std::int64_t tests = 0;
    for (const nlohmann::json& u : run.ray_box_units) tests += stat(u, "operations");
    EXPECT_GT(stat(run.ray_box_units.at(0), "busy_cycles"), 0) << "unit 0 (granted first) never worked";
    EXPECT_EQ(stat(run.arbiters.at("ray_box_arbiter"), "grants"), tests);
    std::int64_t boxes = 0;
    for (const nlohmann::json& u : run.box_units) boxes += stat(u, "operations");
    EXPECT_EQ(boxes, tests) << "one box per ray-box test";
    std::int64_t waited = 0;
    for (const nlohmann::json& pe : run.pes) {
      const std::int64_t sum = stat(pe, "busy_cycles") + stat(pe, "idle_no_work_cycles") +
                               stat(pe, "idle_unit_cycles") + stat(pe, "idle_bus_cycles");
      EXPECT_NEAR(static_cast<double>(sum), static_cast<double>(stat(run.pool, "elapsed_cycles")),
                  2.0 * static_cast<double>(stat(pe, "subpatches")) + 2.0);
      waited += stat(pe, "idle_unit_cycles");
    }
    if (n == 1) {
      EXPECT_GT(waited, 0) << "one unit for 16 lanes never made a PE wait";
    }
  }
}

// Deadlock: one shared box unit, 8 PEs and a 4-entry queue (full at once: every PE waits
// for the bus or the unit); the frame ends, golden, in LT and AT alike.
TEST(SharedUnits, OneUnitEightPesFullQueueEnds) {
  const std::array<PoolRun, 2> runs = full_queue_runs(shared(8, 1, 1, 1, 4, PoolOrder::depth_first));
  for (const PoolRun& small : runs) {
    if (!small.pool.is_object()) continue;
    EXPECT_GT(stat(small.arbiters.at("box_arbiter"), "contended_grants"), 0) << "the unit was never contended";
    ASSERT_EQ(small.pes.size(), 8u);
    for (const nlohmann::json& pe : small.pes) EXPECT_GT(stat(pe, "busy_cycles"), 0) << "a PE never worked";
  }
  EXPECT_EQ(runs[0].elapsed, runs[1].elapsed);
}

// ---- arch.subdivision.structure tree (the paper's §3 recursive alternative): L = 1..3.

TEST(Tree, TeaSetIsGoldenAndLtAgreesWithAt) {
  const Scene scene = teapot_scene();
  check_structure("teapot", scene, grid_rays(scene.patches, 10, 8), {tree(1), tree(2), tree(3)});
}

TEST(Tree, NistPartIsGoldenAndLtAgreesWithAt) {
#ifndef RBSIM_WITH_OCCT
  GTEST_SKIP() << "built without OpenCASCADE: no STEP reader";
#endif
  const Scene scene = nist_scene();
  check_structure("nist_ftc_06", scene, grid_rays(scene.patches, 8, 6), {tree(1), tree(2), tree(3)});
}

// fp32 and fixed point run inside the same golden format wrappers as the pool's.
TEST(Tree, NumberFormatsAreGolden) { check_formats(tree(2)); }

// Per level: the PE-cycles add up (busy + idle while the level ran + bus + no work = PEs x
// the tree's cycles), each level has 4^l PEs, and a deeper level is less used than the one
// above it (§3's objection: most quadrants of a level are unhit). One level is one PE on
// the nearest-first queue: the pool's P = 1, cycle for cycle.
TEST(Tree, LevelsAddUpAndDeeperLevelsIdle) {
  const Scene scene = teapot_scene();
  const std::vector<Ray> rays = grid_rays(scene.patches, 8, 6);
  IntersectParams params;
  params.max_depth = 8;
  const PoolRun three = run_in_child(scene, rays, params, tree(3), TimingMode::lt);
  ASSERT_EQ(three.levels.size(), 3u);
  double above = 1.0;
  for (int level = 1; level <= 3; ++level) {
    SCOPED_TRACE("level " + std::to_string(level));
    const nlohmann::json& g = three.levels[static_cast<std::size_t>(level - 1)];
    const std::int64_t pes = stat(g, "pes");
    EXPECT_EQ(pes, std::int64_t{1} << (2 * level));
    EXPECT_EQ(stat(g, "pe_busy_cycles") + stat(g, "idle_level_cycles") + stat(g, "idle_bus_cycles") +
                  stat(g, "idle_no_work_cycles"),
              pes * stat(g, "active_cycles"));
    EXPECT_EQ(stat(g, "active_cycles"), stat(three.pool, "elapsed_cycles"));
    EXPECT_GT(stat(g, "subpatches"), 0);
    EXPECT_NEAR(static_cast<double>(stat(g, "busy_cycles")),
                static_cast<double>(stat(g, "pe_busy_cycles")) / static_cast<double>(pes), 1.0);
    const double used = g.at("active_utilization").at("value").get<double>();
    EXPECT_GT(used, 0.0);
    EXPECT_LT(used, above) << "a deeper level is busier than the one above it";
    above = used;
  }
  const PoolRun one = run_in_child(scene, rays, params, tree(1), TimingMode::lt);
  const PoolRun pe = run_in_child(scene, rays, params, pool(1), TimingMode::lt);
  EXPECT_GT(expect_golden_hits(scene, rays, params, one, true), 0);
  EXPECT_EQ(one.elapsed, pe.elapsed) << "one level is the nearest-first queue on one unit";
  EXPECT_LT(three.elapsed, one.elapsed) << "three levels subdivide a feed's levels in parallel";
}

// A 4-entry re-feed queue: every feed of 3 levels spills; the frame ends, golden, LT = AT.
TEST(Tree, FullQueueEnds) {
  const std::array<PoolRun, 2> runs = full_queue_runs(tree(3, 4));
  ASSERT_FALSE(runs[0].levels.empty());
  EXPECT_GT(stat(runs[0].levels.at(0), "idle_bus_cycles"), 0);
  EXPECT_NEAR(static_cast<double>(runs[0].elapsed), static_cast<double>(runs[1].elapsed),
              0.01 * static_cast<double>(runs[1].elapsed));
}

}  // namespace
}  // namespace rbsim::tlm
