#include "scene/query.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>

#include <glm/common.hpp>

#include "golden/evaluate.h"

namespace rbsim {

const char* to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::sphere: return "sphere";
    case ShapeKind::cylinder: return "cylinder";
    case ShapeKind::torus: return "torus";
    case ShapeKind::cone: return "cone";
    case ShapeKind::bilinear: return "bilinear";
    case ShapeKind::teapot: return "teapot";
    case ShapeKind::teacup: return "teacup";
    case ShapeKind::teaspoon: return "teaspoon";
    case ShapeKind::patch: return "patch";
    case ShapeKind::obj: return "obj";
    case ShapeKind::iges: return "iges";
    case ShapeKind::step: return "step";
  }
  return "?";
}

void Scene::add_shape(ShapeKind kind, std::vector<RationalPatch> shape_patches, int line,
                      std::string material, std::vector<Trim> shape_trims) {
  if (!shape_trims.empty() && shape_trims.size() != shape_patches.size()) {
    throw std::invalid_argument("Scene::add_shape: one trim per patch");
  }
  const bool trimmed = std::any_of(shape_trims.begin(), shape_trims.end(),
                                   [](const Trim& t) { return !t.chains.empty(); });
  if (trimmed || !patch_trim.empty()) patch_trim.resize(patches.size(), -1);
  if (!source_patch.empty()) {  // a scene split already: the new patches are new inputs
    const int next = input_patch_count();
    for (std::size_t i = 0; i < shape_patches.size(); ++i) {
      source_patch.push_back(next + static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; trimmed && i < shape_trims.size(); ++i) {
    if (shape_trims[i].chains.empty()) {
      patch_trim.push_back(-1);
    } else {
      patch_trim.push_back(static_cast<int>(trims.size()));
      trims.push_back(std::move(shape_trims[i]));
    }
  }
  if (!trimmed && !patch_trim.empty()) patch_trim.resize(patches.size() + shape_patches.size(), -1);
  ShapeInfo info;
  info.kind = kind;
  info.first_patch = static_cast<int>(patches.size());
  info.patch_count = static_cast<int>(shape_patches.size());
  info.line = line;
  info.material = std::move(material);
  for (RationalPatch& p : shape_patches) {
    const Box box = box_of(p);
    if (root_boxes.empty()) {
      bounds = box;
    } else {
      bounds.lo = glm::min(bounds.lo, box.lo);
      bounds.hi = glm::max(bounds.hi, box.hi);
    }
    root_boxes.push_back(box);
    patches.push_back(std::move(p));
  }
  shapes.push_back(info);
  bvh_ = std::make_shared<BvhCache>();  // copies made before keep the BVH of their patches
}

void Scene::replace_patches(std::vector<RationalPatch> new_patches, std::vector<Box> boxes,
                            std::vector<ShapeInfo> new_shapes,
                            std::vector<int> new_source_patch, std::vector<int> new_patch_trim) {
  patches = std::move(new_patches);
  root_boxes = std::move(boxes);
  shapes = std::move(new_shapes);
  source_patch = std::move(new_source_patch);
  patch_trim = trims.empty() ? std::vector<int>{} : std::move(new_patch_trim);
  bounds = root_boxes.empty() ? Box{} : root_boxes.front();
  for (const Box& b : root_boxes) bounds = box_union(bounds, b);
  bvh_ = std::make_shared<BvhCache>();
}

int Scene::input_patch_count() const {
  if (source_patch.empty()) return static_cast<int>(patches.size());
  return source_patch.back() + 1;  // pieces keep the input order
}

const Bvh& Scene::bvh() const {
  BvhCache& cache = *bvh_;
  std::call_once(cache.once, [&] { cache.bvh = build_bvh(root_boxes); });
  return cache.bvh;
}

QueryCounters& QueryCounters::operator+=(const QueryCounters& other) {
  bvh_nodes += other.bvh_nodes;
  bvh_box_tests += other.bvh_box_tests;
  candidates += other.candidates;
  trim_tests += other.trim_tests;
  trim_rejects += other.trim_rejects;
  requeries += other.requeries;
  return *this;
}

namespace {

// A pending BVH node or root patch, keyed by its box t_near. At equal t_near nodes come
// before patches (a node's contents start at or after its own t_near, so expanding it
// first keeps patches in (t_near, index) order) and patches by index.
struct Pending {
  double t_near;
  int is_patch;  // 0: BVH node, 1: patch
  int index;     // node or patch index
  bool operator>(const Pending& o) const {
    if (t_near != o.t_near) return t_near > o.t_near;
    if (is_patch != o.is_patch) return is_patch > o.is_patch;
    return index > o.index;
  }
};

// The smallest (t, patch index) wins: independent of the order candidates arrive in.
bool better(const PatchHit& h, int index, const SceneHit& best) {
  return h.hit && (!best.hit || h.t < best.t || (h.t == best.t && index < best.patch));
}

}  // namespace

SceneHit intersect_scene(const Scene& scene, const Ray& ray, const IntersectParams& params,
                         RayCounters& counters, const PatchIntersector& intersect,
                         const QueryOptions& options, QueryCounters* query) {
  QueryCounters local;
  QueryCounters& hc = query != nullptr ? *query : local;
  // Both stop at the first patch hit (its traversal stopped at its first leaf).
  const bool any = params.hit == HitPolicy::any || params.hit == HitPolicy::occlusion;
  SceneHit best;
  PatchHit best_patch;
  auto send = [&](int index) {
    ++hc.candidates;
    // intersect_patch counts patches_tested itself.
    PatchHit h = intersect(index, ray, counters);
    if (const Trim* trim = scene.trim_for(index)) {
      // The chip answers for the untrimmed patch: a hit outside the trim is dropped and
      // the pair sent again past it (the same callback: chip work, as a new candidate).
      Ray again = ray;
      for (int n = 0; h.hit; ++n) {
        ++hc.trim_tests;
        if (trim->contains(h.u, h.v)) break;
        ++hc.trim_rejects;
        // Past the leaf box the hit came from (its cell cannot answer again) and past t.
        const RayBoxHit leaf = RayBoxTester(again).test(h.leaf_box);
        const double past = std::nextafter(h.t, std::numeric_limits<double>::infinity());
        again.t_min = std::max(past, leaf.hit ? leaf.t_far : past);
        if (n == kMaxRequeries || !(again.t_min < again.t_max)) {
          h.hit = false;
          break;
        }
        ++hc.requeries;
        ++hc.candidates;
        h = intersect(index, again, counters);
      }
    }
    if (better(h, index, best)) {
      best.hit = true;
      best.t = h.t;
      best.patch = index;
      best_patch = h;
    }
  };

  const Bvh* bvh = options.host_bvh ? &scene.bvh() : nullptr;
  if (bvh == nullptr || bvh->box_count != scene.root_boxes.size() || bvh->empty()) {
    // Every patch in scene order (also the path for a Scene whose BVH is stale or absent).
    for (std::size_t i = 0; i < scene.patches.size(); ++i) {
      send(static_cast<int>(i));
      if (best.hit && any) break;
    }
  } else {
    const RayBoxTester tester(ray);
    // Local, not thread_local: SystemC threads are coroutines on one OS thread, and a
    // chip callback may yield to another ray's query in the middle of this loop.
    std::vector<Pending> heap;
    heap.reserve(64);
    const auto push = [&](double t_near, int is_patch, int index) {
      heap.push_back(Pending{t_near, is_patch, index});
      std::push_heap(heap.begin(), heap.end(), std::greater<>());
    };
    ++hc.bvh_box_tests;
    const RayBoxHit root = tester.test(bvh->nodes[0].box);
    if (root.hit) push(root.t_near, 0, 0);
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      const Pending next = heap.back();
      heap.pop_back();
      // Every later entry starts at or after next.t_near, so none can hold a nearer hit.
      if (best.hit && best.t < next.t_near) break;
      if (next.is_patch == 1) {
        send(next.index);
        if (best.hit && any) break;
        continue;
      }
      ++hc.bvh_nodes;
      const BvhNode& node = bvh->nodes[static_cast<std::size_t>(next.index)];
      if (node.count == 0) {
        for (int child = node.first; child <= node.first + 1; ++child) {
          ++hc.bvh_box_tests;
          const RayBoxHit b = tester.test(bvh->nodes[static_cast<std::size_t>(child)].box);
          if (b.hit) push(b.t_near, 0, child);
        }
        continue;
      }
      for (int k = node.first; k < node.first + node.count; ++k) {
        const int patch = bvh->items[static_cast<std::size_t>(k)];
        ++hc.bvh_box_tests;
        // The same kernel on the same box as the chip's root test: culling here rejects
        // exactly the pairs the chip would.
        const RayBoxHit b = tester.test(scene.root_boxes[static_cast<std::size_t>(patch)]);
        if (b.hit) push(b.t_near, 1, patch);
      }
    }
  }
  if (best.hit) {
    best.u = best_patch.u;
    best.v = best_patch.v;
    best.point = ray.at(best.t);
    // occlusion: the caller asks only hit or miss (intersect.h); the normal stays zero.
    if (params.hit != HitPolicy::occlusion) {
      best.normal =
          evaluate(scene.patches[static_cast<std::size_t>(best.patch)], best.u, best.v).normal;
    }
  }
  return best;
}

SceneHit intersect_scene(const Scene& scene, const Ray& ray, const IntersectParams& params,
                         RayCounters& counters, Units* units) {
  return intersect_scene(scene, ray, params, counters,
                         [&](int patch, const Ray& r, RayCounters& c) {
                           return intersect_patch(scene.patches[static_cast<std::size_t>(patch)],
                                                  r, params, c, units);
                         });
}

}  // namespace rbsim
