// Pinhole camera rays and the host BVH: identical scene hits with the BVH on and off (and
// equal to sorting every root box), over the teapot and exact quadrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include <glm/geometric.hpp>

#include "scene/bvh.h"
#include "render/camera.h"
#include "scene/query.h"
#include "golden/shapes.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

TEST(Camera, CentreRayHitsLookAtAndEdgesSpanTheFieldOfView) {
  CameraSettings s;
  s.position = Vec3(1.0, -8.0, 2.0);
  s.look_at = Vec3(0.5, 0.0, 1.0);
  s.up = Vec3(0.0, 0.0, 1.0);
  s.fov_degrees = 60.0;
  s.width = 5;  // odd: pixel (2, 1) is the centre
  s.height = 3;
  const Camera cam(s);
  const Ray centre = cam.primary(2, 1);
  EXPECT_EQ(centre.origin, s.position);
  EXPECT_NEAR(glm::length(centre.direction), 1.0, 1e-15);
  const Vec3 to_target = glm::normalize(s.look_at - s.position);
  EXPECT_NEAR(glm::dot(centre.direction, to_target), 1.0, 1e-15);
  // Row 0 is the top: its ray tilts toward +up by atan(tan(30°)·(1 - 1/3)).
  const Ray top = cam.primary(2, 0);
  EXPECT_GT(glm::dot(top.direction, cam.up()), 0.0);
  const double expected = std::atan(std::tan(30.0 * M_PI / 180.0) * (2.0 / 3.0));
  EXPECT_NEAR(std::acos(glm::dot(top.direction, to_target)), expected, 1e-12);
  // Column 4 is to the right, with the same horizontal scale (square pixels).
  const Ray right = cam.primary(4, 1);
  EXPECT_GT(glm::dot(right.direction, cam.right()), 0.0);
  const double tan_h = glm::dot(right.direction, cam.right()) / glm::dot(right.direction, to_target);
  // sx = (2·4.5/5 - 1)·tan(30°)·(5/3) = tan(30°)·4/3.
  EXPECT_NEAR(tan_h, std::tan(30.0 * M_PI / 180.0) * (4.0 / 3.0), 1e-12);
  EXPECT_NEAR(glm::dot(cam.right(), cam.up()), 0.0, 1e-15);
  EXPECT_NEAR(glm::dot(cam.forward(), cam.up()), 0.0, 1e-15);
}

TEST(Camera, RejectsDegenerateFrames) {
  CameraSettings s;
  s.look_at = s.position;
  EXPECT_THROW(Camera{s}, std::invalid_argument);
  s.look_at = s.position + Vec3(0.0, 0.0, 5.0);
  s.up = Vec3(0.0, 0.0, 2.0);  // parallel to the view
  EXPECT_THROW(Camera{s}, std::invalid_argument);
}

Scene test_scene() {
  Scene scene;
  scene.add_shape(ShapeKind::teapot, teapot());
  scene.add_shape(ShapeKind::sphere, make_sphere(Vec3(5.0, 1.5, 1.3), 1.3));
  scene.add_shape(ShapeKind::torus,
                  make_torus(Vec3(-5.0, 1.5, 0.5), Vec3(0.0, 0.0, 1.0), 1.3, 0.5));
  scene.add_shape(ShapeKind::cylinder,
                  make_cylinder(Vec3(0.0, 5.0, 0.0), Vec3(0.0, 0.0, 1.0), 0.8, 2.0));
  scene.add_shape(ShapeKind::bilinear,
                  make_bilinear(Vec3(-10, -8, 0), Vec3(10, -8, 0), Vec3(-10, 10, 0), Vec3(10, 10, 0)));
  return scene;
}

TEST(HostBvh, EveryPatchInExactlyOneLeafAndBoxesNest) {
  const Scene scene = test_scene();
  const Bvh& bvh = scene.bvh();
  ASSERT_FALSE(bvh.empty());
  EXPECT_EQ(bvh.box_count, scene.patches.size());
  std::multiset<int> seen;
  auto contains = [](const Box& outer, const Box& inner) {
    return outer.lo.x <= inner.lo.x && outer.lo.y <= inner.lo.y && outer.lo.z <= inner.lo.z &&
           outer.hi.x >= inner.hi.x && outer.hi.y >= inner.hi.y && outer.hi.z >= inner.hi.z;
  };
  for (const BvhNode& n : bvh.nodes) {
    if (n.count > 0) {
      EXPECT_LE(n.count, 2);
      for (int k = n.first; k < n.first + n.count; ++k) {
        const int p = bvh.items[static_cast<std::size_t>(k)];
        seen.insert(p);
        EXPECT_TRUE(contains(n.box, scene.root_boxes[static_cast<std::size_t>(p)]));
      }
    } else {
      EXPECT_TRUE(contains(n.box, bvh.nodes[static_cast<std::size_t>(n.first)].box));
      EXPECT_TRUE(contains(n.box, bvh.nodes[static_cast<std::size_t>(n.first + 1)].box));
    }
  }
  ASSERT_EQ(seen.size(), scene.patches.size());
  for (int i = 0; i < static_cast<int>(scene.patches.size()); ++i) EXPECT_EQ(seen.count(i), 1u);
}

