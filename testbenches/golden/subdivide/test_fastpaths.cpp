// skip.polynomial and skip.bezier: the kernels' fast paths against the
// 4-lane Oslo path they replace, and whole intersections with each switch off and on.
//
// Stated tolerance (docs/numerics.md "Arithmetic skips"): de Casteljau with 3 lanes is the
// 4-lane de Casteljau bit for bit ((c + c) / 2 = c); the polynomial Oslo path gives x, y, z
// bit for bit and an exact w where the 4-lane w lane rounds R_w / f, and the Bézier path
// computes other (more accurate) points than the Oslo triangles. Hits therefore agree in
// hit/miss and within 1e-9 in t, u, v (Newton converges on the root patch either way).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "golden/box.h"
#include "golden/intersect.h"
#include "golden/patch.h"
#include "golden/shapes.h"
#include "golden/subdivide.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A bicubic polynomial B-spline (6 x 6 points, 3 spans each way, all weights `w`): not Bézier,
// so it takes the Oslo path, with the w lane skipped.
RationalPatch wavy(double w = 1.0) {
  std::vector<std::vector<glm::dvec4>> pts(6, std::vector<glm::dvec4>(6));
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const double x = -1.0 + 0.4 * i, y = -1.0 + 0.4 * j;
      pts[i][j] = glm::dvec4(x, y, 0.3 * std::sin(3.0 * x) * std::cos(2.0 * y), w);
    }
  return make_patch(4, 4, clamped_uniform_knots(6, 4), clamped_uniform_knots(6, 4), pts);
}

SubdivisionOptions with(bool polynomial, bool bezier, bool postpone = false) {
  SubdivisionOptions o;
  o.skip_polynomial = polynomial;
  o.skip_bezier = bezier;
  o.postpone_division = postpone;
  return o;
}

TEST(FastPaths, DetectsPolynomialAndBezierPatches) {
  const SubdivisionOptions on = with(true, true);
  EXPECT_TRUE(takes_polynomial_path(wavy(), on));
  EXPECT_FALSE(takes_bezier_path(wavy(), on));
  EXPECT_TRUE(takes_polynomial_path(teapot()[0], on));
  EXPECT_TRUE(takes_bezier_path(teapot()[0], on));
  const RationalPatch sphere = make_sphere(Vec3(0.0), 1.0)[0];
  EXPECT_FALSE(takes_polynomial_path(sphere, on));
  EXPECT_FALSE(takes_bezier_path(sphere, on));
  EXPECT_FALSE(takes_polynomial_path(wavy(), with(false, true)));
  EXPECT_FALSE(takes_bezier_path(teapot()[0], with(true, false)));
  // Postponed, a constant weight other than 1 would need R_w = c·f: not taken.
  EXPECT_TRUE(takes_polynomial_path(wavy(2.0), with(true, true, false)));
  EXPECT_FALSE(takes_polynomial_path(wavy(2.0), with(true, true, true)));
}

// x, y, z bit for bit; w exactly the constant on the fast path, the rounded lane off it.
void expect_polynomial_halves(const RationalPatch& in, bool postpone) {
  for (bool along_u : {true, false}) {
    for (Half h : {Half::low, Half::high}) {
      RationalPatch fast, slow;
      SubdivisionWork wf, ws;
      (along_u ? bisect_u : bisect_v)(in, h, fast, with(true, false, postpone), &wf);
      (along_u ? bisect_u : bisect_v)(in, h, slow, with(false, false, postpone), &ws);
      ASSERT_EQ(fast.points.size(), slow.points.size());
      ASSERT_EQ(fast.factors.size(), slow.factors.size());
      const double c = in.points[0].w;
      for (std::size_t i = 0; i < fast.points.size(); ++i) {
        for (int a = 0; a < 3; ++a) ASSERT_TRUE(same_bits(fast.points[i][a], slow.points[i][a]));
        if (postpone) {
          ASSERT_TRUE(same_bits(fast.factors[i], slow.factors[i]));
          EXPECT_EQ(fast.points[i].w, fast.factors[i]);  // R_w = 1 · f
        } else {
          EXPECT_EQ(fast.points[i].w, c);
          EXPECT_NEAR(slow.points[i].w, c, 1e-14 * c);
        }
      }
      EXPECT_LT(wf.multiplies, ws.multiplies);
      EXPECT_LT(wf.adds, ws.adds);
      // The halves stay polynomial, so the next level takes the path again.
      EXPECT_TRUE(takes_polynomial_path(fast, with(true, false, postpone)));
    }
  }
}

TEST(FastPaths, PolynomialOsloKeepsXyzBitForBitAndWExact) {
  expect_polynomial_halves(wavy(), false);
  expect_polynomial_halves(wavy(), true);
  expect_polynomial_halves(wavy(2.0), false);
}

TEST(FastPaths, PolynomialDeCasteljauIsBitIdenticalToFourLanes) {
  for (const RationalPatch& p : {teapot()[5], teapot()[20]}) {
    Quad fast, slow;
    subpatches_of(p, fast, with(true, true));
    subpatches_of(p, slow, with(false, true));
    for (std::size_t q = 0; q < 4; ++q)
      for (std::size_t i = 0; i < fast[q].points.size(); ++i)
        for (int a = 0; a < 4; ++a)
          ASSERT_TRUE(same_bits(fast[q].points[i][a], slow[q].points[i][a])) << q << " " << i;
  }
}

