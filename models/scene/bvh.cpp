#include "scene/bvh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include <glm/common.hpp>

namespace rbsim {
namespace {

constexpr int kBins = 12;

// Surface area; an overflowing box (extent inf) costs inf, which no cut beats (median).
double area(const Box& b) {
  const Vec3 e = glm::max(b.extent(), Vec3(0.0));
  return 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
}

// Half the box centre, 0.5·lo + 0.5·hi: finite for every finite box (lo + hi overflows
// for a sphere at 9e307). Binning only compares these, so the factor 1/2 does not matter.
Vec3 half_centre(const Box& b) { return 0.5 * b.lo + 0.5 * b.hi; }

class Builder {
 public:
  Builder(const std::vector<Box>& boxes, int max_leaf, Bvh& out)
      : boxes_(boxes), max_leaf_(std::max(1, max_leaf)), out_(out) {
    centres_.reserve(boxes.size());
    for (const Box& b : boxes) centres_.push_back(half_centre(b));
  }

  // Iterative (an explicit stack, not recursion): SAH cuts of a skewed scene can make the
  // tree deep, and 100 000 patches must not depend on the thread's stack size. Children
  // are numbered as the recursive build numbered them (left subtree first).
  void build() {
    struct Task {
      int node, begin, end;
    };
    std::vector<Task> stack;
    stack.push_back(Task{0, 0, static_cast<int>(out_.items.size())});
    while (!stack.empty()) {
      const Task t = stack.back();
      stack.pop_back();
      Box box = box_at(t.begin);
      Box cbox{centre_at(t.begin), centre_at(t.begin)};
      for (int i = t.begin + 1; i < t.end; ++i) {
        box = box_union(box, box_at(i));
        const Vec3 c = centre_at(i);
        cbox = box_union(cbox, Box{c, c});
      }
      out_.nodes[static_cast<std::size_t>(t.node)].box = box;
      const int count = t.end - t.begin;
      if (count <= max_leaf_) {
        out_.nodes[static_cast<std::size_t>(t.node)].first = t.begin;
        out_.nodes[static_cast<std::size_t>(t.node)].count = count;
        continue;
      }
      const int mid = split(t.begin, t.end, cbox);
      const int left = static_cast<int>(out_.nodes.size());
      out_.nodes.emplace_back();
      out_.nodes.emplace_back();
      out_.nodes[static_cast<std::size_t>(t.node)].first = left;
      out_.nodes[static_cast<std::size_t>(t.node)].count = 0;
      // Right pushed first: the left subtree is finished first, as in a recursive build.
      stack.push_back(Task{left + 1, mid, t.end});
      stack.push_back(Task{left, t.begin, mid});
    }
  }

 private:
  const Box& box_at(int i) const {
    return boxes_[static_cast<std::size_t>(out_.items[static_cast<std::size_t>(i)])];
  }
  const Vec3& centre_at(int i) const {
    return centres_[static_cast<std::size_t>(out_.items[static_cast<std::size_t>(i)])];
  }

  // Partitions items[begin, end) and returns the split point (strictly inside).
  int split(int begin, int end, const Box& cbox) {
    const Vec3 extent = cbox.extent();
    int axis = 0;
    if (extent.y > extent[axis]) axis = 1;
    if (extent.z > extent[axis]) axis = 2;
    auto first = out_.items.begin() + begin;
    auto last = out_.items.begin() + end;
    const double lo = cbox.lo[axis];
    const double width = extent[axis];
    // Half centres of finite boxes are at most DBL_MAX/2 apart, so width is finite; the
    // clamp also keeps a NaN (never produced by finite boxes) out of the bin index.
    if (width > 0.0 && std::isfinite(width)) {
      auto bin_of = [&](int item) {
        const double f = kBins * ((centres_[static_cast<std::size_t>(item)][axis] - lo) / width);
        return f >= 1.0 ? std::min(kBins - 1, static_cast<int>(f)) : 0;
      };
      std::array<Box, kBins> bin_box{};
      std::array<int, kBins> bin_count{};
      for (auto it = first; it != last; ++it) {
        const auto b = static_cast<std::size_t>(bin_of(*it));
        const Box& box = boxes_[static_cast<std::size_t>(*it)];
        bin_box[b] = bin_count[b] == 0 ? box : box_union(bin_box[b], box);
        ++bin_count[b];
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
        // A stable partition keeps the scene order inside each side (determinism). Written
        // out with the builder's own buffer: std::stable_partition's temporary buffer
        // (operator new(nothrow), released by free in libstdc++ 12) is an
        // alloc-dealloc-mismatch under ASan.
        right_.clear();
        auto keep = first;
        for (auto it = first; it != last; ++it) {
          if (bin_of(*it) < best_cut) {
            *keep++ = *it;
          } else {
            right_.push_back(*it);
          }
        }
        std::copy(right_.begin(), right_.end(), keep);
        const int m = static_cast<int>(keep - out_.items.begin());
        if (m > begin && m < end) return m;
      }
    }
    // Coincident centroids or no finite cost (overflowing boxes): median by index keeps
    // the tree balanced.
    return begin + (end - begin) / 2;
  }

  const std::vector<Box>& boxes_;
  std::vector<Vec3> centres_;  // half_centre of each box, by box index
  std::vector<int> right_;     // split(): the items of the right side while partitioning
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
  Builder(boxes, max_leaf, bvh).build();
  return bvh;
}

}  // namespace rbsim
