// IGES reader: the three real files (cone on its analytic cone, degree-12 torus, lens hit
// by a ray), entity 124 transforms and chains, and one test per error kind with its
// physical line.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "golden/evaluate.h"
#include "geometry_test_util.h"
#include "scene/iges_reader.h"
#include "scene/query.h"

namespace rbsim {
namespace {

using testing::data_path;
using testing::IgesEntity;
using testing::write_iges;

void expect_iges_error(const std::string& text, int line, const std::string& fragment) {
  testing::expect_error([](const std::string& t, const std::string& s) { parse_iges(t, s); },
                        text, line, fragment);
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}
std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}
// Overwrites columns [col, col + text.size()) (1-based col) of physical line `line`.
std::string overwrite(const std::string& file, int line, int col, const std::string& text) {
  std::vector<std::string> lines = split_lines(file);
  lines[static_cast<std::size_t>(line - 1)].replace(static_cast<std::size_t>(col - 1),
                                                     text.size(), text);
  return join_lines(lines);
}

// One bilinear 128 on [0,1]^2 (lines: 1 S, 2 G, 3-4 D, 5.. P).
std::string one_surface() { return write_iges({{128, testing::bilinear_128(), 0}}); }

std::vector<std::string> matrix_124(const double r[3][3], const double t[3]) {
  std::vector<std::string> p;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) p.push_back(fmt::format("{}D0", r[row][col]));
    p.push_back(fmt::format("{}D0", t[row]));
  }
  return p;
}

TEST(Iges, ConeFileHasARationalConeOnItsAnalyticConeAndADisc) {
  const IgesSurfaces iges = load_iges(data_path("iges/OCC8842_cone_Ideas.igs"));
  ASSERT_EQ(iges.patches.size(), 2u);
  EXPECT_EQ(iges.d_numbers, (std::vector<int>{1, 21}));
  EXPECT_EQ(iges.lines, (std::vector<int>{5, 25}));  // 1 S + 3 G lines before D 1
  EXPECT_EQ(iges.skipped_entities, 15);
  ASSERT_EQ(iges.warnings.size(), 1u);
  EXPECT_NE(iges.warnings[0].find("OCC8842_cone_Ideas.igs: skipped 15 entities of types 126, "
                                  "186, 314, 502, 504, 508, 510, 514"),
            std::string::npos)
      << iges.warnings[0];

  const RationalPatch& cone = iges.patches[0];
  testing::expect_net(cone, 3, 2, 9, 2);
  EXPECT_FALSE(cone.is_polynomial());
  EXPECT_EQ(cone.at(2, 0).w, 2.0);            // W(2,0): u varies fastest in the file
  EXPECT_EQ(cone.cartesian(1, 0), Vec3(35, 0, -35));
  EXPECT_EQ(cone.cartesian(4, 1), Vec3(0, 100, 0));  // the collapsed apex row
  // Base circle r = 35 in y = 0, apex (0, 100, 0): radius 35 (1 - y/100) at height y.
  double worst = 0.0;
  for (int a = 0; a <= 64; ++a) {
    for (int b = 0; b <= 8; ++b) {
      const double u = cone.u_min() + (cone.u_max() - cone.u_min()) * a / 64.0;
      const Vec3 q = evaluate_point(cone, u, b / 8.0);
      worst = std::max(worst, std::abs(std::hypot(q.x, q.z) - 35.0 * (1.0 - q.y / 100.0)));
    }
  }
  EXPECT_LT(worst, 1e-13);

  const RationalPatch& disc = iges.patches[1];
  testing::expect_net(disc, 2, 2, 2, 2);
  for (int a = 0; a <= 4; ++a) {
    EXPECT_EQ(evaluate_point(disc, a / 4.0, 0.3).y, 0.0);  // the plane y = 0
  }
}

TEST(Iges, TorusFileIsOneClosedDegree12Surface) {
  const IgesSurfaces iges = load_iges(data_path("iges/OCC26138_Torus.igs"));
  ASSERT_EQ(iges.patches.size(), 1u);
  const RationalPatch& t = iges.patches[0];
  testing::expect_net(t, 13, 13, 13, 13);
  EXPECT_TRUE(t.is_polynomial());
  EXPECT_TRUE(t.is_bezier());
  EXPECT_NEAR(t.u_max(), 2.0 * M_PI, 1e-13);
  for (int k = 0; k <= 8; ++k) {  // closed in u and v (PROP1 = PROP2 = 1)
    const double s = k / 8.0;
    const Vec3 u0 = evaluate_point(t, t.u_min(), s * t.v_max());
    const Vec3 u1 = evaluate_point(t, t.u_max(), s * t.v_max());
    const Vec3 v0 = evaluate_point(t, s * t.u_max(), t.v_min());
    const Vec3 v1 = evaluate_point(t, s * t.u_max(), t.v_max());
    EXPECT_LT(glm::length(u0 - u1), 1e-9);
    EXPECT_LT(glm::length(v0 - v1), 1e-9);
  }
  ASSERT_EQ(iges.warnings.size(), 1u);
  EXPECT_NE(iges.warnings[0].find("skipped 7 entities of types 102, 126, 142, 144"),
            std::string::npos)
      << iges.warnings[0];
}

