#include "scene/bvh.h"

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>

#include <glm/common.hpp>

namespace rbsim {
namespace {

constexpr int kBins = 12;

double area(const Box& b) {
  const Vec3 e = glm::max(b.extent(), Vec3(0.0));
  return 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
}

class Builder {
 public:
  Builder(const std::vector<Box>& boxes, int max_leaf, Bvh& out)
      : boxes_(boxes), max_leaf_(std::max(1, max_leaf)), out_(out) {}

  void build(int node, int begin, int end) {
    BvhNode& n = out_.nodes[static_cast<std::size_t>(node)];
    n.box = box_at(begin);
    Box centroids{centroid(begin), centroid(begin)};
    for (int i = begin + 1; i < end; ++i) {
      n.box = box_union(n.box, box_at(i));
      centroids = box_union(centroids, Box{centroid(i), centroid(i)});
    }
    const int count = end - begin;
    if (count <= max_leaf_) {
      make_leaf(node, begin, count);
      return;
    }
    const int mid = split(begin, end, centroids);
    const int left = static_cast<int>(out_.nodes.size());
    out_.nodes.emplace_back();
    out_.nodes.emplace_back();
    out_.nodes[static_cast<std::size_t>(node)].first = left;
    out_.nodes[static_cast<std::size_t>(node)].count = 0;
    build(left, begin, mid);
    build(left + 1, mid, end);
  }

 private:
  const Box& box_at(int i) const {
    return boxes_[static_cast<std::size_t>(out_.items[static_cast<std::size_t>(i)])];
  }
  Vec3 centroid(int i) const { return 0.5 * (box_at(i).lo + box_at(i).hi); }

  void make_leaf(int node, int begin, int count) {
    BvhNode& n = out_.nodes[static_cast<std::size_t>(node)];
    n.first = begin;
    n.count = count;
  }

  // Partitions items[begin, end) and returns the split point (strictly inside).
  int split(int begin, int end, const Box& centroids) {
    const Vec3 extent = centroids.extent();
    int axis = 0;
    if (extent.y > extent[axis]) axis = 1;
    if (extent.z > extent[axis]) axis = 2;
    auto first = out_.items.begin() + begin;
    auto last = out_.items.begin() + end;
    const double lo = centroids.lo[axis];
    const double width = extent[axis];
    if (width > 0.0) {
      auto bin_of = [&](int item) {
        const Box& b = boxes_[static_cast<std::size_t>(item)];
        const double c = 0.5 * (b.lo[axis] + b.hi[axis]);
        return std::min(kBins - 1, static_cast<int>(kBins * ((c - lo) / width)));
      };
      std::array<Box, kBins> bin_box{};
      std::array<int, kBins> bin_count{};
      for (auto it = first; it != last; ++it) {
        const int b = bin_of(*it);
        const Box& box = boxes_[static_cast<std::size_t>(*it)];
        bin_box[static_cast<std::size_t>(b)] =
            bin_count[static_cast<std::size_t>(b)] == 0 ? box
                                                        : box_union(bin_box[static_cast<std::size_t>(b)], box);
        ++bin_count[static_cast<std::size_t>(b)];
      }
      // SAH cost of cutting after bin c: A_left·N_left + A_right·N_right.
      std::array<double, kBins> left_cost{};
      Box acc{};
      int n = 0;
      for (int c = 0; c < kBins - 1; ++c) {
        const auto cu = static_cast<std::size_t>(c);
        if (bin_count[cu] > 0) acc = n == 0 ? bin_box[cu] : box_union(acc, bin_box[cu]);
        n += bin_count[cu];
        left_cost[cu] = n == 0 ? 0.0 : area(acc) * n;
      }
      double best = std::numeric_limits<double>::infinity();
      int best_cut = -1;
      acc = Box{};
      n = 0;
      for (int c = kBins - 1; c > 0; --c) {
        const auto cu = static_cast<std::size_t>(c);
        if (bin_count[cu] > 0) acc = n == 0 ? bin_box[cu] : box_union(acc, bin_box[cu]);
        n += bin_count[cu];
        const int left_n = (end - begin) - n;
        if (n == 0 || left_n == 0) continue;
        const double cost = left_cost[cu - 1] + area(acc) * n;
        if (cost < best) {
          best = cost;
          best_cut = c;
        }
      }
      if (best_cut > 0) {
        // stable_partition keeps the scene order inside each side (determinism).
        const auto mid = std::stable_partition(first, last,
                                               [&](int item) { return bin_of(item) < best_cut; });
        const int m = static_cast<int>(mid - out_.items.begin());
        if (m > begin && m < end) return m;
      }
    }
    // Coincident centroids: median by index keeps the tree balanced.
    return begin + (end - begin) / 2;
  }

  const std::vector<Box>& boxes_;
  int max_leaf_;
  Bvh& out_;
};

}  // namespace

Box box_union(const Box& a, const Box& b) { return Box{glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)}; }

Bvh build_bvh(const std::vector<Box>& boxes, int max_leaf) {
  Bvh bvh;
  bvh.box_count = boxes.size();
  if (boxes.empty()) return bvh;
  bvh.items.resize(boxes.size());
  std::iota(bvh.items.begin(), bvh.items.end(), 0);
  bvh.nodes.reserve(2 * boxes.size());
  bvh.nodes.emplace_back();
  Builder(boxes, max_leaf, bvh).build(0, 0, static_cast<int>(boxes.size()));
  return bvh;
}

}  // namespace rbsim
