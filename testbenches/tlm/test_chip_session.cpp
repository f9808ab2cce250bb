// ChipSession (one elaboration, many batches), ChipEngine (the renderer's lt engine) and
// the architecture resolution behind --arch / --set arch.KEY=VALUE. Each TEST that
// elaborates builds one session (gtest_discover_tests runs each test in its own process).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chip/chip_engine.h"
#include "chip/chip_session.h"
#include "scene/query.h"
#include "scene/settings.h"
#include "sim/stats.h"
#include "golden/teaset.h"

namespace rbsim::tlm {
namespace {

namespace fs = std::filesystem;

Scene teapot_scene() {
  Scene scene;
  scene.add_shape(ShapeKind::patch, teapot());
  return scene;
}

// A pinhole grid at the teapot (the outer rays miss).
std::vector<Ray> grid(int n) {
  std::vector<Ray> rays;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Ray r;
      r.origin = Vec3(0.0, -10.0, 2.0);
      r.direction =
          Vec3(0.3 * (2.0 * (i + 0.5) / n - 1.0), 1.0, 0.3 * (2.0 * (j + 0.5) / n - 1.0) - 0.05);
      rays.push_back(r);
    }
  return rays;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every ray of `chip` equals the golden scene query under its policy, bit for bit.
int expect_golden(const Scene& scene, const std::vector<Ray>& rays,
                  const std::vector<HitPolicy>& policies, const IntersectParams& params,
                  const std::vector<TraceResult>& chip) {
  EXPECT_EQ(chip.size(), rays.size());
  int hits = 0;
  for (std::size_t i = 0; i < rays.size() && i < chip.size(); ++i) {
    IntersectParams p = params;
    p.hit = policies.empty() ? params.hit : policies[i];
    RayCounters counters;
    QueryCounters query;
    const SceneHit g = intersect_scene(
        scene, rays[i], p, counters,
        [&](int patch, const Ray& r, RayCounters& c) {
          return intersect_patch(scene.patches[static_cast<std::size_t>(patch)], r, p, c);
        },
        QueryOptions{}, &query);
    const TraceResult& c = chip[i];
    EXPECT_EQ(c.hit, g.hit) << i;
    EXPECT_TRUE(same_bits(c.t, g.t) && same_bits(c.u, g.u) && same_bits(c.v, g.v)) << i;
    EXPECT_EQ(c.patch, g.patch) << i;
    EXPECT_EQ(c.counters.nodes, counters.nodes) << i;
    EXPECT_EQ(c.query.candidates, query.candidates) << i;
    if (g.hit) {
      ++hits;
      EXPECT_GT(c.cycles, 0u) << i;
    }
  }
  return hits;
}

TEST(ChipSession, SeveralBatchesWithMixedPoliciesMatchGolden) {
  const Scene scene = teapot_scene();
  IntersectParams params;
  params.max_depth = 10;
  ChipSession session(scene, params, ArchParams{}, TimingMode::lt);
  const std::vector<Ray> all = grid(16);
  std::vector<TraceResult> out;
  int hits = 0;
  std::uint64_t ray_cycles = 0, last = 0;
  // Batches of 100, 1 and the rest; the middle batches alternate nearest and any.
  const std::size_t cuts[] = {0, 100, 101, 180, all.size()};
  for (std::size_t b = 0; b + 1 < std::size(cuts); ++b) {
    const std::vector<Ray> rays(all.begin() + static_cast<std::ptrdiff_t>(cuts[b]),
                                all.begin() + static_cast<std::ptrdiff_t>(cuts[b + 1]));
    std::vector<HitPolicy> policies;
    if (b == 2)
      for (std::size_t i = 0; i < rays.size(); ++i)
        policies.push_back(i % 3 == 0 ? HitPolicy::any : HitPolicy::nearest);
    session.run(rays, policies, out);
    hits += expect_golden(scene, rays, policies, params, out);
    for (const TraceResult& r : out) ray_cycles += r.cycles;
    // Simulated time only moves forward, by at least the batch's ray cycles.
    EXPECT_GT(session.cycles(), last);
    last = session.cycles();
  }
  EXPECT_GT(hits, 40);
  EXPECT_EQ(session.rays(), all.size());
  EXPECT_GE(session.cycles(), ray_cycles);
  EXPECT_THROW(ChipSession(scene, params, ArchParams{}, TimingMode::lt), std::logic_error);
}

TEST(ChipSession, PerRayStackTrafficAddsUpToTheStackStats) {
  const Scene scene = teapot_scene();
  const ArchParams arch = resolve_arch("small_stack");
  ChipSession session(scene, IntersectParams{}, arch, TimingMode::lt);
  const std::vector<TraceResult> out = session.run(grid(12));
  StackTraffic cp, path;
  for (const TraceResult& r : out) {
    cp.spills += r.cp.spills;
    cp.fills += r.cp.fills;
    cp.offchip_write_bytes += r.cp.offchip_write_bytes;
    path.spills += r.path.spills;
  }
  std::stringstream text(session.stats_text());
  std::map<std::string, std::int64_t> stats;
  for (std::string name, value; text >> name >> value; text.ignore(1 << 20, '\n')) {
    try {
      stats[name] = std::stoll(value);
    } catch (...) {
    }
  }
  EXPECT_GT(cp.spills, 0);  // 2-entry control-point stack: the point of small_stack
  EXPECT_EQ(cp.spills, stats["top.control_point_stack.spills"]);
  EXPECT_EQ(cp.fills, stats["top.control_point_stack.fills"]);
  EXPECT_EQ(cp.offchip_write_bytes, stats["top.control_point_stack.offchip_bytes_written"]);
  EXPECT_EQ(path.spills, stats["top.path_stack.spills"]);
}

TEST(ChipEngine, TracesBatchesAndReportsUnitsAndStacks) {
  const Scene scene = teapot_scene();
  Settings settings;
  settings.render.model = RenderModel::lt;
  register_chip_engines();
  RenderModel used = RenderModel::golden;
  const EngineSetup setup{scene, settings, "small_stack", "", {}};
  const std::unique_ptr<TraceEngine> engine = make_trace_engine(setup, used);
  ASSERT_EQ(used, RenderModel::lt);
  std::vector<RayQuery> batch;
  for (const Ray& r : grid(10)) batch.push_back({r, HitPolicy::nearest, RayKind::primary});
  std::vector<TraceResult> results;
  std::uint64_t cycles = 0;
  int hits = 0;
  for (int pass = 0; pass < 2; ++pass) {
    engine->trace(batch, results);
    ASSERT_EQ(results.size(), batch.size());
    for (const TraceResult& r : results) {
      cycles += r.cycles;
      hits += r.hit ? 1 : 0;
    }
  }
  EXPECT_GT(hits, 20);
  const EngineReport rep = engine->report();
  EXPECT_EQ(rep.model, "lt");
  EXPECT_DOUBLE_EQ(rep.clock_hz, 20e6);
  EXPECT_GE(rep.elapsed_cycles, cycles);
  ASSERT_TRUE(rep.units.count("top.subdivision.bisect_u"));
  ASSERT_TRUE(rep.units.count("top.subdivision.ray_box_unit_3"));
  for (const auto& [path, u] : rep.units) {
    EXPECT_GE(u.utilization, 0.0) << path;
    EXPECT_LE(u.utilization, 1.0) << path;
  }
  EXPECT_GT(rep.units.at("top.subdivision.bisect_u").utilization, 0.0);
  EXPECT_GT(rep.cp.spills, 0);
  EXPECT_GT(rep.cp.offchip_write_bytes, 0);
  EXPECT_GT(rep.host_interface_bytes, 0);
  EXPECT_NE(rep.stats_text.find("top.controller.rays"), std::string::npos);

  // The --jobs merger: one process's state merges to its own text (every formula has a
  // rule), and two equal halves merge to counts that add, maxima and formulas that stay.
  const nlohmann::json state = nlohmann::json::parse(rep.state);
  const auto merged_text = [](const std::vector<nlohmann::json>& states,
                              const std::vector<std::uint64_t>& elapsed) {
    return sim::stats::text_of_state(sim::stats::merge_states(states, elapsed));
  };
  // The text adds the groups top.area and top.energy (area_energy.h), which are evaluated
  // from the state, not part of it.
  std::string without_cost;
  std::istringstream rep_lines(rep.stats_text);
  int cost_lines = 0;
  for (std::string l; std::getline(rep_lines, l);) {
    const bool cost = l.rfind("top.area.", 0) == 0 || l.rfind("top.energy.", 0) == 0;
    cost_lines += cost ? 1 : 0;
    if (!cost) without_cost += l + "\n";
  }
  EXPECT_GT(cost_lines, 2);
  EXPECT_EQ(merged_text({state}, {rep.elapsed_cycles}), without_cost);
  const std::string twice = merged_text({state, state}, {rep.elapsed_cycles, rep.elapsed_cycles});
  const auto line = [](const std::string& text, const std::string& name) {
    const std::size_t at = text.find("\n" + name + " ");
    return at == std::string::npos ? std::string("missing")
                                   : text.substr(at + 1, text.find('\n', at + 1) - at - 1);
  };
  const auto value = [&](const std::string& text, const std::string& name) {
    std::istringstream in(line(text, name));
    std::string key;
    double v = -1.0;
    in >> key >> v;
    return v;
  };
  const std::string& one = rep.stats_text;
  for (const char* count : {"top.controller.rays", "top.control_point_stack.spills",
                            "top.controller.cycles_per_ray.count",
                            "top.controller.cycles_per_ray::0-999"})
    EXPECT_EQ(value(twice, count), 2 * value(one, count)) << count;
  for (const char* same :
       {"top.control_point_stack.max_depth", "top.controller.cycles_per_ray.max",
        "top.controller.cycles_per_ray.min", "top.controller.mean_cycles_per_ray",
        "top.control_point_stack.hit_rate", "top.subdivision.bisect_u.utilization"})
    EXPECT_EQ(line(twice, same), line(one, same)) << same;
  EXPECT_GT(value(one, "top.control_point_stack.max_depth"), 0.0);
  EXPECT_GT(value(one, "top.control_point_stack.hit_rate"), 0.0);
  EXPECT_THROW(merged_text({state, nlohmann::json::array()}, {1, 1}), std::logic_error);
}

TEST(ArchResolve, BuiltinConfigsAreTheFilesAndBaselineIsTheDefault) {
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(RBSIM_SOURCE_DIR) / "configs" / "arch"))
    if (e.path().extension() == ".yaml") files.insert(e.path().stem().string());
  std::set<std::string> names;
  for (const auto& [name, text] : builtin_arch_configs()) {
    names.insert(name);
    std::ifstream in(fs::path(RBSIM_SOURCE_DIR) / "configs" / "arch" / (name + ".yaml"));
    std::ostringstream file;
    file << in.rdbuf();
    EXPECT_EQ(text, file.str()) << name;
  }
  EXPECT_EQ(names, files);
  EXPECT_EQ(to_json(resolve_arch("baseline")), to_json(ArchParams{}));
  EXPECT_EQ(arch_source_name("baseline"), "configs/arch/baseline.yaml");
  // A path resolves as a file, the same text as the built-in.
  const std::string path = std::string(RBSIM_SOURCE_DIR) + "/configs/arch/small_stack.yaml";
  EXPECT_EQ(to_json(resolve_arch(path)), to_json(resolve_arch("small_stack")));
}