TEST(Iges, LensFileHasNineBicubicSurfacesAndARayHitsIt) {
  const IgesSurfaces iges = load_iges(data_path("iges/sunglasses_lens.igs"));
  ASSERT_EQ(iges.patches.size(), 9u);
  EXPECT_EQ(iges.skipped_entities, 0);
  EXPECT_TRUE(iges.warnings.empty());
  for (const RationalPatch& p : iges.patches) {
    testing::expect_net(p, 4, 4, 16, 16);
  }
  Scene scene;
  scene.add_shape(ShapeKind::iges, iges.patches);
  const double size = glm::length(scene.size());
  // Aim along the normal at the middle of patch 4 from well outside the lens.
  const RationalPatch& mid = iges.patches[4];
  const SurfacePoint s = evaluate(mid, 0.5 * (mid.u_min() + mid.u_max()),
                                  0.5 * (mid.v_min() + mid.v_max()));
  Ray ray;
  ray.origin = s.position + 2.0 * size * s.normal;
  ray.direction = -s.normal;
  RayCounters counters;
  const SceneHit hit = intersect_scene(scene, ray, IntersectParams{}, counters);
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.patch, 4);
  EXPECT_LT(glm::length(hit.point - s.position), 1e-6 * size);
  // And a ray beside the lens misses it.
  ray.origin = s.position + 2.0 * size * s.normal + 2.0 * size * glm::normalize(s.du);
  EXPECT_FALSE(intersect_scene(scene, ray, IntersectParams{}, counters).hit);
}