// The old host loop: every root box sorted by (t_near, index), early exit.
SceneHit sorted_boxes_query(const Scene& scene, const Ray& ray, const IntersectParams& params) {
  const RayBoxTester tester(ray);
  std::vector<std::pair<double, int>> order;
  for (std::size_t i = 0; i < scene.root_boxes.size(); ++i) {
    const RayBoxHit b = tester.test(scene.root_boxes[i]);
    if (b.hit) order.emplace_back(b.t_near, static_cast<int>(i));
  }
  std::sort(order.begin(), order.end());
  SceneHit best;
  for (const auto& [t_near, index] : order) {
    if (best.hit && best.t < t_near) break;
    RayCounters c;
    const PatchHit h = intersect_patch(scene.patches[static_cast<std::size_t>(index)], ray, params, c);
    if (h.hit && (!best.hit || h.t < best.t || (h.t == best.t && index < best.patch))) {
      best.hit = true;
      best.t = h.t;
      best.u = h.u;
      best.v = h.v;
      best.patch = index;
    }
  }
  return best;
}

std::vector<Ray> probe_rays(const Scene& scene, int n) {
  // Deterministic rays from a ring of eyes around the scene toward points spread over its
  // box: many hit, many graze, some miss.
  std::vector<Ray> rays;
  const Vec3 lo = scene.bounds.lo, hi = scene.bounds.hi;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    const Vec3 eye(14.0 * std::cos(a), 14.0 * std::sin(a), 2.0 + 6.0 * ((i * 7) % 11) / 10.0);
    const double fx = ((i * 37) % 101) / 100.0, fy = ((i * 53) % 103) / 102.0,
                 fz = ((i * 29) % 97) / 96.0;
    const Vec3 target = lo + Vec3(fx, fy, fz * 0.5) * (hi - lo);
    Ray r;
    r.origin = eye;
    r.direction = target - eye;
    rays.push_back(r);
  }
  return rays;
}

TEST(HostBvh, SameHitsAsSendingEveryPatchAndAsSortingAllBoxes) {
  const Scene scene = test_scene();
  IntersectParams params;
  params.max_depth = 10;
  int hits = 0;
  QueryCounters with_bvh, without;
  QueryOptions off;
  off.host_bvh = false;
  const PatchIntersector golden = [&](int p, const Ray& r, RayCounters& c) {
    return intersect_patch(scene.patches[static_cast<std::size_t>(p)], r, params, c);
  };
  for (const Ray& ray : probe_rays(scene, 300)) {
    RayCounters c1, c2;
    const SceneHit a = intersect_scene(scene, ray, params, c1, golden, QueryOptions{}, &with_bvh);
    const SceneHit b = intersect_scene(scene, ray, params, c2, golden, off, &without);
    const SceneHit s = sorted_boxes_query(scene, ray, params);
    ASSERT_EQ(a.hit, b.hit);
    ASSERT_EQ(a.hit, s.hit);
    if (!a.hit) continue;
    ++hits;
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.u, b.u);
    EXPECT_EQ(a.v, b.v);
    EXPECT_EQ(a.patch, b.patch);
    EXPECT_EQ(a.normal, b.normal);
    EXPECT_EQ(a.t, s.t);
    EXPECT_EQ(a.patch, s.patch);
    // The default overload (golden, BVH on) is the same query.
    RayCounters c3;
    const SceneHit d = intersect_scene(scene, ray, params, c3);
    EXPECT_EQ(d.t, a.t);
    EXPECT_EQ(d.patch, a.patch);
    EXPECT_EQ(c3.nodes, c1.nodes);
  }
  EXPECT_GT(hits, 100);
  // Off sends every patch of every ray; the BVH sends a small fraction.
  EXPECT_EQ(without.candidates, 300 * static_cast<std::int64_t>(scene.patches.size()));
  EXPECT_EQ(without.bvh_nodes, 0);
  EXPECT_GT(with_bvh.bvh_nodes, 0);
  EXPECT_LT(with_bvh.candidates * 4, without.candidates);
}

