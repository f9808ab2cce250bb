// obj and iges scene shapes: file paths relative to the scene, transforms, warnings on
// stderr, errors at the scene line or inside the CAD file.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "geometry_test_util.h"
#include "scene/iges_reader.h"
#include "scene/obj_reader.h"
#include "scene/scene.h"

namespace rbsim {
namespace {

const std::string kScenes = std::string(RBSIM_SOURCE_DIR) + "/scenes/";
// A scene "file" in data/nurbs, so its relative paths are iges/..., obj/...
const std::string kDataScene = std::string(RBSIM_SOURCE_DIR) + "/data/nurbs/inline.yaml";

TEST(CadScene, ExampleSceneLoadsEveryShapeAndWarnsOncePerFile) {
  ::testing::internal::CaptureStderr();
  const Scene scene = load_scene(kScenes + "cad.yaml");
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(scene.shapes.size(), 4u);
  EXPECT_EQ(scene.shapes[0].kind, ShapeKind::iges);
  EXPECT_EQ(scene.shapes[0].patch_count, 2);
  EXPECT_EQ(scene.shapes[1].patch_count, 9);
  EXPECT_EQ(scene.shapes[2].kind, ShapeKind::obj);
  EXPECT_EQ(scene.shapes[3].patch_count, 1);
  EXPECT_EQ(scene.patches.size(), 13u);
  EXPECT_STREQ(to_string(ShapeKind::obj), "obj");
  EXPECT_STREQ(to_string(ShapeKind::iges), "iges");
  // One warning line for the cone's skipped entities, one for the bump's object name, one
  // for the cylinder's skipped g/vn statements (its trim is read); the lens is clean.
  EXPECT_NE(err.find("rbsim: warning: " + kScenes +
                     "../data/nurbs/iges/OCC8842_cone_Ideas.igs: skipped 15 entities"),
            std::string::npos)
      << err;
  EXPECT_EQ(err.find("quarter_cylinder.obj: ignored"), std::string::npos) << err;  // trimmed now
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 3) << err;
  // The quarter cylinder's trim (a diamond hole) stays with its patch.
  ASSERT_EQ(scene.trims.size(), 1u);
  EXPECT_EQ(scene.trim_of(12), 0);
  EXPECT_EQ(scene.trim_of(0), -1);
}

TEST(CadScene, TransformAppliesToEveryPatchOfTheFile) {
  ::testing::internal::CaptureStderr();
  const Scene scene = parse_scene(
      "shapes:\n"
      "  - iges:\n"
      "      file: iges/OCC8842_cone_Ideas.igs\n"
      "      reader: surfaces\n"
      "      transform: {translate: [0, 0, 7], scale: 0.01}\n",
      kDataScene);
  ::testing::internal::GetCapturedStderr();
  const IgesSurfaces raw = load_iges(testing::data_path("iges/OCC8842_cone_Ideas.igs"));
  ASSERT_EQ(scene.patches.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const Vec3 a = raw.patches[k].cartesian(1, 1);
    const Vec3 b = scene.patches[k].cartesian(1, 1);
    EXPECT_NEAR(b.x, 0.01 * a.x, 1e-15);
    EXPECT_NEAR(b.y, 0.01 * a.y, 1e-15);
    EXPECT_NEAR(b.z, 0.01 * a.z + 7.0, 1e-15);
  }
  EXPECT_EQ(scene.shapes[0].line, 2);
}

void expect_scene_error(const std::string& text, const std::string& where,
                        const std::string& fragment) {
  try {
    parse_scene(text, kDataScene);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(CadScene, MissingFileIsReportedAtTheSceneLine) {
  expect_scene_error("shapes:\n  - obj:\n      file: obj/nothing.obj\n", kDataScene + ":3",
                     "obj.file: no such file");
  expect_scene_error("shapes:\n  - iges: {file: [a]}\n", kDataScene + ":2",
                     "iges.file: expected a path");
  expect_scene_error("shapes:\n  - iges: {path: x.igs}\n", kDataScene + ":2",
                     "iges: missing key 'file'");
}

TEST(CadScene, ErrorsInsideTheFileNameTheFileAndItsLine) {
  // An OBJ file read as IGES: its first line is not an 80-column IGES line.
  expect_scene_error("shapes:\n  - iges: {file: obj/bezier_bump.obj}\n",
                     testing::data_path("obj/bezier_bump.obj") + ":1", "columns");
}

}  // namespace
}  // namespace rbsim