TEST(FastPaths, BezierHalvesComputedTogetherOrApartAreBitIdentical) {
  const RationalPatch p = teapot()[9];
  for (bool along_u : {true, false}) {
    RationalPatch lo, hi, lo1, hi1;
    SubdivisionWork both, one;
    bisect_halves(p, along_u, &lo, &hi, with(true, true), &both);
    (along_u ? bisect_u : bisect_v)(p, Half::low, lo1, with(true, true), &one);
    (along_u ? bisect_u : bisect_v)(p, Half::high, hi1, with(true, true), &one);
    for (std::size_t i = 0; i < lo.points.size(); ++i)
      for (int a = 0; a < 4; ++a) {
        ASSERT_TRUE(same_bits(lo.points[i][a], lo1.points[i][a]));
        ASSERT_TRUE(same_bits(hi.points[i][a], hi1.points[i][a]));
      }
    EXPECT_EQ(both.multiplies, 0);  // adds and halvings only
    EXPECT_EQ(both.adds * 2, one.adds);  // one triangle per curve for both halves
    EXPECT_EQ(both.new_points, one.new_points);
  }
}

// The box unit: weight-1 patches skip the division bit for bit; fp32 boxes contain fp64's.
TEST(FastPaths, BoxWithoutDivisionIsBitIdenticalAndFp32BoxesAreConservative) {
  ArithFormat fp64, fp32;
  fp32.format = NumberFormat::fp32;
  for (const RationalPatch& p : {wavy(), teapot()[3], make_sphere(Vec3(0.3), 2.0)[0]}) {
    const Box ref = box_of(p);
    const Box fast = box_of(p, fp64, true);
    const Box f32 = box_of(p, fp32, false);
    for (int a = 0; a < 3; ++a) {
      EXPECT_TRUE(same_bits(ref.lo[a], fast.lo[a]));
      EXPECT_TRUE(same_bits(ref.hi[a], fast.hi[a]));
      EXPECT_LE(f32.lo[a], ref.lo[a]);
      EXPECT_GE(f32.hi[a], ref.hi[a]);
      EXPECT_EQ(static_cast<double>(static_cast<float>(f32.lo[a])), f32.lo[a]);  // on the grid
    }
  }
  EXPECT_FALSE(box_divides(wavy(), true));
  EXPECT_TRUE(box_divides(wavy(), false));
  EXPECT_TRUE(box_divides(wavy(2.0), true));
}

struct Traced {
  std::vector<PatchHit> hits;
  RayCounters counters;
};

Traced trace(const std::vector<RationalPatch>& patches, const std::vector<Ray>& rays,
          const IntersectParams& p) {
  Traced r;
  for (const Ray& ray : rays) r.hits.push_back(nearest_patch_hit(patches, ray, p, r.counters));
  return r;
}

std::vector<Ray> grid(Vec3 eye, Vec3 target, double spread, int n) {
  std::vector<Ray> rays;
  const Vec3 f = target - eye;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Ray r;
      r.origin = eye;
      const double a = spread * (2.0 * (i + 0.5) / n - 1.0);
      const double b = spread * (2.0 * (j + 0.5) / n - 1.0);
      r.direction = f + Vec3(a, 0.0, b) * std::sqrt(glm::dot(f, f));
      rays.push_back(r);
    }
  return rays;
}

void expect_same_image(const Traced& on, const Traced& off) {
  ASSERT_EQ(on.hits.size(), off.hits.size());
  for (std::size_t i = 0; i < on.hits.size(); ++i) {
    ASSERT_EQ(on.hits[i].hit, off.hits[i].hit) << i;
    if (!on.hits[i].hit) continue;
    EXPECT_NEAR(on.hits[i].t, off.hits[i].t, 1e-9) << i;
    EXPECT_NEAR(on.hits[i].u, off.hits[i].u, 1e-9) << i;
    EXPECT_NEAR(on.hits[i].v, off.hits[i].v, 1e-9) << i;
  }
}

TEST(FastPaths, HitsWithEachSwitchOffEqualOnWithinTolerance) {
  struct Case {
    const char* name;
    std::vector<RationalPatch> patches;
    std::vector<Ray> rays;
    bool polynomial_applies;
    bool all_bezier;  // every bisection Bézier (the teapot); else deep subpatches become so
  };
  const std::vector<Case> cases = {
      {"teapot", teapot(), grid(Vec3(0.0, -10.0, 2.0), Vec3(0.0, 0.0, 1.5), 0.3, 16), true, true},
      {"sphere", make_sphere(Vec3(0.0), 1.0), grid(Vec3(0.0, -5.0, 0.5), Vec3(0.0), 0.25, 16),
       false, false},
      {"wavy", {wavy()}, grid(Vec3(0.1, -0.2, 4.0), Vec3(0.0), 0.3, 16), true, false}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    IntersectParams on;
    on.max_depth = 10;
    IntersectParams no_poly = on, no_bez = on;
    no_poly.subdivision.skip_polynomial = false;
    no_bez.subdivision.skip_bezier = false;
    const Traced a = trace(c.patches, c.rays, on);
    const Traced b = trace(c.patches, c.rays, no_poly);
    const Traced d = trace(c.patches, c.rays, no_bez);
    expect_same_image(a, b);
    expect_same_image(a, d);
    int hits = 0;
    for (const PatchHit& h : a.hits) hits += h.hit;
    EXPECT_GT(hits, 20);
    EXPECT_EQ(a.counters.polynomial_bisections > 0, c.polynomial_applies);
    // A bisection leaves fewer spans: below the knot spacing a subpatch is one span.
    EXPECT_GT(a.counters.bezier_bisections, 0);
    EXPECT_EQ(a.counters.bezier_bisections == a.counters.bisections, c.all_bezier);
    EXPECT_EQ(b.counters.polynomial_bisections, 0);
    EXPECT_EQ(d.counters.bezier_bisections, 0);
  }
}

}  // namespace
}  // namespace rbsim
