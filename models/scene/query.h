// A scene (root patches of every shape, in scene order) and the host-side query that
// intersects one ray with all of them. The host is software in front of the processor:
// it feeds candidate root patches to the chip one by one (intersect_patch, or a callback
// that runs the pair through a simulated chip) and keeps the best hit.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "golden/box.h"
#include "scene/bvh.h"
#include "golden/intersect.h"
#include "golden/patch.h"
#include "golden/ray.h"

namespace rbsim {

// obj and iges: patches read from a CAD file (obj_reader.h, iges_reader.h).
enum class ShapeKind {
  sphere, cylinder, torus, cone, bilinear, teapot, teacup, teaspoon, patch, obj, iges
};
const char* to_string(ShapeKind kind);

struct ShapeInfo {
  ShapeKind kind = ShapeKind::patch;
  int first_patch = 0;  // index into Scene::patches
  int patch_count = 0;
  int line = 0;         // 1-based line of the shape in its scene file; 0 if built in code
  std::string material; // the shape's `material:` name; empty: the run's default material
};

struct Scene {
  std::vector<RationalPatch> patches;
  std::vector<Box> root_boxes;  // box_of(patches[i]), for the host-side sort
  std::vector<ShapeInfo> shapes;
  Box bounds;                   // union of root boxes (empty scene: zero box)

  // Appends one shape's patches (validated already by the builders) and updates bounds.
  // The BVH is not rebuilt here: a scene of many shapes builds it once (O(n log n)).
  void add_shape(ShapeKind kind, std::vector<RationalPatch> shape_patches, int line = 0,
                 std::string material = {});
  Vec3 size() const { return bounds.extent(); }

  // Host BVH over root_boxes, built on first use after the last add_shape (once, also
  // when several threads ask at the same time); copies of a scene share it.
  const Bvh& bvh() const;

 private:
  struct BvhCache {
    std::once_flag once;
    Bvh bvh;
  };
  mutable std::shared_ptr<BvhCache> bvh_ = std::make_shared<BvhCache>();
};

struct SceneHit {
  bool hit = false;
  double t = -1.0;
  double u = 0.0, v = 0.0;  // parameters of the hit root patch
  int patch = -1;           // index into Scene::patches
  Vec3 point{0.0};          // ray.at(t)
  Vec3 normal{0.0};         // unit surface normal of the patch at (u, v), not flipped
};

// Host-side switches (settings group `skip`).
struct QueryOptions {
  // true: the host BVH culls and orders candidates; false: every patch is sent in scene
  // order (the chip's root box test rejects the misses). Both give the same nearest hit.
  bool host_bvh = true;
  // Renderer (not the query): shadow rays use HitPolicy::occlusion (`any`, stopping at
  // their first hit, without its normal); false: nearest. Same image (a shadow ray only
  // asks whether anything blocks it).
  bool any_hit = true;
  // The chip's AT pipeline is timed from its schedule, so waiting or idle units cost no
  // simulation events (models/tlm/subdivision_unit.h); false: one process per unit.
  bool idle_units = true;
};

// Host software work, counted apart from the chip's RayCounters.
struct HostCounters {
  std::int64_t bvh_nodes = 0;      // BVH nodes visited (popped from the host's queue)
  std::int64_t bvh_box_tests = 0;  // host ray-box tests (BVH nodes and root boxes)
  std::int64_t candidates = 0;     // (ray, patch) pairs sent to the chip

  HostCounters& operator+=(const HostCounters& other);
};

// One (ray, root patch) pair on the chip: the golden intersect_patch, or a simulated chip.
using PatchIntersector = std::function<PatchHit(int patch, const Ray& ray, RayCounters& counters)>;

// Intersects `ray` with the scene. Candidates are sent in order of their root box t_near
// (ties: lower index first; BVH nodes are expanded before patches at equal t_near, so the
// order equals sorting all root boxes) and the loop stops once the best hit is nearer than
// the next box; patches whose root box the ray misses are not sent (the chip's own root
// box test would reject them with the same kernel). `first` and `nearest` keep the
// per-patch hit with the smallest (t, patch index), so the result does not depend on the
// order candidates are sent in; `any` and `occlusion` stop at the first patch hit (an
// occlusion hit gets no normal). Chip counters are summed over the patches sent; host work
// goes to `host` when given.
SceneHit intersect_scene(const Scene& scene, const Ray& ray, const IntersectParams& params,
                         RayCounters& counters, const PatchIntersector& intersect,
                         const QueryOptions& options = {}, HostCounters* host = nullptr);

// The golden chip: intersect_patch with `units` (null: golden kernels), default options.
SceneHit intersect_scene(const Scene& scene, const Ray& ray, const IntersectParams& params,
                         RayCounters& counters, Units* units = nullptr);

}  // namespace rbsim
