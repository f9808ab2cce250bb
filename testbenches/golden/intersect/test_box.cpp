// Box unit and ray-box unit kernels: box_of over homogeneous nets, the slab test's edge
// cases (parallel rays, clamping to [t_min, t_max], touching, negative zero).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "golden/box.h"
#include "golden/patch.h"

namespace rbsim {
namespace {

RationalPatch weighted_bilinear() {
  // Cartesian corners (0,0,0) (2,0,1) (0,3,0) (1,1,-1) with unequal weights: the box is of
  // the Cartesian points, not of the homogeneous ones.
  return make_patch(2, 2, bezier_knots(2), bezier_knots(2),
                    {{glm::dvec4(0, 0, 0, 1.0), glm::dvec4(0, 3, 0, 4.0)},
                     {glm::dvec4(2, 0, 1, 0.5), glm::dvec4(1, 1, -1, 2.0)}});
}

TEST(Box, OfCartesianControlPoints) {
  const Box b = box_of(weighted_bilinear());
  EXPECT_EQ(b.lo, Vec3(0, 0, -1));
  EXPECT_EQ(b.hi, Vec3(2, 3, 1));
}

TEST(Box, PostponedFactorsCancel) {
  RationalPatch p = weighted_bilinear();
  const Box plain = box_of(p);
  // R = f·p for the modified Oslo algorithm's postponed division: same Cartesian points.
  p.factors = {0.5, 2.0, 4.0, 0.25};
  for (std::size_t i = 0; i < p.points.size(); ++i) p.points[i] *= p.factors[i];
  const Box scaled = box_of(p);
  EXPECT_EQ(scaled.lo, plain.lo);
  EXPECT_EQ(scaled.hi, plain.hi);
}

TEST(Box, Diagonal) {
  Box b;
  b.lo = Vec3(1, 1, 1);
  b.hi = Vec3(2, 3, 3);
  EXPECT_DOUBLE_EQ(b.diagonal(), 3.0);
  EXPECT_EQ(b.extent(), Vec3(1, 2, 2));
}

Box unit_box() {
  Box b;
  b.lo = Vec3(0.0);
  b.hi = Vec3(1.0);
  return b;
}

Ray ray_of(Vec3 o, Vec3 d) {
  Ray r;
  r.origin = o;
  r.direction = d;
  return r;
}

// Hit with the given entry and exit.
void expect_hit(const RayBoxHit& h, double t_near, double t_far) {
  EXPECT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t_near, t_near);
  EXPECT_DOUBLE_EQ(h.t_far, t_far);
}

RayBoxHit test_unit(Vec3 o, Vec3 d) { return RayBoxTester(ray_of(o, d)).test(unit_box()); }

TEST(RayBox, HitFromOutside) {
  expect_hit(test_unit({-1, 0.5, 0.5}, {2, 0, 0}), 0.5, 1.0);
}

TEST(RayBox, NegativeDirection) {
  expect_hit(test_unit({0.5, 3, 0.5}, {0, -1, 0}), 2.0, 3.0);
}

TEST(RayBox, Miss) {
  EXPECT_FALSE(test_unit({-1, 2, 0.5}, {1, 0.1, 0}).hit);
  // Pointing away: the box is at negative t only, clamped out by t_min = 0.
  EXPECT_FALSE(test_unit({2, 0.5, 0.5}, {1, 0, 0}).hit);
}

TEST(RayBox, ParallelInsideSlab) {
  // d.y = d.z = 0 with the origin inside both slabs: those axes constrain nothing, and no
  // 0 · inf NaN reaches t_near / t_far.
  const RayBoxHit h = test_unit({-1, 0.5, 0.5}, {1, 0, 0});
  EXPECT_FALSE(std::isnan(h.t_near) || std::isnan(h.t_far));
  expect_hit(h, 1.0, 2.0);
}

TEST(RayBox, ParallelOutsideSlab) {
  EXPECT_FALSE(test_unit({-1, 1.5, 0.5}, {1, 0, 0}).hit);
  EXPECT_FALSE(test_unit({-1, -0.5, 0.5}, {1, 0, 0}).hit);
}

TEST(RayBox, ParallelOnFacePlane) {
  // Origin exactly on the y = 1 face plane: (hi - o) = 0 would give 0 · inf = NaN with a
  // naive slab test; the closed slab counts it as inside.
  expect_hit(test_unit({-1, 1.0, 0.5}, {1, 0, 0}), 1.0, 2.0);
}

TEST(RayBox, NegativeZeroDirection) {
  expect_hit(test_unit({-1, 0.5, 0.5}, {1, -0.0, -0.0}), 1.0, 2.0);
  EXPECT_FALSE(test_unit({-1, 1.5, 0.5}, {1, -0.0, 0.0}).hit);
}

TEST(RayBox, ZeroDirectionInsideAndOutside) {
  // A degenerate ray is a point: inside the box it hits over the whole [t_min, t_max].
  Ray r = ray_of({0.5, 0.5, 0.5}, {0, 0, 0});
  r.t_max = 7.0;
  expect_hit(RayBoxTester(r).test(unit_box()), 0.0, 7.0);
  EXPECT_FALSE(test_unit({2, 0.5, 0.5}, {0, 0, 0}).hit);
}

TEST(RayBox, OriginInsideClampsToTMin) {
  Ray r = ray_of({0.5, 0.5, 0.5}, {1, 0, 0});
  r.t_min = 0.1;
  const RayBoxHit h = RayBoxTester(r).test(unit_box());
  EXPECT_TRUE(h.hit);
  EXPECT_EQ(h.t_near, 0.1);
  EXPECT_DOUBLE_EQ(h.t_far, 0.5);
}

TEST(RayBox, TMaxClampsAndCuts) {
  Ray r = ray_of({-1, 0.5, 0.5}, {1, 0, 0});
  r.t_max = 1.5;
  RayBoxHit h = RayBoxTester(r).test(unit_box());
  EXPECT_TRUE(h.hit);
  EXPECT_EQ(h.t_far, 1.5);
  r.t_max = 0.5;  // the box starts at t = 1
  EXPECT_FALSE(RayBoxTester(r).test(unit_box()).hit);
  r.t_min = 2.5;  // the box ended at t = 2
  r.t_max = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(RayBoxTester(r).test(unit_box()).hit);
}

TEST(RayBox, TouchingEdgeCountsAsHit) {
  // Through the edge x = 1, y = 1: t_near == t_far.
  const RayBoxHit h = test_unit({0, 2, 0.5}, {1, -1, 0});
  EXPECT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t_near, h.t_far);
  EXPECT_DOUBLE_EQ(h.t_near, 1.0);
}

TEST(RayBox, FlatBox) {
  // A planar subpatch has a zero-thickness box; a ray crossing it hits at one t.
  Box flat;
  flat.lo = Vec3(0, 0, 0.25);
  flat.hi = Vec3(1, 1, 0.25);
  const RayBoxHit h = RayBoxTester(ray_of({0.5, 0.5, 1}, {0, 0, -1})).test(flat);
  EXPECT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t_near, 0.75);
  EXPECT_DOUBLE_EQ(h.t_far, 0.75);
}

}  // namespace
}  // namespace rbsim
