// Wavefront OBJ free-form reader: index order, Bezier/B-spline knot conversion, weights,
// warnings, and one test per error kind with its line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "golden/evaluate.h"
#include "geometry_test_util.h"
#include "scene/obj_reader.h"

namespace rbsim {
namespace {

using testing::data_path;

void expect_obj_error(const std::string& text, int line, const std::string& fragment) {
  testing::expect_error([](const std::string& t, const std::string& s) { parse_obj(t, s); },
                        text, line, fragment);
}

// Four vertices of a unit square at z = 0 (lines 1-4) and a bilinear Bezier surf.
const std::string kSquare =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bezier\ndeg 1 1\n";

TEST(Obj, BicubicBezierFileKeepsSpecIndexOrder) {
  const ObjSurfaces obj = load_obj(data_path("obj/bezier_bump.obj"));
  ASSERT_EQ(obj.patches.size(), 1u);
  // The object name carries no geometry: counted in the one skipped-statements warning.
  ASSERT_EQ(obj.warnings.size(), 1u);
  EXPECT_NE(obj.warnings[0].find("bezier_bump.obj: skipped 1 statements of kinds o"),
            std::string::npos)
      << obj.warnings[0];
  const RationalPatch& p = obj.patches[0];
  testing::expect_net(p, 4, 4, 4, 4);
  EXPECT_TRUE(p.is_bezier());
  EXPECT_EQ(obj.lines[0], 23);  // the surf statement
  // The file's vertex (i, j) sits at x = -3 + 2i, y = -3 + 2j: u (i) varies fastest in surf.
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const Vec3 c = p.cartesian(i, j);
      EXPECT_EQ(c.x, -3.0 + 2 * i);
      EXPECT_EQ(c.y, -3.0 + 2 * j);
      EXPECT_EQ(c.z, (i == 1 || i == 2) && (j == 1 || j == 2) ? 2.0 : 0.0);
    }
  }
  // Bicubic Bézier centre: (3/8 + 3/8)^2 of the raised 2x2 block times 2.
  EXPECT_NEAR(evaluate_point(p, 0.5, 0.5).z, 2.0 * 0.75 * 0.75, 1e-15);
}

TEST(Obj, RationalQuarterCylinderLiesOnItsCylinder) {
  const ObjSurfaces obj = load_obj(data_path("obj/quarter_cylinder.obj"));
  ASSERT_EQ(obj.patches.size(), 1u);
  const RationalPatch& p = obj.patches[0];
  testing::expect_net(p, 3, 2, 5, 2);
  EXPECT_FALSE(p.is_polynomial());
  EXPECT_EQ(p.knots_u, (std::vector<double>{0, 0, 0, 0.5, 0.5, 1, 1, 1}));
  EXPECT_EQ(p.knots_v, (std::vector<double>{0, 0, 3, 3}));
  EXPECT_DOUBLE_EQ(p.at(1, 0).w, std::cos(M_PI / 8));  // the rat weight was used
  double worst = 0.0;
  for (int a = 0; a <= 20; ++a) {
    for (int b = 0; b <= 6; ++b) {
      const Vec3 q = evaluate_point(p, a / 20.0, 3.0 * b / 6.0);
      worst = std::max(worst, std::abs(std::hypot(q.x, q.y) - 2.0));
      EXPECT_NEAR(q.z, 3.0 * b / 6.0, 1e-14);
    }
  }
  EXPECT_LT(worst, 1e-14);
  const Vec3 end = evaluate_point(p, 1.0, 0.0);
  EXPECT_NEAR(end.x, 0.0, 1e-15);
  EXPECT_NEAR(end.y, 2.0, 1e-15);
  ASSERT_EQ(obj.warnings.size(), 1u);
  EXPECT_NE(obj.warnings[0].find("skipped 2 statements of kinds g, vn"), std::string::npos)
      << obj.warnings[0];
  // The trim: the whole domain with a diamond hole around (0.5, 1.5) (degree-1 curv2s,
  // so the polylines are exact).
  ASSERT_EQ(obj.trims.size(), 1u);
  const Trim& t = obj.trims[0];
  EXPECT_EQ(t.chains.size(), 2u);
  EXPECT_LT(t.tolerance, 1e-12);
  EXPECT_TRUE(t.contains(0.1, 0.2));
  EXPECT_TRUE(t.contains(0.9, 2.9));
  EXPECT_FALSE(t.contains(0.5, 1.5));   // in the hole
  EXPECT_FALSE(t.contains(0.6, 1.45));  // in the hole
  EXPECT_TRUE(t.contains(0.75, 1.1));   // beside it
  EXPECT_FALSE(t.contains(1.2, 1.0));   // outside the domain
}