TEST(Iges, Entity124TransformIsApplied) {
  const double rot_z[3][3] = {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
  const double shift[3] = {10, 0, 0};
  const IgesSurfaces iges =
      parse_iges(write_iges({{128, testing::bilinear_128(), 3}, {124, matrix_124(rot_z, shift)}}),
                 "t.igs");
  ASSERT_EQ(iges.patches.size(), 1u);
  EXPECT_EQ(iges.skipped_entities, 0);  // a 124 is consumed, not skipped
  EXPECT_TRUE(iges.warnings.empty());
  const RationalPatch& p = iges.patches[0];
  EXPECT_EQ(p.cartesian(0, 0), Vec3(10, 0, 0));
  EXPECT_EQ(p.cartesian(1, 0), Vec3(10, 1, 0));   // (1,0,0) turned to +y, then shifted
  EXPECT_EQ(p.cartesian(0, 1), Vec3(9, 0, 0));    // (0,1,0) turned to -x
}

TEST(Iges, Entity124ChainAppliesTheInnerMatrixFirst) {
  // 128 -> 124 (rotate about z, shift x by 10) -> 124 (scale 2): x' = 2 (R x + T).
  const double rot_z[3][3] = {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
  const double scale[3][3] = {{2, 0, 0}, {0, 2, 0}, {0, 0, 2}};
  const double shift[3] = {10, 0, 0};
  const double none[3] = {0, 0, 0};
  const IgesSurfaces iges = parse_iges(
      write_iges({{128, testing::bilinear_128(1.0), 3},
                  {124, matrix_124(rot_z, shift), 5},
                  {124, matrix_124(scale, none)}}),
      "t.igs");
  ASSERT_EQ(iges.patches.size(), 1u);
  EXPECT_EQ(iges.patches[0].cartesian(1, 0), Vec3(20, 2, 2));
}

// ---- errors: one per kind, at the physical line ------------------------------------------

TEST(IgesErrors, ShortLineAndLongLine) {
  std::vector<std::string> lines = split_lines(one_surface());
  lines[2].resize(60);
  expect_iges_error(join_lines(lines), 3, "columns 73-80 must hold the section letter");
  lines = split_lines(one_surface());
  lines[3] += "  x";
  expect_iges_error(join_lines(lines), 4, "longer than 80 columns");
}

TEST(IgesErrors, SectionLetterOrderAndFormat) {
  const std::string f = one_surface();
  expect_iges_error(overwrite(f, 3, 73, "X"), 3, "expected a section letter");
  expect_iges_error(overwrite(f, 1, 73, "C"), 1, "compressed or binary");
  std::vector<std::string> lines = split_lines(f);
  std::swap(lines[1], lines[2]);  // D line before the G line
  expect_iges_error(join_lines(lines), 3, "G line after the D section");
}

TEST(IgesErrors, SequenceNumbers) {
  expect_iges_error(overwrite(one_surface(), 4, 74, "      9"), 4,
                    "D section sequence number '9', expected 2");
}

TEST(IgesErrors, GlobalDelimiters) {
  expect_iges_error(overwrite(one_surface(), 2, 1, "2H"), 2,
                    "global section: field 1 (parameter delimiter)");
}

TEST(IgesErrors, DirectoryFields) {
  const std::string f = one_surface();
  expect_iges_error(overwrite(f, 3, 49, "      x1"), 3,
                    "D entry field 7 (transformation matrix, columns 49-56): expected an integer, "
                    "got 'x1'");
  std::vector<std::string> lines = split_lines(f);
  lines.erase(lines.begin() + 3);  // drop the entry's second line
  expect_iges_error(join_lines(lines), 3, "middle of an entry");
  expect_iges_error(overwrite(f, 4, 1, "     126"), 4,
                    "entity type 126 on its second line, 128 on its first");
}

TEST(IgesErrors, ParameterDataOwnerAndType) {
  const std::string f = one_surface();
  expect_iges_error(overwrite(f, 5, 66, "      3"), 5,
                    "P line belongs to D entry '3', expected 1");
  expect_iges_error(overwrite(f, 5, 1, "127"), 5,
                    "parameter data starts with '127', expected the entity type 128");
}

TEST(IgesErrors, BadNumberIsReportedOnItsLine) {
  const std::string f = one_surface();
  const int line = testing::line_containing(f, "1D0");
  ASSERT_GT(line, 5);  // the points are on the record's second P line
  expect_iges_error(testing::replace_once(f, "1D0", "1Q0"), line,
                    "entity 128 (D 1) parameter 25 (X): expected a real number, got '1Q0'");
}

TEST(IgesErrors, DefaultedFieldAndHollerithString) {
  std::vector<std::string> params = testing::bilinear_128();
  params[9] = "";  // the first knot left to its default
  expect_iges_error(write_iges({{128, params, 0}}), 5,
                    "parameter 10 (knot S): expected a real number, got an empty (defaulted) "
                    "field");
  // A Hollerith string keeps its delimiter: one parameter 'a,b', not two.
  params[9] = "3Ha,b";
  expect_iges_error(write_iges({{128, params, 0}}), 5,
                    "parameter 10 (knot S): expected a real number, got 'a,b'");
}

TEST(IgesErrors, TooFewParametersAndNoRecordDelimiter) {
  std::vector<std::string> params = testing::bilinear_128();
  params.resize(params.size() - 4);
  const std::string shortened = write_iges({{128, params, 0}});
  expect_iges_error(shortened, testing::line_containing(shortened, "0D0;"),
                    "parameter 37 (U0..V1) missing: the record has 33");
  const std::string f = one_surface();
  const int last = testing::line_containing(f, "1.;");  // the record's end (G has a ';' too)
  expect_iges_error(testing::replace_once(f, "1.;", "1.,"), last,
                    "parameter data ends without the record delimiter ';'");
}

TEST(IgesErrors, TransformPointers) {
  const std::vector<std::string> color = {"0.", "0.", "0."};
  expect_iges_error(write_iges({{128, testing::bilinear_128(), 3}, {314, color}}), 3,
                    "transformation pointer 3 names entity 314, not 124");
  expect_iges_error(write_iges({{128, testing::bilinear_128(), 4}}), 3,
                    "transformation pointer 4: not a D entry");
  const double id[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const double zero[3] = {0, 0, 0};
  expect_iges_error(write_iges({{128, testing::bilinear_128(), 3}, {124, matrix_124(id, zero), 3}}),
                    5, "transformation chain through D 3 loops");
}

TEST(IgesErrors, DomainSubRangeIsUnsupported) {
  std::vector<std::string> params = testing::bilinear_128();
  params[params.size() - 3] = "0.5";  // U1
  const std::string f = write_iges({{128, params, 0}});
  expect_iges_error(f, testing::line_containing(f, "0.5"),
                    "U0..U1 = [0, 0.5] differs from the knot domain [0, 1] (a sub-range is not "
                    "supported)");
}

TEST(IgesErrors, InvalidGeometryAndNoSurface) {
  std::vector<std::string> params = testing::bilinear_128();
  params[17] = "0.";  // the first weight
  expect_iges_error(write_iges({{128, params, 0}}), 3, "entity 128 (D 1): ");
  expect_iges_error(write_iges({{314, {"0.", "0.", "0."}}}), 0, "no rational B-spline surface");
}

}  // namespace
}  // namespace rbsim
