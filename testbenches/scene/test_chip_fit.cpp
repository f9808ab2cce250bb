// The host's split of patches to the chip's registers (chip_fit.h): pieces fit, they are
// the same surface (points and hits), orders above the limit are refused, and a scene's
// shapes, trims and input-patch names follow the pieces.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "scene/chip_fit.h"
#include "golden/evaluate.h"
#include "scene/input_error.h"
#include "golden/intersect.h"
#include "golden/shapes.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

// A bicubic B-spline of 11 x 8 points with a double interior knot along v.
RationalPatch wavy() {
  std::vector<double> ku{0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 8, 8, 8};
  std::vector<double> kv{0, 0, 0, 0, 1, 2, 2, 3, 4, 4, 4, 4};
  std::vector<std::vector<glm::dvec4>> net;
  for (int i = 0; i < 11; ++i) {
    net.emplace_back();
    for (int j = 0; j < 8; ++j) {
      net.back().emplace_back(i, j, std::sin(0.9 * i) * std::cos(0.7 * j), 1.0 + 0.3 * ((i + j) % 3));
    }
  }
  return make_patch(4, 4, ku, kv, net);
}

TEST(ChipFit, PiecesFitTheLimitsAndTileTheDomain) {
  const ChipLimits limits{5, 5};
  const RationalPatch p = wavy();
  const std::vector<RationalPatch> pieces = split_to_fit(p, limits);
  ASSERT_GT(pieces.size(), 1u);
  double area = 0.0;
  for (const RationalPatch& q : pieces) {
    EXPECT_LE(q.count_u, 5);
    EXPECT_LE(q.count_v, 5);
    EXPECT_EQ(q.order_u, 4);
    EXPECT_EQ(q.order_v, 4);
    area += (q.u_max() - q.u_min()) * (q.v_max() - q.v_min());
  }
  EXPECT_DOUBLE_EQ(area, 8.0 * 4.0);
  // A patch within the limits is itself.
  const RationalPatch b = make_bilinear(Vec3(0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0))[0];
  ASSERT_EQ(split_to_fit(b, limits).size(), 1u);
  EXPECT_EQ(split_to_fit(b, limits)[0].points.size(), b.points.size());
}

TEST(ChipFit, PiecesAreTheSameSurface) {
  const ChipLimits limits{5, 5};
  for (const RationalPatch& p : {wavy(), make_torus(Vec3(0), Vec3(0, 0, 1), 2.0, 0.6)[0],
                                 make_sphere(Vec3(1, 2, 3), 1.5)[0]}) {
    const std::vector<RationalPatch> pieces = split_to_fit(p, limits);
    ASSERT_GT(pieces.size(), 1u);
    std::mt19937 rng(7);
    for (const RationalPatch& q : pieces) {
      std::uniform_real_distribution<double> du(q.u_min(), q.u_max()), dv(q.v_min(), q.v_max());
      for (int k = 0; k < 50; ++k) {
        const double u = du(rng), v = dv(rng);
        const Vec3 a = evaluate_point(p, u, v);
        const Vec3 b = evaluate_point(q, u, v);
        EXPECT_LT(glm::length(a - b), 1e-12 * (1.0 + glm::length(a))) << u << " " << v;
      }
    }
  }
}

// Split pieces give the same hits as the unsplit patch: the nearest over the pieces equals
// the patch's own hit (t to the Newton tolerance) on rays aimed at random surface points.
TEST(ChipFit, SplitPiecesGiveTheSameHitsAsTheUnsplitPatch) {
  const RationalPatch torus = make_torus(Vec3(0), Vec3(0, 0, 1), 2.0, 0.6)[0];
  const std::vector<RationalPatch> pieces = split_to_fit(torus, ChipLimits{5, 5});
  IntersectParams params;
  params.max_depth = 14;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int hits = 0, misses = 0;
  for (int k = 0; k < 300; ++k) {
    Ray ray;
    ray.origin = Vec3(6.0 * (uni(rng) - 0.5), 6.0 * (uni(rng) - 0.5), 5.0);
    const Vec3 target(3.0 * (uni(rng) - 0.5), 3.0 * (uni(rng) - 0.5), 0.0);
    ray.direction = glm::normalize(target - ray.origin);
    RayCounters c;
    const PatchHit whole = intersect_patch(torus, ray, params, c);
    PatchHit best;
    for (const RationalPatch& q : pieces) {
      const PatchHit h = intersect_patch(q, ray, params, c);
      if (h.hit && (!best.hit || h.t < best.t)) best = h;
    }
    ASSERT_EQ(whole.hit, best.hit) << k;
    if (!whole.hit) {
      ++misses;
      continue;
    }
    ++hits;
    EXPECT_NEAR(whole.t, best.t, 1e-7 * whole.t) << k;
    EXPECT_LT(glm::length(evaluate_point(torus, whole.u, whole.v) -
                          evaluate_point(torus, best.u, best.v)), 1e-6) << k;
  }
  EXPECT_GT(hits, 50);
  EXPECT_GT(misses, 20);
}

TEST(ChipFit, OrderAboveTheLimitIsAnErrorNamingTheShape) {
  Scene scene;
  scene.add_shape(ShapeKind::sphere, make_sphere(Vec3(0), 1.0), 3);
  scene.add_shape(ShapeKind::patch, {wavy()}, 7);
  try {
    fit_scene_to_chip(scene, ChipLimits{3, 5}, "s.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "s.yaml:7");
    EXPECT_NE(e.problem().find("order 4x4 is above arch.max_order 3"), std::string::npos) << e.what();
  }
}

TEST(ChipFit, SceneShapesTrimsAndSourcesFollowThePieces) {
  Scene scene;
  scene.add_shape(ShapeKind::bilinear, make_bilinear(Vec3(0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)));
  Trim t;
  t.add_loop({{0.5, 0.5}, {7.5, 0.5}, {7.5, 3.5}, {0.5, 3.5}});
  t.finish();
  scene.add_shape(ShapeKind::patch, {wavy()}, 0, "", {t});
  scene.add_shape(ShapeKind::sphere, make_sphere(Vec3(0, 0, 9), 1.0));
  const FitReport r = fit_scene_to_chip(scene, ChipLimits{5, 5}, "s.yaml");
  EXPECT_EQ(r.patches_in, 3);
  EXPECT_EQ(r.patches_out, static_cast<int>(scene.patches.size()));
  EXPECT_GT(r.patches_out, 4);
  EXPECT_EQ(r.fit_as_is, 1);  // the bilinear patch; wavy is 11x8, the sphere 9x5
  EXPECT_EQ(r.orders.at({4, 4}), 1);
  EXPECT_EQ(r.nets.at({11, 8}), 1);
  ASSERT_EQ(scene.shapes.size(), 3u);
  EXPECT_EQ(scene.shapes[0].patch_count, 1);
  EXPECT_EQ(scene.input_patch_count(), 3);
  for (int s = 0; s < 3; ++s) {
    const ShapeInfo& info = scene.shapes[static_cast<std::size_t>(s)];
    for (int k = 0; k < info.patch_count; ++k) {
      const int piece = info.first_patch + k;
      EXPECT_EQ(scene.source_of(piece), s);
      EXPECT_EQ(scene.trim_of(piece), s == 1 ? 0 : -1);
    }
  }
  EXPECT_EQ(scene.root_boxes.size(), scene.patches.size());
  EXPECT_EQ(scene.bvh().box_count, scene.patches.size());
}

}  // namespace
}  // namespace rbsim
