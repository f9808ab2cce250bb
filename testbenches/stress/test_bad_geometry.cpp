// Bad geometry is rejected before it reaches the chip: non-finite
// coordinates and weights <= 0 throw from validate (GeometryError naming the control
// point) and from the scene parser (InputError "FILE:LINE: problem"), so no query runs.
#include <cmath>
#include <limits>
#include <string>

#include "scene/input_error.h"
#include "scene/scene.h"
#include "stress_common.h"

namespace rbsim::stress {
namespace {

std::string geometry_error(const RationalPatch& p) {
  try {
    validate(p);
  } catch (const GeometryError& e) {
    return e.what();
  }
  return "(accepted)";
}

RationalPatch good_bilinear() {
  return make_patch(2, 2, bezier_knots(2), bezier_knots(2),
                    {{{0, 0, 0, 1}, {0, 1, 0, 1}}, {{1, 0, 0, 1}, {1, 1, 0, 1}}});
}

TEST(BadGeometry, ValidateRejectsNonFiniteAndNonPositiveWeights) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double w : {0.0, -1.0, -1e-300, nan, inf}) {
    RationalPatch p = good_bilinear();
    p.at(1, 0).w = w;
    EXPECT_NE(geometry_error(p).find("weight of control point (1, 0)"), std::string::npos)
        << "w = " << w << ": " << geometry_error(p);
  }
  for (double x : {nan, inf, -inf}) {
    RationalPatch p = good_bilinear();
    p.at(0, 1).y = x;
    EXPECT_NE(geometry_error(p), "(accepted)") << "y = " << x;
    RationalPatch k = good_bilinear();
    k.knots_u[1] = x;
    EXPECT_NE(geometry_error(k), "(accepted)") << "knot = " << x;
  }
  EXPECT_EQ(geometry_error(good_bilinear()), "(accepted)");
}

std::string scene_error(const std::string& text) {
  try {
    parse_scene(text, "bad.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(BadGeometry, SceneParserRejectsBadPatchesWithFileAndLine) {
  const std::string head =
      "shapes:\n"
      "  - patch:\n"
      "      order: [2, 2]\n"
      "      knots_u: [0, 0, 1, 1]\n"
      "      knots_v: [0, 0, 1, 1]\n";
  auto with_w = [&](const std::string& w) {
    return head + "      points: [[[0,0,0,1], [0,1,0,1]], [[1,0,0," + w + "], [1,1,0,1]]]\n";
  };
  EXPECT_EQ(scene_error(with_w("1")), "(accepted)");
  for (const std::string w : {"0", "-2", "nan", ".inf", "1e999"}) {
    const std::string e = scene_error(with_w(w));
    EXPECT_EQ(e.rfind("bad.yaml:", 0), 0u) << "w = " << w << ": " << e;
    EXPECT_NE(e, "(accepted)") << "w = " << w;
  }
  EXPECT_NE(scene_error(head + "      points: [[[0,0,nan,1], [0,1,0,1]], [[1,0,0,1], [1,1,0,1]]]\n"),
            "(accepted)");
  EXPECT_NE(scene_error("shapes:\n  - sphere: {center: [0, 0, .nan], radius: 1}\n"), "(accepted)");
  EXPECT_NE(scene_error("shapes:\n  - sphere: {center: [0, 0, 0], radius: -1}\n"), "(accepted)");
  EXPECT_NE(scene_error("shapes:\n  - sphere: {center: [0, 0, 0], radius: 1e999}\n"), "(accepted)");
}

}  // namespace
}  // namespace rbsim::stress