TEST(HostBvh, AnyHitAgreesOnWhetherSomethingIsHit) {
  const Scene scene = test_scene();
  IntersectParams params;
  params.max_depth = 8;
  params.hit = HitPolicy::any;
  QueryOptions off;
  off.host_bvh = false;
  const PatchIntersector golden = [&](int p, const Ray& r, RayCounters& c) {
    return intersect_patch(scene.patches[static_cast<std::size_t>(p)], r, params, c);
  };
  for (const Ray& ray : probe_rays(scene, 120)) {
    RayCounters c1, c2;
    EXPECT_EQ(intersect_scene(scene, ray, params, c1, golden).hit,
              intersect_scene(scene, ray, params, c2, golden, off).hit);
  }
}

// Every item in exactly one leaf, every child box inside its parent's.
void expect_well_formed(const Bvh& bvh, const std::vector<Box>& boxes) {
  ASSERT_EQ(bvh.box_count, boxes.size());
  std::vector<int> seen(boxes.size(), 0);
  auto contains = [](const Box& outer, const Box& inner) {
    return outer.lo.x <= inner.lo.x && outer.lo.y <= inner.lo.y && outer.lo.z <= inner.lo.z &&
           outer.hi.x >= inner.hi.x && outer.hi.y >= inner.hi.y && outer.hi.z >= inner.hi.z;
  };
  for (const BvhNode& n : bvh.nodes) {
    if (n.count > 0) {
      for (int k = n.first; k < n.first + n.count; ++k) {
        const auto p = static_cast<std::size_t>(bvh.items[static_cast<std::size_t>(k)]);
        ++seen[p];
        EXPECT_TRUE(contains(n.box, boxes[p]));
      }
    } else {
      ASSERT_LT(static_cast<std::size_t>(n.first + 1), bvh.nodes.size());
      EXPECT_TRUE(contains(n.box, bvh.nodes[static_cast<std::size_t>(n.first)].box));
      EXPECT_TRUE(contains(n.box, bvh.nodes[static_cast<std::size_t>(n.first + 1)].box));
    }
  }
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], 1) << "box " << i;
}

// Centres of boxes near DBL_MAX overflow lo + hi to inf; a box from -1.7e308 to 1.7e308
// has an infinite extent and area. Neither may break the binning (the old builder indexed
// a bin with a NaN cast and crashed).
TEST(HostBvh, HugeAndOverflowingBoxesBuildAWellFormedTree) {
  std::vector<Box> boxes;
  for (int i = 0; i < 40; ++i) {
    const double x = 8.9e307 + i * 1e305;
    boxes.push_back(Box{Vec3(x, -1.0, 0.0), Vec3(x + 1e305, 1.0, 1.0)});
  }
  boxes.push_back(Box{Vec3(-1.7e308), Vec3(1.7e308)});
  for (int i = 0; i < 40; ++i) boxes.push_back(Box{Vec3(i, 0.0, 0.0), Vec3(i + 1.0, 1.0, 1.0)});
  boxes.push_back(Box{Vec3(-1.7e308, 0.0, 0.0), Vec3(-1.6e308, 1.0, 1.0)});
  const Bvh bvh = build_bvh(boxes);
  expect_well_formed(bvh, boxes);
  EXPECT_EQ(bvh.nodes.size() % 2, 1u);  // a full binary tree

  // A scene with a sphere at 9e307 builds and traces: the ray hits the unit sphere.
  Scene scene;
  scene.add_shape(ShapeKind::sphere, make_sphere(Vec3(9e307, 0.0, 0.0), 1.0));
  scene.add_shape(ShapeKind::sphere, make_sphere(Vec3(0.0, 0.0, 0.0), 1.0));
  expect_well_formed(scene.bvh(), scene.root_boxes);
  Ray ray;
  ray.origin = Vec3(0.0, -5.0, 0.0);
  ray.direction = Vec3(0.0, 1.0, 0.0);
  IntersectParams params;
  RayCounters c;
  const SceneHit h = intersect_scene(scene, ray, params, c);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, 4.0, 1e-3);
}

// The BVH follows the patches it was asked for: built after the last add_shape (once per
// scene, not per shape), and a copy that grows gets its own.
TEST(HostBvh, BuiltForTheScenesCurrentPatchesAndNotSharedWithAGrownCopy) {
  Scene a;
  a.add_shape(ShapeKind::sphere, make_sphere(Vec3(0.0), 1.0));
  EXPECT_EQ(a.bvh().box_count, a.patches.size());
  Scene b = a;
  b.add_shape(ShapeKind::torus, make_torus(Vec3(4.0, 0.0, 0.0), Vec3(0.0, 0.0, 1.0), 1.0, 0.3));
  EXPECT_EQ(a.bvh().box_count, a.patches.size());
  EXPECT_EQ(b.bvh().box_count, b.patches.size());
  EXPECT_GT(b.patches.size(), a.patches.size());
  expect_well_formed(b.bvh(), b.root_boxes);
}

}  // namespace
}  // namespace rbsim