TEST(Obj, TrimCurvesAreCheckedAndRationalArcsSampledWithinTheirTolerance) {
  // A rational quadratic full circle (radius 0.4 around (0.5, 0.5)) as the outer loop.
  const std::string circle =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bspline\ndeg 1 1\n"
      "surf 0 1 0 1 1 2 3 4\nparm u 0 0 1 1\nparm v 0 0 1 1\ntrim 0 4 1\nend\n"
      "vp 0.9 0.5 1\nvp 0.9 0.9 0.70710678118654757\nvp 0.5 0.9 1\n"
      "vp 0.1 0.9 0.70710678118654757\nvp 0.1 0.5 1\nvp 0.1 0.1 0.70710678118654757\n"
      "vp 0.5 0.1 1\nvp 0.9 0.1 0.70710678118654757\nvp 0.9 0.5 1\n"
      "cstype rat bspline\ndeg 2\ncurv2 1 2 3 4 5 6 7 8 9\n"
      "parm u 0 0 0 1 1 2 2 3 3 4 4 4\nend\n";
  const ObjSurfaces obj = parse_obj(circle, "circle.obj");
  ASSERT_EQ(obj.trims.size(), 1u);
  const Trim& t = obj.trims[0];
  EXPECT_GT(t.tolerance, 0.0);
  EXPECT_LT(t.tolerance, 1e-3);
  EXPECT_TRUE(t.contains(0.5, 0.5));
  EXPECT_TRUE(t.contains(0.5 + 0.39 * std::cos(1.0), 0.5 + 0.39 * std::sin(1.0)));
  EXPECT_FALSE(t.contains(0.5 + 0.41 * std::cos(2.0), 0.5 + 0.41 * std::sin(2.0)));
  EXPECT_FALSE(t.contains(0.05, 0.05));
  // A trim naming a curv2 that is not there is an error at its line.
  try {
    parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bspline\ndeg 1 1\n"
              "surf 0 1 0 1 1 2 3 4\nparm u 0 0 1 1\nparm v 0 0 1 1\ntrim 0 1 3\nend\n",
              "bad.obj");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "bad.obj:10");
    EXPECT_NE(e.problem().find("curv2 3 is not defined"), std::string::npos) << e.what();
  }
}

TEST(Obj, BezierParmBreakpointsBecomeAClampedKnotVector) {
  // Two cubic segments along u (7 points), one linear along v: 14 vertices.
  std::string text;
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 7; ++i) text += fmt::format("v {} {} 0\n", i, j);
  }
  text += "cstype bezier\ndeg 3 1\nsurf 0 2 0 1";
  for (int k = 1; k <= 14; ++k) text += " " + std::to_string(k);
  text += "\nparm u 0 1 2\nend\n";
  const ObjSurfaces obj = parse_obj(text, "two.obj");
  ASSERT_EQ(obj.patches.size(), 1u);
  const RationalPatch& p = obj.patches[0];
  EXPECT_EQ(p.count_u, 7);
  EXPECT_EQ(p.knots_u, (std::vector<double>{0, 0, 0, 0, 1, 1, 1, 2, 2, 2, 2}));
  EXPECT_EQ(p.knots_v, (std::vector<double>{0, 0, 1, 1}));  // no parm v: one segment
  // Segment ends interpolate: u = 1 is the 4th point.
  EXPECT_DOUBLE_EQ(evaluate_point(p, 1.0, 0.0).x, 3.0);
}

