// Every skip.* switch of the settings registry (looped over, so a new
// switch is tested as soon as it is registered) renders the small reference frame (default
// scene, 48x36, golden model) with the switch off and with all defaults: the images must be
// identical, or within the switch's stated tolerance below, and what the switch saves must
// show: its skip_savings() counters (report.h) are larger with it on, and the work measure
// named here for it is lower. Measured (this test prints it): every switch, adaptive depth
// included, gives the identical 48x36 frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "render/image_io.h"
#include "render/renderer.h"
#include "render/report.h"
#include "render/run_config.h"
#include "scene/settings.h"
#include "engine/trace_engine.h"

namespace rbsim {
namespace {

const std::string kReference =
    std::string(RBSIM_SOURCE_DIR) + "/testbenches/render/reference/reference.yaml";

// How far the frame with a switch off may be from the default one. Identical unless
// listed: a skip that only avoids work must not change a pixel.
struct Tolerance {
  int max_channel = 0;            // largest 8-bit tone-mapped channel difference
  double max_diff_fraction = 0.0; // pixels with any channel or patch id different
};

// skip.adaptive_depth: a stop is kept only where Newton converges from the coarse node
// (intersect.h), i.e. on an exact crossing, so a hit moves only where Newton from the
// coarse cell lands on a different crossing than from the full-depth cell: at silhouettes
// and patch seams (a grazing ray crosses the surface twice within one footprint), or where
// the full-depth box fallback gave t_near instead of the crossing. Those are sub-pixel
// features: a few pixels, each a different shade or patch. Measured on this frame: 0 of
// 1728 pixels differ; the bound allows 1% of the pixels (17), any amount each (a pixel
// that changes patch changes colour entirely), for seams another libm rounds differently.
const std::map<std::string, Tolerance> kTolerances = {
    {"skip.adaptive_depth", {255, 0.01}},
};

// The work a switch saves, as one number of the frame (lower with the switch on).
using WorkMeasure = std::int64_t (*)(const FrameStats&);
const std::map<std::string, WorkMeasure> kWork = {
    {"skip.adaptive_depth", [](const FrameStats& s) { return s.chip.nodes; }},
    {"skip.any_hit",
     [](const FrameStats& s) { return s.nodes_by_kind[static_cast<std::size_t>(RayKind::shadow)]; }},
    {"skip.host_bvh", [](const FrameStats& s) { return s.query.candidates; }},
};

struct Rendered {
  Frame frame{0, 0};
  RunConfig config;
  EngineReport engine;
};

Rendered render(const std::vector<std::string>& sets) {
  Rendered r;
  r.config = load_run_config(kReference, sets);
  GoldenEngine engine(r.config.scene, r.config.settings.intersect, r.config.settings.skip);
  r.frame = render_frame(r.config, engine);
  r.engine = engine.report();
  return r;
}

std::vector<std::string> skip_keys() {
  std::vector<std::string> keys;
  for (const Setting& s : settings_registry().all()) {
    if (s.group() == "skip") keys.push_back(s.key);
  }
  return keys;
}

struct ImageDiff {
  int max_channel = 0;
  int pixels = 0;  // pixels with any channel or the patch id different
};

ImageDiff compare(const Frame& a, const Frame& b) {
  ImageDiff d;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const PixelSample& p = a.pixels[i];
    const PixelSample& q = b.pixels[i];
    const int dr = std::abs(tone_map(p.r) - tone_map(q.r));
    const int dg = std::abs(tone_map(p.g) - tone_map(q.g));
    const int db = std::abs(tone_map(p.b) - tone_map(q.b));
    const int m = std::max({dr, dg, db});
    d.max_channel = std::max(d.max_channel, m);
    if (m > 0 || p.patch != q.patch) ++d.pixels;
  }
  return d;
}

TEST(Skips, TheRegistryHasTheSwitchesOfIssue5AllOnByDefault) {
  const std::vector<std::string> keys = skip_keys();
  for (const char* key : {"skip.host_bvh", "skip.adaptive_depth", "skip.any_hit"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  }
  const Settings defaults;
  for (const std::string& key : keys) {
    EXPECT_EQ(settings_registry().find(key)->format(defaults), "true") << key;
  }
}

TEST(Skips, EverySwitchOffGivesTheSameImageAndMoreWork) {
  const Rendered on = render({});
  ASSERT_FALSE(on.frame.partial());
  ASSERT_GT(on.frame.stats.primary_hits, 48 * 36 / 2);
  for (const std::string& key : skip_keys()) {
    SCOPED_TRACE(key);
    const Rendered off = render({key + "=false"});
    const ImageDiff d = compare(on.frame, off.frame);
    const auto tol = kTolerances.find(key);
    const Tolerance t = tol == kTolerances.end() ? Tolerance{} : tol->second;
    const double fraction = static_cast<double>(d.pixels) / static_cast<double>(on.frame.pixels.size());
    std::printf("%-22s differing pixels %d of %zu (%.4f), max 8-bit channel difference %d\n",
                key.c_str(), d.pixels, on.frame.pixels.size(), fraction, d.max_channel);
    EXPECT_LE(d.max_channel, t.max_channel);
    EXPECT_LE(fraction, t.max_diff_fraction);
    // What the switch saved: every counter golden measures is larger with it on.
    int rows = 0;
    for (const SkipSaving& row : skip_savings()) {
      if (row.key != key) continue;
      ++rows;
      const std::int64_t a = row.value(on.config, on.frame.stats, on.engine);
      const std::int64_t b = row.value(off.config, off.frame.stats, off.engine);
      std::printf("  %-26s on %lld  off %lld\n", row.counter, static_cast<long long>(a),
                  static_cast<long long>(b));
      if (row.chip_only) continue;  // a chip-engine counter: 0 in golden either way
      EXPECT_GT(a, b) << row.counter;
    }
    // A switch whose savings only a chip engine counts (EngineReport::counters) has no
    // golden row yet; its image is still checked above.
    if (rows == 0) std::printf("  no golden-measurable skip_savings() row\n");
    const auto work = kWork.find(key);
    if (work != kWork.end()) {
      const std::int64_t a = work->second(on.frame.stats), b = work->second(off.frame.stats);
      std::printf("  work                       on %lld  off %lld\n", static_cast<long long>(a),
                  static_cast<long long>(b));
      EXPECT_LT(a, b);
    }
  }
}

}  // namespace
}  // namespace rbsim

namespace rbsim {
namespace {

TEST(Skips, ReportJsonAndStatsListEverySwitchWithItsSavings) {
  const Rendered r = render({"skip.any_hit=false"});
  const RunInfo info;
  const nlohmann::json j = make_report(r.config, r.frame, r.engine, info);
  const std::string text = make_stats_text(r.config, r.frame, r.engine, info);
  for (const std::string& key : skip_keys()) {
    const std::string name = key.substr(5);
    ASSERT_TRUE(j["skip"].contains(name)) << key;
    EXPECT_EQ(j["skip"][name]["value"].get<bool>(), key != "skip.any_hit") << key;
    EXPECT_NE(text.find("\n" + name + " "), std::string::npos) << key;
  }
  EXPECT_GT(j["skip"]["adaptive_depth"]["saved"]["leaves_stopped_early"].get<std::int64_t>(), 0);
  EXPECT_EQ(j["skip"]["any_hit"]["saved"]["shadow_first_hit_exits"].get<std::int64_t>(), 0);
  EXPECT_EQ(j["counters"]["adaptive_stops"].get<std::int64_t>(),
            j["skip"]["adaptive_depth"]["saved"]["leaves_stopped_early"].get<std::int64_t>());
}

}  // namespace
}  // namespace rbsim
