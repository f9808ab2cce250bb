// Host-side BVH over the root patch boxes: the host software in front of
// the processor sends only candidate (ray, patch) pairs, nearest root box first, and stops
// once the best hit is nearer than the next box. Flattened binned-SAH tree; the leaves hold
// patch indices, and each patch's own root box (Scene::root_boxes, the same box_of the chip
// tests first) is tested at the leaf, so the host culls exactly what the chip would reject.
#pragma once

#include <cstdint>
#include <vector>

#include "golden/box.h"

namespace rbsim {

struct BvhNode {
  Box box;        // union of the boxes below (exact min/max: no rounding)
  int first = 0;  // leaf: first index into Bvh::items; interior: index of the left child
  int count = 0;  // leaf: number of items (> 0); interior: 0 (right child = first + 1)
};

struct Bvh {
  std::vector<BvhNode> nodes;  // nodes[0] is the root when not empty
  std::vector<int> items;      // patch indices, grouped by leaf
  std::size_t box_count = 0;   // boxes it was built over (staleness check)

  bool empty() const { return nodes.empty(); }
};

// Builds over boxes[0..n): binned SAH (12 bins on the centroid axis of largest extent),
// leaves of at most `max_leaf` boxes, median split when SAH finds no useful cut (equal
// centroids). Deterministic: depends only on the boxes and their order.
Bvh build_bvh(const std::vector<Box>& boxes, int max_leaf = 2);

// Union of two boxes (component min/max).
Box box_union(const Box& a, const Box& b);

}  // namespace rbsim