// Overrides apply to the file's resolved keys: a base named relative to the file is found
// from any working directory, with or without --set arch.
TEST(ArchResolve, OverridesOfAFileWithARelativeBase) {
  const fs::path dir = fs::path(RBSIM_BINARY_DIR) / "arch_resolve_relative_base";
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "sub" / "b.yaml") << "base: small_stack\nname: bee\n";
  std::ofstream(dir / "a.yaml") << "base: sub/b.yaml\nclock_mhz: 30\n";
  const std::string a = (dir / "a.yaml").string();
  const ArchParams plain = resolve_arch(a);
  const ArchParams set = resolve_arch(a, {"quantum_ns=7", "path_stack.low_watermark=1"});
  EXPECT_EQ(plain.name, "bee");
  EXPECT_EQ(set.name, "bee");
  EXPECT_EQ(set.clock_mhz, 30.0);
  EXPECT_EQ(set.quantum_ns, 7.0);
  EXPECT_EQ(set.path_stack.low_watermark, 1);
  EXPECT_EQ(set.path_stack.onchip_entries, resolve_arch("small_stack").path_stack.onchip_entries);
  fs::remove_all(dir);
}

TEST(ArchResolve, OverridesOverlayTheYamlTree) {
  const ArchParams a = resolve_arch(
      "small_stack", {"path_stack.onchip_entries=80", "path_stack.high_watermark=80",
                      "subdivision.bisecting_unit.unit=serial", "clock_mhz=33.5",
                      "subdivision.box_unit.pipelined=false"});
  EXPECT_EQ(a.name, "small_stack");
  EXPECT_EQ(a.path_stack.onchip_entries, 80);
  EXPECT_EQ(a.path_stack.high_watermark, 80);
  EXPECT_EQ(a.subdivision.bisecting_unit.datapath.unit, datapath::UnitKind::serial);
  EXPECT_DOUBLE_EQ(a.clock_mhz, 33.5);
  EXPECT_FALSE(a.subdivision.box_unit.pipelined);
  EXPECT_EQ(a.control_point_stack.onchip_entries, resolve_arch("small_stack").control_point_stack.onchip_entries);
  const auto message = [](const std::vector<std::string>& sets) -> std::string {
    try {
      resolve_arch("baseline", sets);
    } catch (const ArchError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message({"sorter.cycles=1"}), "--set arch.sorter.cycles=1: unknown key 'sorter'");
  EXPECT_EQ(message({"subdivision.box_unit.pipelined=maybe"}),
            "--set arch.subdivision.box_unit.pipelined=maybe: subdivision.box_unit.pipelined: "
            "'maybe' is not true or false");
  EXPECT_EQ(message({"clock_mhz.x=1"}), "--set arch.clock_mhz.x=1: 'clock_mhz' is a value, not a section");
  EXPECT_EQ(message({"clock_mhz"}), "--set arch.clock_mhz: expected arch.KEY=VALUE");
  EXPECT_EQ(message({"a..b=1"}), "--set arch.a..b=1: empty key component in 'a..b'");
  EXPECT_EQ(message({"base=small_stack"}),
            "--set arch.base=small_stack: base names a file's starting architecture, not a key "
            "(choose the architecture with --arch or a run config's arch:)");
}

TEST(ArchResolve, EveryKeyHasAMeaningAndAcceptsItsDefault) {
  const std::vector<ArchKey> keys = arch_keys();
  EXPECT_GE(keys.size(), 38u);
  const nlohmann::json baseline = to_json(ArchParams{});
  for (const ArchKey& k : keys) {
    EXPECT_FALSE(k.meaning.empty()) << k.key << ": give it a meaning in arch_params.cpp's key table";
    // The parser reads every key of the table (an override with its default changes nothing).
    EXPECT_EQ(to_json(resolve_arch("baseline", {k.key + "=" + k.default_value})), baseline) << k.key;
  }
}

TEST(ArchResolve, KeptResultsFollowTheFileTextAndErrorsRepeat) {
  // resolve_arch keeps its results (the sweep planner resolves every point): a file edited
  // between two calls resolves to its new text, and a bad override fails every time.
  const fs::path dir = fs::temp_directory_path() / ("rbsim-arch-memo-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "a.yaml").string();
  const auto write = [&](const std::string& text) {
    std::ofstream out(file, std::ios::trunc);
    out << text;
  };
  write("name: first\nclock_mhz: 20\n");
  EXPECT_DOUBLE_EQ(resolve_arch(file).clock_mhz, 20);
  EXPECT_DOUBLE_EQ(resolve_arch(file, {"clock_mhz=30"}).clock_mhz, 30);
  write("name: second\nclock_mhz: 25\n");
  EXPECT_EQ(resolve_arch(file).name, "second");
  EXPECT_DOUBLE_EQ(resolve_arch(file).clock_mhz, 25);
  EXPECT_DOUBLE_EQ(resolve_arch(file, {"clock_mhz=30"}).clock_mhz, 30);
  for (int i = 0; i < 2; ++i) EXPECT_THROW(resolve_arch(file, {"clock_mhz=-1"}), ArchError) << i;
  fs::remove_all(dir);
}

TEST(ArchResolve, DocsDocumentEveryKey) {
  std::ifstream in(fs::path(RBSIM_SOURCE_DIR) / "docs" / "usage" / "arch.md");
  std::ostringstream doc;
  doc << in.rdbuf();
  EXPECT_NE(doc.str().find(arch_keys_markdown()), std::string::npos)
      << "docs/usage/arch.md's key table differs from `rbsim rays --list-arch-keys`";
}

TEST(ArchResolve, ResolvedYamlReadsBackToTheSameParams) {
  const ArchParams a = resolve_arch("small_stack", {"offchip_memory.latency_cycles=7"});
  EXPECT_EQ(to_json(parse_arch_params(arch_yaml(a), "resolved")), to_json(a));
}

}  // namespace
}  // namespace rbsim::tlm
