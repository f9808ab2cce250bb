// Conservative boxes in every format: rays aimed at points of the shared
// edges and corners of closed surfaces (sphere, teapot body), away from the silhouette,
// hit in fp32 and fixed point exactly as in fp64, near the same t; and fp32/fixed keep the
// staged/recursive bit-identity.
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "golden/evaluate.h"
#include "golden/intersect.h"
#include "golden/shapes.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

struct Aim {
  Ray ray;
  Vec3 target;
};

// Distinct knot values inside a patch's domain (its boundary and interior knot lines: the
// edges it shares with its neighbours and between its own spans).
std::vector<double> knot_lines(const std::vector<double>& knots, double lo, double hi) {
  std::vector<double> out;
  for (double k : knots) {
    if (k >= lo && k <= hi && (out.empty() || k != out.back())) out.push_back(k);
  }
  return out;
}

// Rays at points of every patch's knot lines (at random parameters along them) and at
// their crossings (corners), from 2 scene sizes away, inside a 60-degree cone around the
// outward normal there (so far from the silhouette).
std::vector<Aim> edge_rays(const std::vector<RationalPatch>& patches, double size,
                           int per_edge, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Aim> out;
  for (const RationalPatch& p : patches) {
    const double u0 = p.u_min(), u1 = p.u_max(), v0 = p.v_min(), v1 = p.v_max();
    const auto us = knot_lines(p.knots_u, u0, u1);
    const auto vs = knot_lines(p.knots_v, v0, v1);
    std::vector<std::pair<double, double>> targets;
    for (double u : us) {
      for (int i = 0; i < per_edge; ++i) targets.emplace_back(u, v0 + unit(rng) * (v1 - v0));
      for (double v : vs) targets.emplace_back(u, v);
    }
    for (double v : vs) {
      for (int i = 0; i < per_edge; ++i) targets.emplace_back(u0 + unit(rng) * (u1 - u0), v);
    }
    for (const auto& [u, v] : targets) {
      const SurfacePoint sp = evaluate(p, u, v);
      if (!(glm::length(sp.normal) > 0.5)) continue;
      Vec3 dir;
      do {
        dir = glm::normalize(Vec3(n(rng), n(rng), n(rng)));
      } while (glm::dot(dir, sp.normal) < 0.5);
      Aim a;
      a.target = sp.position;
      a.ray.origin = sp.position + 2.0 * size * dir;
      a.ray.direction = -dir;
      out.push_back(a);
    }
  }
  return out;
}

struct Nearest {
  double t = HUGE_VAL;  // inf when no patch is hit
  bool converged = false;
};

// Nearest hit over the patches.
Nearest nearest(const std::vector<RationalPatch>& patches, const Ray& ray,
                const IntersectParams& params) {
  Nearest n;
  for (const RationalPatch& p : patches) {
    RayCounters c;
    const PatchHit h = intersect_patch(p, ray, params, c);
    if (h.hit && h.t < n.t) {
      n.t = h.t;
      n.converged = h.newton_converged;
    }
  }
  return n;
}

IntersectParams params_for(NumberFormat format, FactorRemedy remedy) {
  IntersectParams params;
  params.max_depth = 10;
  params.subdivision.arith.format = format;
  params.subdivision.arith.remedy = remedy;
  // The remedies act on the Oslo path's factors (the teapot is Bézier: skip.bezier would
  // carry none); the fast path's holes are tested in the stress suite.
  params.subdivision.skip_bezier = false;
  return params;
}

// The ray reaches the surface at the aimed point or in front of it (a closed surface can
// be entered earlier, but never later than the aimed point).
void expect_no_holes(const std::vector<RationalPatch>& patches, const std::vector<Aim>& rays,
                     double size, const IntersectParams& params) {
  int misses = 0, late = 0;
  for (const Aim& a : rays) {
    const double t_aim = glm::length(a.ray.origin - a.target);
    const double t = nearest(patches, a.ray, params).t;
    if (!std::isfinite(t)) {
      ++misses;
    } else if (t > t_aim + 1e-4 * size) {
      ++late;
    }
  }
  EXPECT_EQ(misses, 0) << "of " << rays.size();
  EXPECT_EQ(late, 0) << "of " << rays.size();
}

struct Case {
  NumberFormat format;
  FactorRemedy remedy;
};
const Case kCases[] = {{NumberFormat::fp64, FactorRemedy::none},
                       {NumberFormat::fp32, FactorRemedy::unit_knots},
                       {NumberFormat::fixed, FactorRemedy::unit_knots}};

void expect_no_holes_in_every_format(const std::vector<RationalPatch>& patches,
                                     const std::vector<Aim>& rays, double size) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(to_string(c.format));
    expect_no_holes(patches, rays, size, params_for(c.format, c.remedy));
  }
}

TEST(ConservativeBoxes, SphereSharedEdgesHaveNoHoles) {
  const auto sphere = make_sphere(Vec3(0.25, -0.5, 0.125), 1.5);
  const auto rays = edge_rays(sphere, 3.0, 40, 3);
  ASSERT_GT(rays.size(), 300u);
  expect_no_holes_in_every_format(sphere, rays, 3.0);
}

