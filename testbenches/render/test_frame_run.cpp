// The pieces of a multi-process run that must be exact: per-ray histogram bins, the merge
// of worker engine reports (their JSON form and the engine's merger), merging
// tiles rendered in any order, and the progress line.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "render/progress.h"
#include "render/renderer.h"
#include "render/run_config.h"
#include <nlohmann/json.hpp>

#include "engine/trace_engine.h"

namespace rbsim {
namespace {

TEST(FrameRun, HistogramBinsArePowersOfTwo) {
  EXPECT_EQ(histogram_bin(0), 0u);
  EXPECT_EQ(histogram_bin(1), 1u);
  EXPECT_EQ(histogram_bin(2), 2u);
  EXPECT_EQ(histogram_bin(3), 2u);
  EXPECT_EQ(histogram_bin(4), 3u);
  EXPECT_EQ(histogram_bin(1023), 10u);
  EXPECT_EQ(histogram_bin(1024), 11u);
  EXPECT_EQ(histogram_bin(~0ull), kHistogramBins - 1);
}

TEST(FrameRun, EngineReportsTravelAsJsonAndMergeThroughTheEnginesMerger) {
  EngineReport a, b;
  a.model = b.model = "lt";
  a.clock_hz = b.clock_hz = 1e8;
  a.units["top.box"] = {300, 0.3};
  a.elapsed_cycles = 1000;
  b.units["top.box"] = {100, 0.05};
  b.elapsed_cycles = 2000;
  a.cp.spills = 2;
  b.path.offchip_read_bytes = 64;
  a.host_interface_bytes = 10;
  a.counters["pipeline_events"] = 7;
  a.stats_text = "worker a\n";
  a.state = "1";
  b.state = "2";
  // The --jobs pipe carries the JSON form: it reads back to the same report.
  const EngineReport back = engine_report_from_json(to_json(a));
  EXPECT_EQ(to_json(back), to_json(a));
  EXPECT_EQ(back.units.at("top.box").busy_cycles, 300u);
  EXPECT_EQ(back.cp.spills, 2);
  EXPECT_EQ(back.counters.at("pipeline_events"), 7);
  // An engine with units merges through its own merger (the chip: sim::stats rules).
  EXPECT_THROW(merge_engine_reports({a, b}), std::logic_error);
  register_engine_merger("lt", [](const std::vector<EngineReport>& parts) {
    EngineReport m = parts.front();
    m.stats_text = "merged";
    for (const EngineReport& p : parts) m.stats_text += " " + p.state;
    return m;
  });
  EXPECT_EQ(merge_engine_reports({a, b}).stats_text, "merged 1 2");
  register_engine_merger("lt", {});
  // Without units (golden): counters and traffic add, the one text is kept.
  a.units.clear();
  b.units.clear();
  b.stats_text = a.stats_text;
  b.cp.spills = 3;
  const EngineReport m = merge_engine_reports({a, b});
  EXPECT_EQ(m.cp.spills, 5);
  EXPECT_EQ(m.path.offchip_read_bytes, 64);
  EXPECT_EQ(m.elapsed_cycles, 3000u);
  EXPECT_EQ(m.stats_text, "worker a\n");
}

TEST(FrameRun, TilesMergedInAnyOrderGiveTheSameFrame) {
  const RunConfig c = parse_run_config(R"(
camera: {position: [0, -6, 1], look_at: [0, 0, 0], width: 20, height: 14}
render: {max_depth: 1, tile_size: 6}
intersect: {max_depth: 6}
lights: [{point: {position: [-5, -5, 8]}}]
materials: {default: {type: phong, color: [0.6, 0.6, 0.6], ks: 0.3, reflectance: 0.5}}
shapes: [{sphere: {center: [0, 0, 0], radius: 1}}, {torus: {center: [1.5, 0, 0], axis: [0, 0, 1], major_radius: 1, minor_radius: 0.3}}]
)", "<test>");
  GoldenEngine engine(c.scene, c.settings.intersect, c.settings.skip);
  const Frame in_order = render_frame(c, engine);
  Renderer renderer(c, engine);
  std::vector<Tile> tiles = make_tiles(20, 14, 6);
  ASSERT_EQ(tiles.size(), 12u);
  Frame reversed(20, 14);
  reversed.tiles_total = static_cast<int>(tiles.size());
  for (auto it = tiles.rbegin(); it != tiles.rend(); ++it) reversed.merge(renderer.render_tile(*it));
  EXPECT_FALSE(reversed.partial());
  ASSERT_EQ(reversed.pixels.size(), in_order.pixels.size());
  for (std::size_t i = 0; i < in_order.pixels.size(); ++i) {
    EXPECT_EQ(std::memcmp(&reversed.pixels[i], &in_order.pixels[i], sizeof(PixelSample)), 0) << i;
  }
  EXPECT_EQ(reversed.stats.nodes_per_ray, in_order.stats.nodes_per_ray);
  EXPECT_EQ(reversed.stats.chip.nodes, in_order.stats.chip.nodes);
  EXPECT_EQ(reversed.stats.chip.path_max_depth, in_order.stats.chip.path_max_depth);
  std::int64_t rays = 0;
  for (std::int64_t n : in_order.stats.nodes_per_ray) rays += n;
  EXPECT_EQ(rays, in_order.stats.rays[0] + in_order.stats.rays[1] + in_order.stats.rays[2]);
  EXPECT_GT(in_order.stats.rays[2], 0);  // the histogram covers reflection rays too
}

TEST(FrameRun, ProgressLineCountsFullRowsAndRates) {
  Frame f(10, 8);
  f.tiles_total = 4;
  TileResult t;
  t.tile = Tile{0, 0, 10, 3};
  t.pixels.resize(30);
  t.stats.tiles = 1;
  t.stats.pixels = 30;
  t.stats.rays[0] = 30;
  t.stats.rays[1] = 10;
  f.merge(t);
  t.tile = Tile{0, 3, 5, 5};  // half of rows 3-4: not full rows
  t.pixels.resize(10);
  t.stats.pixels = 10;
  f.merge(t);
  EXPECT_EQ(rows_done(f), 3);
  const std::string line = Progress::line(f, 2.0);
  EXPECT_NE(line.find("rows 3/8"), std::string::npos) << line;
  EXPECT_NE(line.find("tiles 2/4"), std::string::npos) << line;
  EXPECT_NE(line.find(" 50%"), std::string::npos) << line;
  EXPECT_NE(line.find("40 rays/s"), std::string::npos) << line;  // 80 rays in 2 s
  EXPECT_NE(line.find("ETA 2 s"), std::string::npos) << line;
  // A non-terminal progress prints nothing before its first period has passed.
  std::FILE* sink = std::tmpfile();
  ASSERT_NE(sink, nullptr);
  Progress plain(sink, false, 3600.0);
  plain.update(f);
  plain.finish();
  EXPECT_EQ(std::ftell(sink), 0L);
  std::fclose(sink);
}

}  // namespace
}  // namespace rbsim