TEST(Obj, NonRationalTypesIgnoreTheWeightAndForwardIndicesResolve) {
  // surf before its vertices (positive indices are absolute), w = 5 under plain bezier,
  // continuation lines and v/vt/vn references.
  const std::string text =
      "cstype bezier\ndeg 1 1\nsurf 0 1 0 1 1/1/1 2/2/2 \\\n 3//3 4\nend\n"
      "v 0 0 0 5\nv 1 0 0 5\nv 0 1 0 5\nv 1 1 0 5\n";
  const ObjSurfaces obj = parse_obj(text, "w.obj");
  ASSERT_EQ(obj.patches.size(), 1u);
  EXPECT_EQ(obj.patches[0].at(1, 1).w, 1.0);
  EXPECT_EQ(obj.patches[0].cartesian(1, 0), Vec3(1, 0, 0));
  EXPECT_EQ(obj.patches[0].cartesian(0, 1), Vec3(0, 1, 0));
}

TEST(Obj, ErrorIndexOutOfRange) {
  expect_obj_error(kSquare + "surf 0 1 0 1 1 2 3 \\\n5\nend\n", 8, "vertex index 5 out of range");
}

TEST(Obj, ErrorRelativeIndexBeforeTheFirstVertex) {
  expect_obj_error(kSquare + "surf 0 1 0 1 -1 -2 -3 -5\nend\n", 7, "relative vertex index -5");
}

TEST(Obj, ErrorWrongNumberOfKnots) {
  expect_obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bspline\ndeg 1 1\n"
                   "surf 0 1 0 1 1 2 3 4\nparm u 0 0 1 1\nparm v 0 0 0.5 1 1\nend\n",
                   7, "4 control vertices, degrees 1x1 and the parm vectors need 2 x 3 = 6");
  expect_obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bspline\ndeg 1 1\n"
                   "surf 0 1 0 1 1 2 3 4\nparm u 0 0 1\nparm v 0 0 1 1\nend\n",
                   8, "parm u: 3 knots, a degree 1 B-spline needs at least 4");
}

TEST(Obj, ErrorMissingDegAndCstype) {
  expect_obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bezier\nsurf 0 1 0 1 1 2 3 4\nend\n",
                   6, "missing 'deg du dv'");
  expect_obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bezier\ndeg 1\n"
                   "surf 0 1 0 1 1 2 3 4\nend\n",
                   7, "missing 'deg du dv'");
  expect_obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ndeg 1 1\nsurf 0 1 0 1 1 2 3 4\nend\n", 6,
                   "missing cstype");
}

TEST(Obj, ErrorNonNumber) {
  expect_obj_error("v 0 0 0\nv 1 0x1 0\n", 2, "v y: expected a finite number, got '0x1'");
  expect_obj_error(kSquare + "surf 0 1 0 1 1 2 3 4\nparm u 0 one\nend\n", 8,
                   "parm: expected a finite number, got 'one'");
  expect_obj_error(kSquare + "surf 0 1 0 1 1 2 3 four\nend\n", 7, "expected a vertex index");
}

TEST(Obj, ErrorUnsupportedTypeAndUnknownStatement) {
  expect_obj_error("cstype rat taylor\n", 1, "cstype taylor: unsupported");
  expect_obj_error("v 0 0 0\nvv 1 2 3\n", 2, "unknown statement 'vv'");
}

TEST(Obj, ErrorSurfRangeDiffersFromTheKnotDomain) {
  expect_obj_error(kSquare + "surf 0 0.5 0 1 1 2 3 4\nend\n", 7,
                   "s0 s1 range [0, 0.5] differs from the knot domain [0, 1]");
}

TEST(Obj, ErrorBlockStructure) {
  expect_obj_error(kSquare + "surf 0 1 0 1 1 2 3 4\n", 7, "'surf' has no 'end'");
  expect_obj_error(kSquare + "parm u 0 1\n", 7, "'parm' outside a surf");
  expect_obj_error(kSquare + "surf 0 1 0 1 1 2 3 4\nv 0 0 0\nend\n", 8, "inside a surf body");
  expect_obj_error(kSquare + "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm u 0 1\nend\n", 9,
                   "given twice");
}

TEST(Obj, ErrorNoSurfaceAndBadGeometry) {
  expect_obj_error("v 0 0 0\nf 1 1 1\n", 0, "no free-form surface");
  expect_obj_error("v 0 0 0\nv 1 0 0 -1\nv 0 1 0\nv 1 1 0\ncstype rat bezier\ndeg 1 1\n"
                   "surf 0 1 0 1 1 2 3 4\nend\n",
                   7, "surf: ");  // make_patch's weight check, at the surf line
}

}  // namespace
}  // namespace rbsim