TEST(ConservativeBoxes, TeapotBodyEdgesHaveNoHoles) {
  // Body patches of the Utah teapot: 4 to 11 (rim and body rows of the classic data set).
  const auto all = teapot();
  const std::vector<RationalPatch> body(all.begin() + 4, all.begin() + 12);
  const auto rays = edge_rays(body, 6.0, 8, 4);
  ASSERT_GT(rays.size(), 200u);
  expect_no_holes_in_every_format(body, rays, 6.0);
}

// fp32 and fixed hits agree with fp64: the same rays hit, at the same t where Newton
// converges on the root surface (to 1e-9 of the scene), else within a leaf (the box
// estimate, e.g. at the sphere's seam and poles where the fp64 reference falls back too).
TEST(ConservativeBoxes, FormatsAgreeWithFp64OnTheSphere) {
  const auto sphere = make_sphere(Vec3(0.0), 1.0);
  const auto rays = edge_rays(sphere, 2.0, 10, 9);
  const IntersectParams ref = params_for(NumberFormat::fp64, FactorRemedy::none);
  const double leaf = 2.0 * std::ldexp(1.0, -ref.max_depth) * 4.0;  // 4 x the leaf size
  int converged = 0;
  for (const Case& c : kCases) {
    const IntersectParams p = params_for(c.format, c.remedy);
    for (const Aim& a : rays) {
      const Nearest r = nearest(sphere, a.ray, ref);
      const Nearest n = nearest(sphere, a.ray, p);
      ASSERT_TRUE(std::isfinite(r.t));
      const bool both = r.converged && n.converged;
      converged += both;
      EXPECT_NEAR(n.t, r.t, both ? 2e-9 : leaf) << to_string(c.format);
    }
  }
  EXPECT_GT(converged, static_cast<int>(rays.size()));  // most rays, in more than one format
}

// The staged algorithm (stage division at its control-point pushes) and the recursive one
// stay bit-identical in fp32 and fixed point with postponed division.
TEST(ConservativeBoxes, StagedEqualsRecursiveInEveryFormat) {
  const auto patches = teapot();
  const auto rays = edge_rays(std::vector<RationalPatch>(patches.begin(), patches.begin() + 6),
                              6.0, 2, 5);
  for (NumberFormat f : {NumberFormat::fp32, NumberFormat::fixed}) {
    IntersectParams staged = params_for(f, FactorRemedy::both);
    staged.subdivision.postpone_division = true;
    staged.path_length = 3;
    staged.leaf = LeafEstimate::box;
    IntersectParams recursive = staged;
    recursive.algorithm = Traversal::recursive;
    std::int64_t divisions = 0;
    for (const Aim& a : rays) {
      for (const RationalPatch& p : patches) {
        RayCounters cs, cr;
        const PatchHit hs = intersect_patch(p, a.ray, staged, cs);
        const PatchHit hr = intersect_patch(p, a.ray, recursive, cr);
        ASSERT_EQ(hs.hit, hr.hit);
        ASSERT_EQ(hs.t, hr.t);
        ASSERT_EQ(hs.u, hr.u);
        ASSERT_EQ(hs.v, hr.v);
        ASSERT_EQ(cs.stage_divisions, cr.stage_divisions);
        divisions += cs.stage_divisions;
      }
    }
    EXPECT_GT(divisions, 0) << to_string(f);
  }
}

// Through intersect_patch: at max_depth 19 the teapot's factors leave fp32 without a
// remedy (range events counted in RayCounters); with unit knots there are none and every
// fp64 hit is found, at the same t where Newton converges.
TEST(ConservativeBoxes, DeepFp32CountsEventsWithoutRemedyOnly) {
  const auto all = teapot();
  const std::vector<RationalPatch> body(all.begin() + 4, all.begin() + 6);
  const auto rays = edge_rays(body, 6.0, 1, 6);
  IntersectParams ref = params_for(NumberFormat::fp64, FactorRemedy::none);
  ref.max_depth = 19;
  IntersectParams none = ref, unit = ref;
  none.subdivision.arith.format = unit.subdivision.arith.format = NumberFormat::fp32;
  unit.subdivision.arith.remedy = FactorRemedy::unit_knots;
  RayCounters c_none, c_unit;
  int hits = 0;
  for (const Aim& a : rays) {
    const Nearest r = nearest(body, a.ray, ref);
    const Nearest u = nearest(body, a.ray, unit);
    ASSERT_EQ(std::isfinite(r.t), std::isfinite(u.t));
    if (r.converged && u.converged) {
      EXPECT_NEAR(u.t, r.t, 1e-9);
    }
    hits += std::isfinite(r.t);
    for (const RationalPatch& p : body) intersect_patch(p, a.ray, unit, c_unit);
  }
  // Without a remedy NaN subpatches pass every box test, so one ray suffices (and a
  // traversal costs up to every node).
  for (std::size_t i = 0; i < 1; ++i) {
    for (const RationalPatch& p : body) intersect_patch(p, rays[i].ray, none, c_none);
  }
  EXPECT_GT(hits, 10);
  EXPECT_GT(c_none.arith_underflows + c_none.arith_invalid, 0);
  EXPECT_EQ(c_unit.arith_overflows + c_unit.arith_underflows + c_unit.arith_invalid, 0);
}

}  // namespace
}  // namespace rbsim
