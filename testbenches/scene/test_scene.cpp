// Scene parser, ray CSV parser and the host-side scene query.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <glm/geometric.hpp>

#include "scene/input_error.h"
#include "scene/query.h"
#include "scene/rays_csv.h"
#include "scene/scene.h"
#include "scene/yaml_input.h"

namespace rbsim {
namespace {

// Expects parse(text, source) to throw InputError at source:line with a message
// containing `fragment`.
template <class Parse>
void expect_error_at(Parse parse, const char* source, const std::string& text, int line,
                     const std::string& fragment) {
  try {
    parse(text, source);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), std::string(source) + ":" + std::to_string(line)) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

void expect_scene_error(const std::string& text, int line, const std::string& fragment) {
  expect_error_at([](const std::string& t, const char* src) { parse_scene(t, src); }, "s.yaml",
                  text, line, fragment);
}

void expect_rays_error(const std::string& text, int line, const std::string& fragment) {
  expect_error_at([](const std::string& t, const char* src) { parse_rays_csv(t, src); },
                  "r.csv", text, line, fragment);
}

TEST(SceneParse, ShapesInOrderWithLinesAndPatchIndices) {
  const Scene scene = parse_scene(
      "shapes:\n"
      "  - sphere: {center: [0, 0, 0], radius: 1}\n"
      "  - bilinear: {p00: [0,0,5], p10: [1,0,5], p01: [0,1,5], p11: [1,1,5]}\n"
      "  - teapot: {}\n",
      "s.yaml");
  ASSERT_EQ(scene.shapes.size(), 3u);
  EXPECT_EQ(scene.shapes[0].kind, ShapeKind::sphere);
  EXPECT_EQ(scene.shapes[0].line, 2);
  EXPECT_EQ(scene.shapes[1].kind, ShapeKind::bilinear);
  EXPECT_EQ(scene.shapes[1].first_patch, scene.shapes[0].patch_count);
  EXPECT_EQ(scene.shapes[1].patch_count, 1);
  EXPECT_EQ(scene.shapes[2].line, 4);
  EXPECT_EQ(scene.shapes[2].patch_count, 32);
  EXPECT_EQ(scene.patches.size(), scene.root_boxes.size());
  EXPECT_EQ(static_cast<int>(scene.patches.size()),
            scene.shapes[2].first_patch + scene.shapes[2].patch_count);
  // Bounds: the sphere reaches -1 in x, the teapot 3.525 in x (its data), z up to 5.
  EXPECT_LE(scene.bounds.lo.x, -1.0);
  EXPECT_GE(scene.bounds.hi.z, 5.0);
}

TEST(SceneParse, TransformScalesThenRotatesThenTranslates) {
  // Bilinear square [0,1]^2 at z=0; scale 2 -> [0,2]^2; rotate 90 deg about z -> x in
  // [-2,0], y in [0,2]; translate (10,0,0) -> x in [8,10].
  const Scene scene = parse_scene(
      "shapes:\n"
      "  - bilinear:\n"
      "      p00: [0, 0, 0]\n      p10: [1, 0, 0]\n      p01: [0, 1, 0]\n      p11: [1, 1, 0]\n"
      "      transform: {translate: [10, 0, 0], rotate: {axis: [0, 0, 1], degrees: 90},"
      " scale: 2}\n",
      "s.yaml");
  EXPECT_NEAR(scene.bounds.lo.x, 8.0, 1e-12);
  EXPECT_NEAR(scene.bounds.hi.x, 10.0, 1e-12);
  EXPECT_NEAR(scene.bounds.lo.y, 0.0, 1e-12);
  EXPECT_NEAR(scene.bounds.hi.y, 2.0, 1e-12);
}

TEST(SceneParse, ExplicitPatchUsesCartesianPointsAndWeights) {
  const Scene scene = parse_scene(
      "shapes:\n"
      "  - patch:\n"
      "      order: [3, 2]\n"
      "      knots_u: [0, 0, 0, 1, 1, 1]\n"
      "      knots_v: [0, 0, 1, 1]\n"
      "      points:\n"
      "        - [[1, 0, 0, 1], [1, 0, 1, 1]]\n"
      "        - [[1, 1, 0, 0.5], [1, 1, 1, 0.5]]\n"
      "        - [[0, 1, 0, 1], [0, 1, 1, 1]]\n",
      "s.yaml");
  ASSERT_EQ(scene.patches.size(), 1u);
  const RationalPatch& p = scene.patches[0];
  EXPECT_EQ(p.order_u, 3);
  EXPECT_EQ(p.count_u, 3);
  EXPECT_EQ(p.count_v, 2);
  EXPECT_EQ(p.at(1, 0).w, 0.5);                 // stored homogeneous: w·(P, 1)
  EXPECT_EQ(p.at(1, 0).x, 0.5);
  EXPECT_EQ(p.cartesian(1, 1), Vec3(1, 1, 1));  // points[i][j]: i along u, j along v
}

TEST(SceneParse, SettingsMapsApplyAndAreChecked) {
  Settings s;
  parse_scene("intersect: {max_depth: 5, hit: any}\nshapes:\n  - teapot:\n", "s.yaml", &s);
  EXPECT_EQ(s.intersect.max_depth, 5);
  EXPECT_EQ(s.intersect.hit, HitPolicy::any);
  expect_scene_error("intersect:\n  max_depth: 99\nshapes:\n  - teapot: {}\n", 2,
                     "intersect.max_depth: expected an integer in 0..40");
  expect_scene_error("intersect:\n  depth: 9\nshapes:\n  - teapot: {}\n", 2,
                     "unknown key 'depth'");
}

TEST(SceneParse, ErrorsNameFileAndLine) {
  expect_scene_error("shapes:\n  - sphere: {center: [0,0,0], radius: 1\n", 3, "YAML syntax");
  expect_scene_error("shapes:\n  - sphere: {center: [0,0,0], radius: 1}\n  - blob: {}\n", 3,
                     "unknown shape 'blob'");
  expect_scene_error("shapes:\n  - sphere:\n      center: [0,0,0]\n      radius: 1\n"
                     "      colour: red\n",
                     5, "sphere: unknown key 'colour'");
  expect_scene_error("shapes:\n  - sphere:\n      center: [0,0,0]\n", 2,
                     "sphere: missing key 'radius'");
  expect_scene_error("shapes:\n  - sphere:\n      center: [0,0]\n      radius: 1\n", 3,
                     "expected 3 values");
  expect_scene_error("shapes:\n  - sphere:\n      center: [0,0,0]\n      radius: big\n", 4,
                     "radius: expected a finite number, got 'big'");
  expect_scene_error("shapes:\n  - sphere:\n      center: [0,0,0]\n      radius: -1\n", 4,
                     "radius: must be > 0");
  expect_scene_error("shapes:\n  - sphere: {center: [0,0,0], radius: 1, radius: 2}\n", 2,
                     "duplicate key 'radius'");
  expect_scene_error("lights: {}\nshapes:\n  - teapot: {}\n", 1, "unknown top-level key");
  expect_scene_error("shape:\n  - teapot: {}\n", 1, "unknown top-level key 'shape'");
  expect_scene_error("intersect: {}\n", 1, "scene: missing key 'shapes'");
  expect_scene_error("shapes: []\n", 1, "empty");
  expect_scene_error("shapes:\n  - teapot: {transform: {scale: 0}}\n", 2, "zero factor");
  expect_scene_error("shapes:\n  - cylinder: {base: [0,0,0], axis: [0,0,0], radius: 1, "
                     "height: 1}\n",
                     2, "axis: zero vector");
}

const char* const kPatchHead =
    "shapes:\n"
    "  - sphere: {center: [0, 0, 0], radius: 1}\n"
    "  - patch:\n"
    "      order: [2, 2]\n";

TEST(SceneParse, GeometryErrorsReportTheShapeLine) {
  // Weight <= 0 (validate), at the line of the offending shape (line 3).
  expect_scene_error(std::string(kPatchHead) +
                         "      knots_u: [0, 0, 1, 1]\n      knots_v: [0, 0, 1, 1]\n"
                         "      points: [[[0,0,0,1], [0,1,0,1]], [[1,0,0,0], [1,1,0,1]]]\n",
                     3, "patch:");
  // Knot vector of the wrong length.
  expect_scene_error(std::string(kPatchHead) +
                         "      knots_u: [0, 0, 1]\n      knots_v: [0, 0, 1, 1]\n"
                         "      points: [[[0,0,0,1], [0,1,0,1]], [[1,0,0,1], [1,1,0,1]]]\n",
                     3, "knots_u");
  // Decreasing knots.
  expect_scene_error(std::string(kPatchHead) +
                         "      knots_u: [0, 1, 0, 1]\n      knots_v: [0, 0, 1, 1]\n"
                         "      points: [[[0,0,0,1], [0,1,0,1]], [[1,0,0,1], [1,1,0,1]]]\n",
                     3, "knots_u");
  // Ragged net.
  expect_scene_error(std::string(kPatchHead) +
                         "      knots_u: [0, 0, 1, 1]\n      knots_v: [0, 0, 1, 1]\n"
                         "      points: [[[0,0,0,1], [0,1,0,1]], [[1,0,0,1]]]\n",
                     7, "row 1 has 1 points");
}

TEST(SceneParse, ExampleScenesParse) {
  const std::string dir = RBSIM_SOURCE_DIR;  // compile definition of rbsim_add_gtest
  for (const char* name : {"teapot", "quadrics", "patch"}) {
    const std::string path = dir + "/scenes/" + name + ".yaml";
    EXPECT_NO_THROW({
      const Scene s = load_scene(path);
      EXPECT_FALSE(s.patches.empty()) << path;
    }) << path;
  }
  EXPECT_THROW(load_scene(dir + "/scenes/does-not-exist.yaml"), InputError);
}

TEST(RaysCsv, ParsesRowsCrlfAndHeaderOnly) {
  const auto rays = parse_rays_csv("ox,oy,oz,dx,dy,dz\r\n1,2,3,0,0,-2\r\n-1e-3, 0 ,0,1,0,0\n\n",
                                   "r.csv");
  ASSERT_EQ(rays.size(), 2u);
  EXPECT_EQ(rays[0].origin, Vec3(1, 2, 3));
  EXPECT_EQ(rays[0].direction, Vec3(0, 0, -2));  // not normalised
  EXPECT_EQ(rays[1].origin.x, -1e-3);
  EXPECT_TRUE(parse_rays_csv("ox,oy,oz,dx,dy,dz\n", "r.csv").empty());
}

TEST(RaysCsv, ErrorsNameFileAndLine) {
  const std::string h = "ox,oy,oz,dx,dy,dz\n";
  expect_rays_error("x,y,z,dx,dy,dz\n", 1, "header");
  expect_rays_error("", 1, "empty");
  expect_rays_error(h + "0,0,0,0,0,1\n0,0,0,0,1\n", 3, "expected 6 columns, got 5");
  expect_rays_error(h + "0,0,0,0,0,1,7\n", 2, "expected 6 columns, got 7");
  expect_rays_error(h + "0,0,zero,0,0,1\n", 2, "column oz");
  expect_rays_error(h + "0,0,0,0,0,inf\n", 2, "finite");
  expect_rays_error(h + "0,0,0,0,0,nan\n", 2, "finite");
  expect_rays_error(h + "0,0,0,0,0,0x1p3\n", 2, "column dz");
  expect_rays_error(h + "0,0,0,0,0,1e999\n", 2, "column dz");
  expect_rays_error(h + "0,0,0,0,0,1\n\n0,0,0,0,0,1\n", 3, "expected 6 columns");
  expect_rays_error(h + "1,2,3,0,0,0\n", 2, "zero direction");
}

TEST(RaysCsv, MissRowIsNanFreeAndHeaderMatchesContract) {
  EXPECT_EQ(std::string(kRaysOutputHeader).rfind("hit,t,u,v,patch,px,py,pz,nx,ny,nz,", 0), 0u);
  std::string row;
  RayCounters c;
  c.nodes = 3;
  c.patches_tested = 2;
  c.newton_rejections = 4;  // the last two columns
  c.rejection_limit_exits = 5;
  append_ray_row(row, SceneHit{}, c);
  EXPECT_EQ(row, "0,-1,0,0,-1,0,0,0,0,0,0,3,0,0,0,0,0,0,0,0,0,0,0,2,0,0,0,0,0,0,4,5\n");
}

// Ray along -z from (0.3, 0.2, 5) at a unit sphere at the origin: t = 5 - sqrt(1 - r^2).
TEST(SceneQuery, SphereHitMatchesAnalyticT) {
  const Scene scene =
      parse_scene("shapes:\n  - sphere: {center: [0,0,0], radius: 1}\n", "s.yaml");
  Ray ray;
  ray.origin = Vec3(0.3, 0.2, 5.0);
  ray.direction = Vec3(0.0, 0.0, -2.0);  // t in units of |d|
  IntersectParams params;
  params.max_depth = 16;
  RayCounters counters;
  const SceneHit h = intersect_scene(scene, ray, params, counters);
  ASSERT_TRUE(h.hit);
  const double expected = (5.0 - std::sqrt(1.0 - 0.09 - 0.04)) / 2.0;
  EXPECT_NEAR(h.t, expected, 1e-7);
  EXPECT_NEAR(h.point.z, std::sqrt(0.87), 1e-6);
  EXPECT_NEAR(std::abs(h.normal.z), std::sqrt(0.87), 1e-5);  // normal is radial
  EXPECT_NEAR(glm::length(h.normal), 1.0, 1e-12);
  EXPECT_GE(h.patch, 0);
  EXPECT_GE(counters.patches_tested, 1);
  EXPECT_GT(counters.nodes, 0);
}

// Two spheres on the ray: nearest reports the near one even though the far one's patches
// come first in scene order; `any` stops at the first patch hit; the host sort skips the
// far sphere entirely once the near hit is found.
TEST(SceneQuery, NearestAcrossPatchesAndEarlyExit) {
  const Scene scene = parse_scene(
      "shapes:\n"
      "  - sphere: {center: [0, 0, -10], radius: 1}\n"
      "  - sphere: {center: [0, 0, 0], radius: 1}\n",
      "s.yaml");
  const int far_count = scene.shapes[0].patch_count;
  Ray ray;
  ray.origin = Vec3(0.1, 0.05, 5.0);
  ray.direction = Vec3(0.0, 0.0, -1.0);
  IntersectParams params;
  RayCounters nearest_counters;
  const SceneHit h = intersect_scene(scene, ray, params, nearest_counters);
  ASSERT_TRUE(h.hit);
  EXPECT_GE(h.patch, far_count);
  EXPECT_NEAR(h.t, 5.0 - std::sqrt(1.0 - 0.01 - 0.0025), 1e-7);
  EXPECT_LE(nearest_counters.patches_tested, scene.shapes[1].patch_count);

  params.hit = HitPolicy::any;
  RayCounters any_counters;
  const SceneHit a = intersect_scene(scene, ray, params, any_counters);
  ASSERT_TRUE(a.hit);
  EXPECT_LE(any_counters.patches_tested, nearest_counters.patches_tested);

  ray.origin = Vec3(5.0, 5.0, 5.0);  // misses both
  RayCounters miss_counters;
  const SceneHit m = intersect_scene(scene, ray, params, miss_counters);
  EXPECT_FALSE(m.hit);
  EXPECT_EQ(m.patch, -1);
  EXPECT_EQ(m.t, -1.0);
}

// The strict reader's shared helpers (scene/yaml_input.h), which every config reader uses.
TEST(YamlInput, LineKindAndStrictMapChecks) {
  const YAML::Node root = load_yaml("a: 1\nb:\n  - x\nc: {d: 2}\n", "y.yaml");
  EXPECT_EQ(yaml_line(root["a"]), 1);
  EXPECT_EQ(yaml_line(root["b"]), 3);
  EXPECT_EQ(yaml_line(YAML::Node()), 0);  // no mark: InputError::at names the file alone
  EXPECT_STREQ(yaml_kind(root["a"]), "a scalar");
  EXPECT_STREQ(yaml_kind(root["b"]), "a list");
  EXPECT_STREQ(yaml_kind(root["c"]), "a map");
  EXPECT_STREQ(yaml_kind(YAML::Node()), "nothing");
  const auto problem = [](const std::string& text, const std::vector<std::string>& known,
                          bool null_is_empty = true) -> std::string {
    try {
      check_map(load_yaml(text, "m.yaml"), "m.yaml", "what", known, null_is_empty);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(problem("a: 1\nb: 2\n", {"a", "b"}), "");
  EXPECT_EQ(problem("a: 1\nc: 2\n", {"a", "b"}), "m.yaml:2: what: unknown key 'c' (expected a, b)");
  EXPECT_EQ(problem("a: 1\nzz: 2\n", {}), "");  // no known list: any name
  EXPECT_EQ(problem("a: 1\na: 2\n", {}), "m.yaml:2: what: duplicate key 'a'");
  EXPECT_EQ(problem("a: 1\n[x]: 2\n", {}), "m.yaml:2: what: keys must be names");
  EXPECT_EQ(problem("- 1\n", {}), "m.yaml:1: what: expected a map, got a list");
  EXPECT_EQ(problem("", {}), "");
  EXPECT_EQ(problem("", {}, false), "m.yaml: what: expected a map, got nothing");
}

// One line helper and one loader: no config reader computes a node's line itself or parses
// YAML past load_yaml's guards.
TEST(YamlInput, EveryReaderUsesTheOneLineHelperAndLoader) {
  namespace fs = std::filesystem;
  const fs::path root(RBSIM_SOURCE_DIR);
  const std::regex own_line(R"(Mark\(\)\.line\s*(\+\s*1|>=))");
  for (const char* dir : {"models", "cmd"}) {
    for (const auto& entry : fs::recursive_directory_iterator(root / dir)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".h") continue;
      if (entry.path().filename() == "yaml_input.cpp") continue;
      std::ifstream in(entry.path());
      std::stringstream text;
      text << in.rdbuf();
      EXPECT_FALSE(std::regex_search(text.str(), own_line)) << entry.path() << " has a line helper";
    }
  }
  for (const char* reader : {"models/scene/scene.cpp", "models/scene/settings.cpp",
                             "models/render/run_config.cpp", "models/sweep/sweep_file.cpp",
                             "models/config/arch_params.cpp", "models/config/tech_params.cpp"}) {
    std::ifstream in(root / reader);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_FALSE(text.str().empty()) << reader;
    EXPECT_EQ(text.str().find("YAML::Load("), std::string::npos) << reader << " bypasses load_yaml";
  }
}

}  // namespace
}  // namespace rbsim
