// The golden search's per-node decisions for a traversal that orders the pending subpatches
// itself: issue 22's pool of subdivision PEs (tlm/subdivision/subdivision_pool.h), the
// paper's §6 "structure that pays attention to the fact that usually not all subpatches are
// hit". The leaf decisions, the nearest-hit bound and the kernels are the golden ones; only
// the order in which the hit subpatches are subdivided is the caller's, so `nearest`
// answers the golden traversal's hit bit for bit (its decisions replayed in DfsKey order),
// while `first`/`any` answer whichever leaf comes first.
#pragma once

#include <cstdint>
#include <functional>

#include "golden/intersect.h"

namespace rbsim {

// A node's place in the golden depth-first order: at each depth 1..64 its rank among its
// hit siblings in sort_hit_quadrants' order, 2 bits each from the most significant end.
// Comparing two leaves' keys compares their order in the staged (and recursive) traversal;
// an ancestor's key is its descendants' prefix, zero-padded, so it is <= each of theirs.
struct DfsKey {
  std::uint64_t word[2] = {0, 0};
  DfsKey child(int depth, int rank) const {
    DfsKey k = *this;
    const int bit = 2 * (depth - 1);
    k.word[bit / 64] |= static_cast<std::uint64_t>(rank) << (62 - bit % 64);
    return k;
  }
  friend bool operator<(const DfsKey& a, const DfsKey& b) {
    return a.word[0] != b.word[0] ? a.word[0] < b.word[0] : a.word[1] < b.word[1];
  }
  friend bool operator<=(const DfsKey& a, const DfsKey& b) { return !(b < a); }
};

class PoolSearch {
 public:
  struct Impl;
  explicit PoolSearch(Impl& impl) : impl_(impl) {}

  // The node at `depth` whose box the ray enters at `t_near`: true when it is decided here
  // (a full-depth leaf or an adaptive-depth stop, its hit accepted), false when it is to be
  // subdivided. `declined` as in the golden traversal (an ancestor refused a stop). `key`:
  // the node's place in golden's order, which `nearest` replays.
  bool decided(const RationalPatch& patch, int depth, double t_near, bool& declined, const DfsKey& key);
  // FactorRemedy::stage_division divides `patch` before subdividing it at this depth.
  bool divides_at(const RationalPatch& patch, int depth) const;
  // `nearest`: the pending subpatch at `depth` is dropped where the golden traversal drops
  // it too, whatever the order so far (a leaf before it in golden's order bounds it; the
  // answer is golden's traversal replayed over the decided nodes: intersect.cpp PoolNearest).
  bool pruned(double t_near, const DfsKey& key, int depth) const;
  // `first`/`any` accepted a leaf, or the rejection limit was reached: stop.
  bool done() const;
  const RayBoxTester& tester() const;
  RayCounters& counters();
  // One subdivided node (RayCounters::nodes), as the golden traversals count it.
  void count_node();
  // Pending subpatches left at an early exit (the golden early_exit_entries).
  void abandon(std::int64_t entries);

 private:
  Impl& impl_;
};

// The traversal of one root patch (`root` as the search sees it: in fp32 and fixed point
// on the unit domain, pre-scaled), from its box entry `root_t_near`.
using PoolTraversal = std::function<void(PoolSearch&, const RationalPatch& root, double root_t_near)>;

// intersect_patch with `traverse` in place of the staged traversal: the same argument
// checks, root box test on `units`, format wrappers and counters.
PatchHit intersect_patch_pool(const RationalPatch& patch, const Ray& ray,
                              const IntersectParams& params, RayCounters& counters, Units& units,
                              const PoolTraversal& traverse);

}  // namespace rbsim
