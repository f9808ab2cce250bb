// Whitted shading sanity: a lit sphere's brightest pixel faces the light, a shadowed point
// gets only the ambient term, and tiles give the same pixels whatever their size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "render/renderer.h"
#include "render/run_config.h"
#include "engine/trace_engine.h"

namespace rbsim {
namespace {

RunConfig config_of(const std::string& yaml) { return parse_run_config(yaml, "<test>"); }

Frame render(const RunConfig& c) {
  GoldenEngine engine(c.scene, c.settings.intersect, c.settings.skip);
  return render_frame(c, engine);
}

// The brightest pixel (red channel; the first of equals).
const PixelSample& brightest(const Frame& f) {
  return *std::max_element(f.pixels.begin(), f.pixels.end(),
                           [](const PixelSample& a, const PixelSample& b) { return a.r < b.r; });
}

TEST(Shading, BrightestPixelOfALitSphereFacesTheLight) {
  const RunConfig c = config_of(R"(
camera: {position: [0, -6, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov_degrees: 30,
         width: 40, height: 40}
render: {ambient: 0.05, max_depth: 0}
intersect: {max_depth: 8}
lights: [{point: {position: [-20, -20, 20]}}]
shapes: [{sphere: {center: [0, 0, 0], radius: 1}}]
)");
  const Frame f = render(c);
  const PixelSample& p = brightest(f);
  ASSERT_GE(p.patch, 0.0f);
  // Lambert peaks where the normal points at the light (a 40x40 grid resolves ~3°).
  const Vec3 n(p.nx, p.ny, p.nz);
  const Vec3 point = n;  // unit sphere at the origin
  const Vec3 to_light = glm::normalize(Vec3(-20, -20, 20) - point);
  EXPECT_GT(glm::dot(n, to_light), 0.99) << "pixel " << &p - f.pixels.data() << " n " << n.x << " " << n.y << " " << n.z << " r " << p.r << " z " << p.z;
  // The unlit back half only has the ambient term (0.05 x the default 0.8 colour).
  int dark = 0;
  for (const PixelSample& s : f.pixels) {
    if (s.patch >= 0.0f && s.nx > 0.5f && s.nz < -0.5f) {
      EXPECT_FLOAT_EQ(s.r, static_cast<float>(0.05 * 0.8));
      ++dark;
    }
  }
  EXPECT_GT(dark, 0);
  // Misses see the black default background.
  EXPECT_EQ(f.pixels[0].patch, -1.0f);
  EXPECT_EQ(f.pixels[0].r, 0.0f);
  EXPECT_TRUE(std::isinf(f.pixels[0].z));
}

// One pixel looking at a ground point; a sphere above it blocks an overhead light.
std::string one_pixel(const char* look_at) {
  return std::string(R"(
camera: {position: [4, 0, 2], look_at: )") + look_at + R"(, up: [0, 0, 1], width: 1, height: 1}
render: {ambient: 0.1, max_depth: 0}
intersect: {max_depth: 8}
lights: [{directional: {direction: [0, 0, -1], intensity: 2}}]
materials: {floor: {type: lambert, color: [0.5, 0.5, 0.5]}}
shapes:
  - sphere: {center: [0, 0, 0.5], radius: 1}
  - bilinear: {p00: [-10, -10, -1], p10: [10, -10, -1], p01: [-10, 10, -1], p11: [10, 10, -1],
               material: floor}
)";
}

// A config without lights gets one headlight at the camera: the sphere's brightest pixel
// faces the camera and every visible pixel is lit above the ambient term (before, such a
// frame was flat ambient grey).
TEST(Shading, NoLightsGiveAHeadlightAtTheCamera) {
  const RunConfig c = config_of(R"(
camera: {position: [0, -6, 2], look_at: [0, 0, 0], up: [0, 0, 1], fov_degrees: 30,
         width: 32, height: 32}
render: {ambient: 0.05, max_depth: 0}
intersect: {max_depth: 8}
shapes: [{sphere: {center: [0, 0, 0], radius: 1}}]
)");
  ASSERT_TRUE(c.lights.empty());
  const std::vector<Light> lights = effective_lights(c);
  ASSERT_EQ(lights.size(), 1u);
  EXPECT_EQ(lights[0].kind, Light::Kind::point);
  EXPECT_EQ(lights[0].position, Vec3(0, -6, 2));
  const Frame f = render(c);
  int visible = 0, lit_pixels = 0;
  for (const PixelSample& s : f.pixels) {
    if (s.patch >= 0.0f) {
      ++visible;
      lit_pixels += s.r > static_cast<float>(0.05 * 0.8) ? 1 : 0;
    }
  }
  EXPECT_GT(visible, 100);
  // All but the silhouette's grazing pixels (normal at 90 degrees to the light) are lit.
  EXPECT_GT(lit_pixels, visible * 95 / 100) << lit_pixels << " of " << visible;
  const PixelSample& p = brightest(f);
  const Vec3 n(p.nx, p.ny, p.nz);
  EXPECT_GT(glm::dot(n, glm::normalize(Vec3(0, -6, 2) - n)), 0.99);
  // Lights given: those, and no headlight.
  const RunConfig lit = config_of(R"(
lights: [{directional: {direction: [0, 0, -1]}}]
shapes: [{sphere: {center: [0, 0, 0], radius: 1}}]
)");
  ASSERT_EQ(effective_lights(lit).size(), 1u);
  EXPECT_EQ(effective_lights(lit)[0].kind, Light::Kind::directional);
}

TEST(Shading, ShadowedPointGetsOnlyAmbientLitPointGetsTheLight) {
  const Frame shadowed = render(config_of(one_pixel("[0, 0, -1]")));
  const Frame lit = render(config_of(one_pixel("[3, 0, -1]")));
  ASSERT_EQ(shadowed.pixels[0].patch, 1.0f);  // the ground, not the sphere
  ASSERT_EQ(lit.pixels[0].patch, 1.0f);
  EXPECT_FLOAT_EQ(shadowed.pixels[0].r, static_cast<float>(0.1 * 0.5));
  // Lit: ambient + 2 x 0.5 x cos 0 (the light falls straight on the floor).
  EXPECT_FLOAT_EQ(lit.pixels[0].r, static_cast<float>(0.1 * 0.5 + 2.0 * 0.5));
  EXPECT_EQ(shadowed.stats.shadowed, 1);
  EXPECT_EQ(lit.stats.shadowed, 0);
  EXPECT_EQ(lit.stats.rays[static_cast<std::size_t>(RayKind::shadow)], 1);
}

TEST(Shading, MirrorAddsTheReflectedRadianceAndCountsReflectionRays) {
  // A mirror floor under a lit sphere: the floor pixel that sees the sphere reflected is
  // brighter than its own Lambert term, and reflection rays stop at render.max_depth.
  std::string yaml = one_pixel("[1.5, 0, -1]");
  yaml.replace(yaml.find("{type: lambert, color: [0.5, 0.5, 0.5]}"),
               std::string("{type: lambert, color: [0.5, 0.5, 0.5]}").size(),
               "{type: lambert, color: [0.5, 0.5, 0.5], reflectance: 0.5}");
  RunConfig c = config_of(yaml);
  c.settings.render.max_depth = 0;
  const Frame flat = render(c);
  c.settings.render.max_depth = 1;
  const Frame mirror = render(c);
  EXPECT_EQ(flat.stats.rays[static_cast<std::size_t>(RayKind::reflection)], 0);
  EXPECT_EQ(mirror.stats.rays[static_cast<std::size_t>(RayKind::reflection)], 1);
  EXPECT_GT(mirror.pixels[0].r, flat.pixels[0].r);
}

// Radiance and hit buffers equal bit for bit; the work buffers too when `same_work`.
void expect_same_pixels(const Frame& x, const Frame& y, bool same_work) {
  ASSERT_EQ(x.pixels.size(), y.pixels.size());
  for (std::size_t i = 0; i < x.pixels.size(); ++i) {
    const PixelSample& a = x.pixels[i];
    const PixelSample& b = y.pixels[i];
    const float fa[] = {a.r, a.g, a.b, a.z, a.nx, a.ny, a.nz, a.patch, a.u, a.v};
    const float fb[] = {b.r, b.g, b.b, b.z, b.nx, b.ny, b.nz, b.patch, b.u, b.v};
    for (int k = 0; k < 10; ++k) ASSERT_EQ(fa[k], fb[k]) << "pixel " << i << " value " << k;
    if (same_work) {
      ASSERT_EQ(a.nodes, b.nodes) << i;
      ASSERT_EQ(a.stack_depth, b.stack_depth) << i;
    }
  }
}

TEST(Shading, TileSizeDoesNotChangeAnyPixelOrStatistic) {
  RunConfig c = parse_run_config(default_run_config_text(), "<default>",
                                 {"camera.width=24", "camera.height=18", "intersect.max_depth=7"});
  c.settings.render.tile_size = 5;
  const Frame small = render(c);
  c.settings.render.tile_size = 64;
  const Frame whole = render(c);
  EXPECT_EQ(small.stats.tiles, 20);
  EXPECT_EQ(whole.stats.tiles, 1);
  ASSERT_EQ(small.pixels.size(), whole.pixels.size());
  expect_same_pixels(small, whole, true);
  EXPECT_EQ(small.stats.rays, whole.stats.rays);
  EXPECT_EQ(small.stats.chip.nodes, whole.stats.chip.nodes);
  EXPECT_EQ(small.stats.query.candidates, whole.stats.query.candidates);
  EXPECT_FALSE(small.partial());
  EXPECT_GT(small.stats.primary_hits, 0);
}

TEST(Shading, HostBvhOffRendersTheSameFrame) {
  // Whole-frame form of the BVH identity: every hit buffer and every pixel's radiance;
  // only the host work and the chip work of rejected patches differ.
  RunConfig c = parse_run_config(default_run_config_text(), "<default>",
                                 {"camera.width=20", "camera.height=15", "intersect.max_depth=7"});
  const Frame on = render(c);
  c.settings.skip.host_bvh = false;
  const Frame off = render(c);
  expect_same_pixels(on, off, false);
  EXPECT_EQ(on.stats.rays, off.stats.rays);
  EXPECT_LT(on.stats.query.candidates * 4, off.stats.query.candidates);
  EXPECT_LT(on.stats.chip.patches_tested, off.stats.chip.patches_tested);
}

TEST(Shading, StopFlagLeavesAPartialFrame) {
  RunConfig c = parse_run_config(default_run_config_text(), "<default>",
                                 {"camera.width=8", "camera.height=8", "render.tile_size=4",
                                  "intersect.max_depth=6"});
  GoldenEngine engine(c.scene, c.settings.intersect, c.settings.skip);
  std::atomic<bool> stop{false};
  int tiles = 0;
  const Frame f = render_frame(c, engine, &stop, [&](const Frame&) {
    if (++tiles == 2) stop = true;
  });
  EXPECT_TRUE(f.partial());
  EXPECT_EQ(f.stats.tiles, 2);
  EXPECT_EQ(f.tiles_total, 4);
  EXPECT_EQ(f.done[0], 1);
  EXPECT_EQ(f.done[f.done.size() - 1], 0);
}

}  // namespace
}  // namespace rbsim
