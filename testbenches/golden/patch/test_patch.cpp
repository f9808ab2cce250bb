// RationalPatch construction helpers and validate(): every rejection names its field.
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "golden/patch.h"
#include "testing.h"

namespace rbsim {
namespace {

using test::geometry_error_of;

// A valid bicubic 4x5 B-spline patch (two spans along v) with weights 1, on a height field.
RationalPatch sample_patch() {
  RationalPatch p;
  p.order_u = 4;
  p.order_v = 4;
  p.count_u = 4;
  p.count_v = 5;
  p.knots_u = bezier_knots(4);
  p.knots_v = clamped_uniform_knots(5, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 5; ++j) p.points.emplace_back(i, j, 0.1 * i * j, 1.0);
  return p;
}

TEST(Patch, ClampedUniformKnots) {
  EXPECT_EQ(clamped_uniform_knots(4, 4), (std::vector<double>{0, 0, 0, 0, 1, 1, 1, 1}));
  EXPECT_EQ(clamped_uniform_knots(5, 3), (std::vector<double>{0, 0, 0, 1.0 / 3, 2.0 / 3, 1, 1, 1}));
  EXPECT_EQ(bezier_knots(2), (std::vector<double>{0, 0, 1, 1}));
  EXPECT_THROW(clamped_uniform_knots(2, 3), GeometryError);
}

TEST(Patch, MakePatchStoresHomogeneousPoints) {
  const RationalPatch p = make_patch(2, 2, bezier_knots(2), bezier_knots(2),
                                     {{glm::dvec4(1, 2, 3, 2), glm::dvec4(4, 5, 6, 1)},
                                      {glm::dvec4(7, 8, 9, 0.5), glm::dvec4(0, 0, 0, 1)}});
  EXPECT_EQ(p.count_u, 2);
  EXPECT_EQ(p.count_v, 2);
  EXPECT_EQ(p.at(0, 0), HPoint(2, 4, 6, 2));  // P3: w·(P, 1)
  EXPECT_EQ(p.at(0, 1), HPoint(4, 5, 6, 1));
  EXPECT_EQ(p.at(1, 0), HPoint(3.5, 4, 4.5, 0.5));
  EXPECT_EQ(p.cartesian(1, 0), Vec3(7, 8, 9));
  EXPECT_EQ(p.u_min(), 0.0);
  EXPECT_EQ(p.v_max(), 1.0);
}

TEST(Patch, MakePatchRejectsRaggedRows) {
  const std::string m = geometry_error_of([] {
    make_patch(2, 2, bezier_knots(2), bezier_knots(2),
               {{glm::dvec4(0, 0, 0, 1), glm::dvec4(1, 0, 0, 1)}, {glm::dvec4(0, 1, 0, 1)}});
  });
  EXPECT_NE(m.find("row 1 has 1 points, expected 2"), std::string::npos) << m;
}

TEST(Patch, IsBezier) {
  RationalPatch p = sample_patch();
  EXPECT_FALSE(p.is_bezier());  // two spans along v
  p.count_v = 4;
  p.knots_v = bezier_knots(4);
  p.points.resize(16);
  EXPECT_TRUE(p.is_bezier());
  p.knots_v = {0, 0, 0, 0.5, 1, 1, 1, 1};  // order == count but not clamped at the start
  EXPECT_FALSE(p.is_bezier());
}

TEST(Patch, IsPolynomialUsesTrueWeights) {
  RationalPatch p = sample_patch();
  EXPECT_TRUE(p.is_polynomial());
  for (HPoint& q : p.points) q *= 3.0;  // a common weight is still polynomial
  EXPECT_TRUE(p.is_polynomial());
  p.at(2, 3) *= 2.0;
  EXPECT_FALSE(p.is_polynomial());
  // The postponed-division factor restores the weight: p / f has weight 3 again.
  p.factors.assign(p.points.size(), 1.0);
  p.factors[2 * 5 + 3] = 2.0;
  EXPECT_TRUE(p.is_polynomial());
}

TEST(Patch, ValidAcceptsSample) { EXPECT_NO_THROW(validate(sample_patch())); }

void expect_invalid(const std::function<void(RationalPatch&)>& corrupt,
                    const std::string& expected_message) {
  RationalPatch p = sample_patch();
  corrupt(p);
  const std::string m = geometry_error_of([&] { validate(p); });
  EXPECT_NE(m.find(expected_message), std::string::npos)
      << "message: '" << m << "', expected to contain '" << expected_message << "'";
}

TEST(PatchValidate, OrderOutOfRange) {
  expect_invalid([](RationalPatch& p) { p.order_u = 1; }, "order_u 1 outside [2, 16]");
  expect_invalid([](RationalPatch& p) { p.order_v = 17; }, "order_v 17 outside [2, 16]");
}

TEST(PatchValidate, CountBelowOrder) {
  expect_invalid([](RationalPatch& p) { p.order_v = 6; }, "count_v 5 is below order_v 6");
}

TEST(PatchValidate, KnotVectorLength) {
  expect_invalid([](RationalPatch& p) { p.knots_u.pop_back(); },
                 "knots_u: length 7, expected 8 (count 4 + order 4)");
}

TEST(PatchValidate, DecreasingKnots) {
  expect_invalid([](RationalPatch& p) { p.knots_v[4] = -0.5; },
                 "knots_v: decreasing at index 4 (0 > -0.5)");
}

TEST(PatchValidate, NonFiniteKnot) {
  expect_invalid([](RationalPatch& p) { p.knots_v[8] = std::nan(""); },
                 "knots_v: knot 8 is not finite");
}

TEST(PatchValidate, MultiplicityAboveOrder) {
  // Order 2 with a triple interior knot: 0 0 .5 .5 .5 1 1 for 5 points.
  expect_invalid(
      [](RationalPatch& p) {
        p.order_v = 2;
        p.knots_v = {0, 0, 0.5, 0.5, 0.5, 1, 1};
      },
      "knots_v: knot 0.5 at index 2 has multiplicity 3, above the order 2");
}

TEST(PatchValidate, EmptyDomain) {
  // Every multiplicity is within the order, but knots[3] == knots[4] = 1: [1, 1].
  expect_invalid([](RationalPatch& p) { p.knots_u = {0, 0, 0, 1, 1, 2, 2, 2}; },
                 "knots_u: empty domain [1, 1]");
}

TEST(PatchValidate, NonPositiveWeight) {
  expect_invalid([](RationalPatch& p) { p.at(1, 2).w = 0.0; },
                 "weight of control point (1, 2) is 0");
  expect_invalid([](RationalPatch& p) { p.at(3, 4).w = -1.0; },
                 "weight of control point (3, 4) is -1");
}

TEST(PatchValidate, NonFiniteWeight) {
  expect_invalid(
      [](RationalPatch& p) { p.at(0, 1).w = std::numeric_limits<double>::infinity(); },
      "weight of control point (0, 1) is inf");
}

TEST(PatchValidate, NonFiniteCoordinate) {
  expect_invalid([](RationalPatch& p) { p.at(2, 3).y = std::nan(""); },
                 "control point (2, 3) has a non-finite coordinate");
}

TEST(PatchValidate, PointCount) {
  expect_invalid([](RationalPatch& p) { p.points.pop_back(); },
                 "points: size 19, expected 20 (count_u 4 x count_v 5)");
}

TEST(PatchValidate, FactorsSize) {
  expect_invalid([](RationalPatch& p) { p.factors.assign(3, 1.0); },
                 "factors: size 3, expected 20");
}

TEST(PatchValidate, FactorsPositiveFinite) {
  expect_invalid(
      [](RationalPatch& p) {
        p.factors.assign(20, 1.0);
        p.factors[7] = 0.0;
      },
      "factors: control point (1, 2) has factor 0");
  expect_invalid(
      [](RationalPatch& p) {
        p.factors.assign(20, 1.0);
        p.factors[19] = std::nan("");
      },
      "factors: control point (3, 4) has factor nan");
}

}  // namespace
}  // namespace rbsim
