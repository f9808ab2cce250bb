// Subdivide-and-intersect: Fig. 3 (recursive) and Fig. 4 (subdivision in stages).
//
// Both algorithms share the leaf handling, the child ordering and the pruning rule, and
// visit nodes in the same depth-first order, so they return bit-identical PatchHits. The
// staged one differs only in where a popped subpatch's control points come from (the
// subdivision unit's output registers, or the control-point stack plus resubdivision),
// and restoring via subpatch_of is bit-identical to subpatches_of by contract.
#include "golden/intersect.h"
#include "golden/pool_search.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "golden/leaf.h"

namespace rbsim {

namespace {

void merge_counter(std::int64_t& a, std::int64_t b, CounterMerge merge) {
  a = merge == CounterMerge::max ? std::max(a, b) : a + b;
}

// The fast-path counters of `bisections` bisections that took `path` (halves inherit the
// path of their input, so all bisections of one call take it).
void count_kernel_paths(const KernelPath& path, int bisections, RayCounters& counters) {
  if (path.polynomial) counters.polynomial_bisections += bisections;
  if (path.bezier) counters.bezier_bisections += bisections;
}

}  // namespace

RayCounters& RayCounters::operator+=(const RayCounters& other) {
#define RBSIM_COUNTER_MERGE(name, merge, outputs, unit, label, meaning) \
  merge_counter(name, other.name, CounterMerge::merge);
  RBSIM_RAY_COUNTERS(RBSIM_COUNTER_MERGE)
#undef RBSIM_COUNTER_MERGE
  return *this;
}

// Every model's counting (Units' public operations; the models implement do_*).
void Units::subdivide(const RationalPatch& patch, Quad& out, RayCounters& counters) {
  const KernelPath path = do_subdivide(patch, out);
  counters.bisections += 3;  // Fig. 8: one u bisection, then a v bisection of each half
  count_kernel_paths(path, 3, counters);
}

void Units::restore(const RationalPatch& patch, int digit, RationalPatch& out,
                    RayCounters& counters) {
  const KernelPath path = do_restore(patch, digit, out);
  counters.bisections += 2;  // the u half, then the v half of it
  count_kernel_paths(path, 2, counters);
}

void Units::divide(const RationalPatch& patch, RationalPatch& out, RayCounters& counters) {
  do_divide(patch, out);
  ++counters.stage_divisions;
}

RayBoxHit Units::box_test(const RationalPatch& patch, const RayBoxTester& tester,
                          RayCounters& counters) {
  ++counters.box_tests;
  return do_box_test(patch, tester);
}

void Units::test_quad(const Quad& quad, const RayBoxTester& tester, RayBoxHit (&hits)[4],
                      RayCounters& counters) {
  counters.box_tests += 4;
  do_test_quad(quad, tester, hits);
}

// The golden kernels.
KernelPath Units::do_subdivide(const RationalPatch& patch, Quad& out) {
  SubdivisionWork work;
  subpatches_of(patch, out, options, &work);
  return {work.bezier_path, work.polynomial_path};
}

KernelPath Units::do_restore(const RationalPatch& patch, int digit, RationalPatch& out) {
  SubdivisionWork work;
  subpatch_of(patch, digit, out, scratch_, options, &work);
  return {work.bezier_path, work.polynomial_path};
}

void Units::do_divide(const RationalPatch& patch, RationalPatch& out) {
  divide_factors(patch, out, options);
}

RayBoxHit Units::do_box_test(const RationalPatch& patch, const RayBoxTester& tester) {
  // The box unit's x / w in the datapath's format (box.h; fp64: box_of(patch) bit for bit).
  return tester.test(box_of(patch, options.arith, options.skip_polynomial));
}

void Units::do_test_quad(const Quad& quad, const RayBoxTester& tester, RayBoxHit (&hits)[4]) {
  for (int digit = 0; digit < 4; ++digit) {
    // Field by field: a whole-struct copy loads 16 bytes over the bool and double just
    // stored one by one and stalls on store forwarding (perf: a quarter of run_staged).
    const RayBoxHit h = do_box_test(quad[digit], tester);
    hits[digit].hit = h.hit;
    hits[digit].t_near = h.t_near;
    hits[digit].t_far = h.t_far;
  }
}

namespace {

// Rounding units per affine step in the box margin (format_box_margin). A step is
// (a p + b q) / d: 2 products, a sum and a quotient, each <= 1 unit of the lanes'
// magnitude; the knot differences are exact or absorbed in the (k + l) rather than
// (k + l - 2) steps per level (derivation and measured errors: docs/numerics.md).
constexpr double kBoxErrorPerStep = 4.0;

// Leaves with a non-finite box (NaN control points: fp32 or fixed point without the remedy
// its depth needs) decided as misses before a root patch's search gives up. Such boxes
// bound nothing and pass every ray (RayBoxTester), so the search would decide every leaf
// of their subtree, 4^depth, where the box estimate stopped at the first. Finite boxes
// have no limit: near a sphere's pole a ray passes some 2^depth leaf boxes of the
// collapsed row, and each must be decided (a limit of 64 rejections opened holes there).
constexpr std::int64_t kMaxUnboundedRejections = 64;

bool finite_box(const Box& b) {
  return std::isfinite(b.lo.x) && std::isfinite(b.lo.y) && std::isfinite(b.lo.z) &&
         std::isfinite(b.hi.x) && std::isfinite(b.hi.y) && std::isfinite(b.hi.z);
}

struct Child {
  int digit;
  double t_near;
};

// The hit children in sort_hit_quadrants' order.
int sort_hits(const RayBoxHit (&hits)[4], std::array<Child, 4>& out) {
  std::array<int, 4> order{};
  const int n = sort_hit_quadrants(hits, order);
  for (int i = 0; i < n; ++i) out[i] = Child{order[i], hits[order[i]].t_near};
  return n;
}

// State shared by both algorithms for one ray and one root patch.
// `nearest` in a traversal that orders the pending subpatches itself (PoolSearch): the golden
// traversal's answer, whatever the order. Golden visits the nodes depth first (DfsKey order)
// and drops a pending node whose box entry t_near is at or beyond the best hit so far; a
// leaf's Newton t can lie a few ulps before its boxes' entries, so the best a node meets
// depends on which leaves came before it, and another order would answer another leaf
// (issue 22: 1-2 of 80 tea-set rays with shared units). So the pool drops a node only where
// golden drops it too (it meets a leaf L before it in golden's order with t_near >= t'_L,
// t'_L = max(L's t, the t_near of every box on L's path): golden's best there is at most
// t'_L, whether golden reached L or dropped one of L's ancestors), so it decides a superset
// of golden's nodes; the answer replays golden's traversal over them in DfsKey order.
struct PoolNearest {
  struct Node {
    DfsKey key;
    int depth = 0;
    double t_near = 0.0;
    bool has_hit = false;
    PatchHit hit;
  };
  using Place = std::pair<DfsKey, int>;  // golden's order: key, then an ancestor first
  std::vector<Node> nodes;               // in the order decided
  std::map<Place, double> path_t;        // max t_near along each decided node's path
  std::map<Place, double> leaf_bound;    // t'_L of each leaf hit

  static DfsKey prefix(const DfsKey& k, int depth) {  // the key of k's ancestor at depth
    DfsKey p;
    for (int bit = 0; bit < 2 * depth && bit < 128; bit += 2)
      p.word[bit / 64] |= k.word[bit / 64] & (std::uint64_t{3} << (62 - bit % 64));
    return p;
  }
  void decide(const DfsKey& key, int depth, double t_near) {
    double t = t_near;
    if (depth > 0) {
      const auto parent = path_t.find({prefix(key, depth - 1), depth - 1});
      if (parent != path_t.end()) t = std::max(t, parent->second);
    }
    path_t[{key, depth}] = t;
    nodes.push_back(Node{key, depth, t_near, false, PatchHit{}});
  }
  void hit(const PatchHit& h) {
    Node& n = nodes.back();
    n.has_hit = true;
    n.hit = h;
    leaf_bound[{n.key, n.depth}] = std::max(h.t, path_t[{n.key, n.depth}]);
  }
  bool pruned(const DfsKey& key, int depth, double t_near) const {
    const auto end = leaf_bound.lower_bound({key, depth});
    for (auto it = leaf_bound.begin(); it != end; ++it)
      if (t_near >= it->second) return true;
    return false;
  }
  PatchHit replay() {
    std::sort(nodes.begin(), nodes.end(), [](const Node& a, const Node& b) {
      return Place{a.key, a.depth} < Place{b.key, b.depth};
    });
    PatchHit best;
    int skipping = -1;  // the depth of a node golden dropped: its subtree follows it
    for (const Node& n : nodes) {
      if (skipping >= 0 && n.depth > skipping) continue;
      skipping = -1;
      if (best.hit && n.t_near >= best.t) {
        skipping = n.depth;
      } else if (n.has_hit && (!best.hit || n.hit.t < best.t)) {
        best = n.hit;
      }
    }
    return best;
  }
};

struct Search {
  const RationalPatch& root;
  const Ray& ray;
  const IntersectParams& params;
  RayCounters& counters;
  Units& dp;
  RayBoxTester tester;
  PatchHit best;
  bool done = false;
  std::vector<RationalPatch>* divided_levels = nullptr;  // recursive stage_division buffers
  std::int64_t abandoned = 0;  // path entries left pending by an early exit (first/any)
  std::int64_t unbounded = 0;  // non-finite leaf boxes decided as misses
  // skip.adaptive_depth: whether this ray has a cone, and |d| (t is in units of |d|).
  bool cone = false;
  double direction_length = 0.0;

  // A PoolSearch (pool_search.h) under `nearest`: the nodes it decided, whose golden
  // traversal the answer is (replayed at the end); none in the golden traversals.
  PoolNearest* pool_nearest = nullptr;

  // `nearest`: a pending subpatch whose box starts at or beyond the best hit cannot hold a
  // nearer one (its surface lies inside its box).
  bool pruned(double t_near) const {
    return params.hit == HitPolicy::nearest && best.hit && t_near >= best.t;
  }

  // The leaf estimate of `patch` (box entry t_near at `depth`); true when it stands: the
  // box estimate, or Newton converged.
  bool estimate(const RationalPatch& patch, double t_near, int depth, const Box& box,
                PatchHit& h) const {
    box_estimate(patch, t_near, depth, box, h);
    return params.leaf != LeafEstimate::newton ||
           refine_newton(root, ray, params, patch.u_min(), patch.u_max(), patch.v_min(),
                         patch.v_max(), h);
  }

  // LeafEstimate::box: the box entry t_near; the leaf's knots are in the root's parameters,
  // so its domain centre is (u, v).
  static void box_estimate(const RationalPatch& patch, double t_near, int depth,
                           const Box& box, PatchHit& h) {
    h.hit = true;
    h.t = t_near;
    h.u = 0.5 * (patch.u_min() + patch.u_max());
    h.v = 0.5 * (patch.v_min() + patch.v_max());
    h.depth = depth;
    h.leaf_box = box;
  }

  void accept(const PatchHit& h);

  // box_of(patch) bit for bit; skip.polynomial spares the divisions of weight-1 patches
  // here as in the box unit (box_divides).
  Box exact_box(const RationalPatch& patch) const {
    return box_of(patch, ArithFormat{}, dp.options.skip_polynomial);
  }

  // A full-depth leaf. With `newton`, one where Newton fails is decided by the surface
  // (leaf.h closest_approach), not by its box: a box the ray enters without crossing the
  // leaf's surface (open rims, trimmed edges) would otherwise answer a false hit, and under
  // `nearest` hide the true one behind it.
  void leaf(const RationalPatch& patch, double t_near) {
    PatchHit h;
    const Box box = exact_box(patch);
    if (!estimate(patch, t_near, params.max_depth, box, h)) {
      ++counters.newton_fallbacks;
      if (!closest_approach(root, ray, params, patch.u_min(), patch.u_max(), patch.v_min(),
                            patch.v_max(), h)) {
        ++counters.leaves;
        ++counters.newton_rejections;
        if (!finite_box(box) && ++unbounded == kMaxUnboundedRejections) done = true;
        return;
      }
    }
    accept(h);
  }

  // skip.adaptive_depth (intersect.h): true when the node at `depth` was taken as a leaf.
  // `declined` is set when the stop was refused for want of a converged Newton, so the
  // node's subtree tries no more stops.
  bool stop_early(const RationalPatch& patch, int depth, double t_near, bool& declined) {
    if (!cone || declined || !(t_near > ray.t_min)) return false;
    const Box box = exact_box(patch);
    const double width = ray.cone_width + ray.cone_spread * t_near * direction_length;
    if (!(box.diagonal() < params.footprint_scale * width)) return false;
    PatchHit h;
    if (!estimate(patch, t_near, depth, box, h)) {
      ++counters.adaptive_declined;
      declined = true;
      return false;
    }
    ++counters.adaptive_stops;
    counters.adaptive_levels_skipped += params.max_depth - depth;
    accept(h);
    return true;
  }

  // FactorRemedy::stage_division: the carried factors are divided out where Fig. 4 pushes
  // control points (every path_length levels), in both algorithms at the same depths.
  bool divides_at(const RationalPatch& patch, int depth) const {
    return uses_stage_division(dp.options.arith.remedy) && !patch.factors.empty() &&
           depth > 0 && depth % params.path_length == 0;
  }

  void test_children(const Quad& quad, std::array<Child, 4>& children, int& n) {
    RayBoxHit hits[4];
    dp.test_quad(quad, tester, hits, counters);
    n = sort_hits(hits, children);
  }
};

}  // namespace

// Insertion in digit order with a strict comparison keeps ties in digit order.
int sort_hit_quadrants(const RayBoxHit (&hits)[4], std::array<int, 4>& order) {
  int n = 0;
  for (int digit = 0; digit < 4; ++digit) {
    if (!hits[digit].hit) continue;
    int k = n++;
    while (k > 0 && hits[order[k - 1]].t_near > hits[digit].t_near) {
      order[k] = order[k - 1];
      --k;
    }
    order[k] = digit;
  }
  return n;
}

namespace {

// Reused buffers: after the first rays of a thread no node allocates (vectors and the
// patches' point vectors keep their capacity; copy-assignment reuses it; asserted by
// IntersectAllocation). One workspace per (thread, Units::workspace slot), so a
// Units must not call intersect_patch from inside its hooks with its own slot.
struct CpEntry {
  RationalPatch patch;
  int depth = 0;
};

struct Workspace {
  std::vector<Quad> levels;  // recursive: one Quad per depth (children stay live)
  std::vector<RationalPatch> divided;  // stage_division: recursive, one per depth
  RationalPatch divided_stage;         // stage_division: staged
  Quad regs[2];              // staged: subdivision unit outputs, ping-pong
  RationalPatch restored[2];
  std::vector<CpEntry> cp;
  std::size_t cp_size = 0;
  std::vector<PathEntry> path;
};

Workspace& workspace(int slot) {
  thread_local std::vector<std::unique_ptr<Workspace>> w;
  const std::size_t i = slot < 0 ? 0 : static_cast<std::size_t>(slot);
  if (i >= w.size()) w.resize(i + 1);
  if (!w[i]) w[i] = std::make_unique<Workspace>();
  return *w[i];
}

void visit_recursive(Search& s, std::vector<Quad>& levels, const RationalPatch& patch,
                     int depth, double t_near, bool declined) {
  if (depth == s.params.max_depth) {
    s.leaf(patch, t_near);
    return;
  }
  if (s.stop_early(patch, depth, t_near, declined)) return;
  ++s.counters.nodes;
  Quad& quad = levels[static_cast<std::size_t>(depth)];
  if (s.divides_at(patch, depth)) {
    RationalPatch& divided = (*s.divided_levels)[static_cast<std::size_t>(depth)];
    s.dp.divide(patch, divided, s.counters);
    s.dp.subdivide(divided, quad, s.counters);
  } else {
    s.dp.subdivide(patch, quad, s.counters);
  }
  std::array<Child, 4> children;
  int n = 0;
  s.test_children(quad, children, n);
  for (int i = 0; i < n; ++i) {
    if (s.pruned(children[i].t_near)) continue;
    visit_recursive(s, levels, quad[children[i].digit], depth + 1, children[i].t_near,
                    declined);
    if (s.done) {  // Fig. 3: "if ok then goto RETURN"
      // The siblings not yet visited: what the staged path stack holds at this exit.
      s.abandoned += n - i - 1;
      return;
    }
  }
}

void run_recursive(Search& s, double root_t_near) {
  Workspace& w = workspace(s.dp.workspace);
  if (w.levels.size() < static_cast<std::size_t>(s.params.max_depth)) {
    w.levels.resize(static_cast<std::size_t>(s.params.max_depth));
  }
  if (w.divided.size() < static_cast<std::size_t>(s.params.max_depth)) {
    w.divided.resize(static_cast<std::size_t>(s.params.max_depth));
  }
  s.divided_levels = &w.divided;
  visit_recursive(s, w.levels, s.root, 0, root_t_near, false);
}

void run_staged(Search& s, double root_t_near) {
  Workspace& w = workspace(s.dp.workspace);
  RayCounters& c = s.counters;
  Units& dp = s.dp;
  const int max_depth = s.params.max_depth;
  const int path_length = s.params.path_length;
  w.cp_size = 0;
  w.path.clear();

  auto push_cp = [&](const RationalPatch& patch, int depth) {
    if (w.cp_size == w.cp.size()) w.cp.emplace_back();
    w.cp[w.cp_size].patch = patch;
    w.cp[w.cp_size].depth = depth;
    ++w.cp_size;
    ++c.cp_pushes;
    c.cp_max_depth = std::max(c.cp_max_depth, static_cast<std::int64_t>(w.cp_size));
    dp.on_cp_push_entry(patch, depth);
  };
  auto pop_cp = [&]() {
    --w.cp_size;
    ++c.cp_pops;
    dp.on_cp_pop();
  };

  const RationalPatch* current = &s.root;
  int depth = 0;
  std::uint64_t digits = 0;
  int ndigits = 0;
  double t_near = root_t_near;
  bool declined = false;
  int active = 0;  // regs[active] holds the last subdivision's quadrants
  // Path-stack entries at index >= batch are children of the node subdivided last, whose
  // quadrants are still in regs[active]; popping below it leaves that batch behind.
  std::size_t batch = std::numeric_limits<std::size_t>::max();

  for (;;) {
    if (depth == max_depth || s.stop_early(*current, depth, t_near, declined)) {
      if (depth == max_depth) s.leaf(*current, t_near);
      if (s.done) {  // stacks are abandoned (reset), not popped
        s.abandoned = static_cast<std::int64_t>(w.path.size());
        return;
      }
    } else {
      if (depth % path_length == 0) {
        if (s.divides_at(*current, depth)) {
          dp.divide(*current, w.divided_stage, c);
          current = &w.divided_stage;
        }
        push_cp(*current, depth);
        digits = 0;
        ndigits = 0;
      }
      ++c.nodes;
      Quad& out = w.regs[1 - active];
      dp.subdivide(*current, out, c);
      active = 1 - active;
      std::array<Child, 4> children;
      int n = 0;
      s.test_children(out, children, n);
      batch = w.path.size();
      // Reverse sorted order: the nearest child ends on top (Fig. 4 push_path).
      for (int i = n - 1; i >= 0; --i) {
        PathEntry& pushed = w.path.emplace_back();
        pushed.digits = (digits << 2) | static_cast<std::uint64_t>(children[i].digit);
        pushed.ndigits = ndigits + 1;
        pushed.depth = depth + 1;
        pushed.pl = path_length - (ndigits + 1);
        pushed.t_near = children[i].t_near;
        pushed.declined = declined;
        ++c.path_pushes;
        dp.on_path_push_entry(pushed);
      }
      c.path_max_depth = std::max(c.path_max_depth, static_cast<std::int64_t>(w.path.size()));
    }

    // pop_path, discarding entries `nearest` has pruned.
    bool found = false;
    PathEntry e{};
    std::size_t index = 0;
    while (!w.path.empty()) {
      e = w.path.back();
      index = w.path.size() - 1;
      w.path.pop_back();
      ++c.path_pops;
      dp.on_path_pop_entry(e);
      if (!s.pruned(e.t_near)) {
        found = true;
        break;
      }
    }
    if (!found) {
      while (w.cp_size > 0) pop_cp();  // full traversal: the stacks drain
      return;
    }
    // The entry's digits are relative to the control points pushed at its base depth; that
    // entry is still on the stack (LIFO: entries pushed later belong to deeper subtrees).
    const int base = e.depth - e.ndigits;
    while (w.cp_size > 0 && w.cp[w.cp_size - 1].depth > base) pop_cp();
    if (index >= batch) {
      current = &w.regs[active][e.digits & 3u];
    } else {
      batch = std::numeric_limits<std::size_t>::max();
      const RationalPatch* source = &w.cp[w.cp_size - 1].patch;
      for (int k = e.ndigits - 1; k >= 0; --k) {
        const int digit = static_cast<int>((e.digits >> (2 * k)) & 3u);
        RationalPatch& dest = w.restored[k & 1];
        dp.restore(*source, digit, dest, c);
        ++c.resubdivisions;
        source = &dest;
      }
      current = source;
    }
    depth = e.depth;
    digits = e.digits;
    ndigits = e.ndigits;
    t_near = e.t_near;
    declined = e.declined;
  }
}

}  // namespace

void Search::accept(const PatchHit& h) {
  ++counters.leaves;
  if (pool_nearest != nullptr) {
    pool_nearest->hit(h);  // the answer is the replay's
    return;
  }
  if (!best.hit || h.t < best.t) best = h;
  if (params.hit != HitPolicy::nearest) done = true;
}

// PoolSearch: the golden Search's decisions, node by node (pool_search.h).
struct PoolSearch::Impl {
  Search& s;
  PoolNearest nearest;
};

namespace {

PatchHit search_patch(const RationalPatch& patch, const Ray& ray, const IntersectParams& params,
                      RayCounters& counters, Units& dp, const RayBoxTester& tester,
                      const PoolTraversal* pool = nullptr) {
  Search s{patch, ray, params, counters, dp, tester, PatchHit{}, false};
  s.direction_length = std::sqrt(glm::dot(ray.direction, ray.direction));
  s.cone = params.adaptive_depth && ray.has_cone() &&
           std::isfinite(s.direction_length);
  const RayBoxHit root = dp.box_test(patch, s.tester, counters);
  if (!root.hit) return PatchHit{};
  if (pool != nullptr) {
    PoolSearch::Impl impl{s, PoolNearest{}};
    if (params.hit == HitPolicy::nearest) s.pool_nearest = &impl.nearest;
    PoolSearch search(impl);
    (*pool)(search, patch, root.t_near);
    if (s.pool_nearest != nullptr) s.best = impl.nearest.replay();
  } else if (params.algorithm == Traversal::recursive) {
    run_recursive(s, root.t_near);
  } else {
    run_staged(s, root.t_near);
  }
  if (s.unbounded == kMaxUnboundedRejections) {
    ++counters.rejection_limit_exits;
  } else if (s.done && s.abandoned > 0) {
    ++counters.early_exits;
    counters.early_exit_entries += s.abandoned;
  }
  return s.best;
}

// Fixed point: the host-side pre-scaling of number.h (ScenePrescale), per root patch. The
// ray first moves to its entry into the root box (grown by the margin), so its origin is
// inside the scaled range; t = t_entry + lambda · t' maps the scaled ray's parameter back.
PatchHit intersect_prescaled(const RationalPatch& patch, const Ray& ray,
                             const IntersectParams& params, RayCounters& counters,
                             Units& dp, const PoolTraversal* pool) {
  const ArithFormat& format = dp.options.arith;
  validate(format);
  const Box box = box_of(patch);
  const double lo[3] = {box.lo.x, box.lo.y, box.lo.z};
  const double hi[3] = {box.hi.x, box.hi.y, box.hi.z};
  const ScenePrescale pre = choose_prescale(format, lo, hi);
  const Vec3 c(pre.centre[0], pre.centre[1], pre.centre[2]);
  // A local copy, not a thread_local: SystemC controllers interleave on one OS thread.
  RationalPatch scaled = patch;
  double w_max = 0.0;
  for (const HPoint& p : patch.points) w_max = std::max(w_max, std::fabs(p.w));
  // Weights scaled together to [0.5, 1): the surface is unchanged (homogeneous points).
  const double ws = std::ldexp(1.0, -(std::ilogb(w_max) + 1));
  for (HPoint& p : scaled.points) {
    p = HPoint((p.x - p.w * c.x) * pre.scale * ws, (p.y - p.w * c.y) * pre.scale * ws,
               (p.z - p.w * c.z) * pre.scale * ws, p.w * ws);
  }
  const double margin = format_box_margin(scaled, dp.options, params.max_depth, params.path_length);
  // Host entry test in double against the root box grown by the margin (unscaled units).
  Box grown = box;
  const double unscaled_margin = 2.0 * margin / pre.scale;
  grown.lo -= Vec3(unscaled_margin);
  grown.hi += Vec3(unscaled_margin);
  const RayBoxHit entry = RayBoxTester(ray).test(grown);
  if (!entry.hit) return PatchHit{};
  const double t_entry = entry.t_near;
  Ray r;
  r.origin = (ray.at(t_entry) - c) * pre.scale;
  const Vec3 d = ray.direction * pre.scale;
  const double d_max = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  if (!(d_max > 0.0) || !std::isfinite(d_max)) return PatchHit{};  // no direction to scale
  const double lambda = std::ldexp(1.0, -(std::ilogb(d_max) + 1));
  r.direction = d * lambda;
  r.t_min = 0.0;
  r.t_max = (ray.t_max - t_entry) / lambda;
  // The cone in scaled units: widths scale with the scene, the spread angle does not; the
  // width at the new origin includes the distance moved to the entry point.
  r.cone_width = pre.scale * (ray.cone_width + ray.cone_spread * t_entry *
                                                   std::sqrt(glm::dot(ray.direction, ray.direction)));
  r.cone_spread = ray.cone_spread;
  PatchHit hit = search_patch(scaled, r, params, counters, dp, RayBoxTester(r, format, margin), pool);
  if (hit.hit) {
    hit.t = t_entry + lambda * hit.t;
    hit.leaf_box.lo = hit.leaf_box.lo / pre.scale + c;
    hit.leaf_box.hi = hit.leaf_box.hi / pre.scale + c;
  }
  return hit;
}

}  // namespace

namespace {

// The affine map of one direction's domain [a, a + width] onto [0, 1].
struct DomainMap {
  double a = 0.0, width = 1.0;
  bool identity() const { return a == 0.0 && width == 1.0; }
};

DomainMap domain_of(const std::vector<double>& knots, int order, int count) {
  const double a = knots[static_cast<std::size_t>(order - 1)];
  return DomainMap{a, knots[static_cast<std::size_t>(count)] - a};
}

// Monotone; the domain ends map exactly. A knot that lands within a few ulps of a point of
// the dyadic grid 2^-40 (CAD knots at a domain's midpoint in exact arithmetic, e.g.
// 0.49999999999999994) is put on it: bisection inserts that grid's points, and a knot
// 1 ulp beside one made a sliver span whose difference underflows fixed point to 0 and a
// box margin (format_box_margin's knot-to-grid gap) of 1e22 (NIST FTC-06: 40 false hits
// at t = 0 in 1000 rays). The move is below 2^-50 of the domain.
void map_to_unit(std::vector<double>& knots, const DomainMap& m) {
  for (double& k : knots) {
    k = (k - m.a) / m.width;
    const double on_grid = std::ldexp(std::nearbyint(std::ldexp(k, 40)), -40);
    if (std::fabs(k - on_grid) <= std::ldexp(1.0, -50)) k = on_grid;
  }
}

// fp32 and fixed: the host sends every root patch on the unit domain [0, 1]^2, as the
// unit_knots remedy does for each subpatch, and maps the hit's (u, v) back. A split piece
// keeps its slice of the input patch's domain and a CAD face its file's parameters (arc
// length in mm: domains 0.4 .. 780 wide in data/cad), so without the map the Fig. 6
// factors, products of knot differences, start up to 780^2 per bisection (beyond 12
// integer bits) or, on a piece, a factor 2^-(k-1) per halving of the domain below the
// unsplit patch's (docs/numerics.md). The map is exact for dyadic domains (the torus's
// pieces); fp64 sends the patch as it is (bit-identical hits).
template <class Search>
PatchHit on_unit_domain(const RationalPatch& patch, Search&& search) {
  const DomainMap mu = domain_of(patch.knots_u, patch.order_u, patch.count_u);
  const DomainMap mv = domain_of(patch.knots_v, patch.order_v, patch.count_v);
  if (mu.identity() && mv.identity()) return search(patch);
  RationalPatch unit = patch;
  map_to_unit(unit.knots_u, mu);
  map_to_unit(unit.knots_v, mv);
  PatchHit hit = search(unit);
  if (hit.hit) {
    hit.u = mu.a + mu.width * hit.u;
    hit.v = mv.a + mv.width * hit.v;
  }
  return hit;
}

// Smallest non-zero knot difference a bisection of `level` can meet in one direction:
// bisections insert the dyadic midpoints of the root domain [a, b], so a subpatch's knots
// are root knots and grid points of spacing (b - a) 2^-(level+1); the gap is the grid
// spacing, a root span, or a root knot's distance to the grid. With unit knots the kernel
// sees them relative to the subpatch's domain width (b - a) 2^-level.
double min_knot_gap(const std::vector<double>& knots, int order, int count, int level,
                    bool unit) {
  const double a = knots[static_cast<std::size_t>(order - 1)];
  const double b = knots[static_cast<std::size_t>(count)];
  const double width = std::ldexp(b - a, -level);
  const double grid = 0.5 * width;
  double gap = grid;
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    const double span = knots[i + 1] - knots[i];
    if (span > 0.0) gap = std::min(gap, span);
    const double off = std::fmod(knots[i] - a, grid);
    const double to_grid = std::min(std::fabs(off), grid - std::fabs(off));
    if (to_grid > 0.0) gap = std::min(gap, to_grid);
  }
  return unit ? gap / width : gap;
}

}  // namespace

double format_box_margin(const RationalPatch& root, const SubdivisionOptions& options,
                         int max_depth, int path_length) {
  if (options.arith.format == NumberFormat::fp64 || root.points.empty()) return 0.0;
  double m = 0.0, w_min = HUGE_VAL, w_max = 0.0;
  for (const HPoint& p : root.points) {
    const double w = std::fabs(p.w);
    m = std::max({m, std::fabs(p.x / p.w), std::fabs(p.y / p.w), std::fabs(p.z / p.w)});
    w_min = std::min(w_min, w);
    w_max = std::max(w_max, w);
  }
  // docs/numerics.md: every level's affine steps round each lane by a few units of the
  // coordinates' magnitude m (k - 1 steps per bisection, 2 bisections per level); the
  // Cartesian division amplifies a lane error by up to the weight ratio.
  const double unit = unit_roundoff(options.arith, std::max(m, 1e-300));
  if (options.arith.format != NumberFormat::fixed) {
    const double per_level = kBoxErrorPerStep * (root.order_u + root.order_v) * unit;
    return per_level * (max_depth + 1) * (w_max / w_min);
  }
  // Fixed point rounds to an absolute lsb, and a step's operands are scaled by knot
  // differences before the division restores them: classic Oslo divides each step by a
  // difference d (error lsb / d), modified Oslo divides once by the factor f, a product of
  // k - 1 differences per bisection, accumulated over every bisection whose division is
  // postponed (stage_division: to the next stage boundary). Small factors are what lost
  // the sphere's seam leaf with remedy stage_division (knot gaps 2^-11 at depth 10).
  const bool unit_knots = uses_unit_knots(options.arith.remedy);
  const bool modified = options.oslo == OsloVariant::modified;
  const bool postpone = modified && options.postpone_division;
  const int period = !postpone ? 1
                     : uses_stage_division(options.arith.remedy) ? std::max(1, path_length)
                                                                 : max_depth + 1;
  double sum = 0.0;
  double log2_f = 0.0;  // log2 of the factor accumulated since the last division
  for (int level = 0; level <= max_depth; ++level) {
    if (level % period == 0) log2_f = 0.0;
    double steps = 0.0;
    for (int dir = 0; dir < 2; ++dir) {
      if (!postpone) log2_f = 0.0;  // each bisection divides by its own factor
      const int k = dir == 0 ? root.order_u : root.order_v;
      const double gap =
          dir == 0 ? min_knot_gap(root.knots_u, root.order_u, root.count_u, level, unit_knots)
                   : min_knot_gap(root.knots_v, root.order_v, root.count_v, level, unit_knots);
      double amplify = 1.0;
      if (!modified) {
        amplify = 1.0 / gap;
      } else {
        log2_f += (k - 1) * std::log2(gap);
        amplify = std::exp2(-log2_f);
      }
      steps += k * std::max(1.0, amplify);
    }
    sum += kBoxErrorPerStep * steps * unit;
  }
  return sum * (w_max / w_min);
}

PatchHit nearest_patch_hit(const std::vector<RationalPatch>& patches, const Ray& ray,
                           const IntersectParams& params, RayCounters& counters) {
  PatchHit best;
  for (const RationalPatch& patch : patches) {
    const PatchHit h = intersect_patch(patch, ray, params, counters);
    if (h.hit && (!best.hit || h.t < best.t)) best = h;
  }
  return best;
}

namespace {

PatchHit intersect_with(const RationalPatch& patch, const Ray& ray, const IntersectParams& params,
                        RayCounters& counters, Units* units, const PoolTraversal* pool) {
  if (params.max_depth < 0) {
    throw std::invalid_argument("max_depth: " + std::to_string(params.max_depth) +
                                ", expected >= 0");
  }
  // Path digits are 2 bits each in a 64-bit word.
  if (!valid_path_length(params.path_length)) {
    throw std::invalid_argument("path_length: " + std::to_string(params.path_length) +
                                ", expected " + std::to_string(kMinPathLength) + ".." +
                                std::to_string(kMaxPathLength));
  }
  thread_local Units golden;
  Units* dp = units;
  if (dp == nullptr) {
    golden.options = params.subdivision;
    dp = &golden;
  }
  ++counters.patches_tested;
  const ArithFormat& format = dp->options.arith;
  const ArithEvents events_before = arith_events();
  PatchHit hit;
  if (format.format == NumberFormat::fixed) {
    hit = on_unit_domain(patch, [&](const RationalPatch& unit) {
      return intersect_prescaled(unit, ray, params, counters, *dp, pool);
    });
  } else if (format.format == NumberFormat::fp32) {
    hit = on_unit_domain(patch, [&](const RationalPatch& unit) {
      const double margin =
          format_box_margin(unit, dp->options, params.max_depth, params.path_length);
      return search_patch(unit, ray, params, counters, *dp,
                          margin > 0.0 ? RayBoxTester(ray, format, margin) : RayBoxTester(ray),
                          pool);
    });
  } else {
    hit = search_patch(patch, ray, params, counters, *dp, RayBoxTester(ray), pool);
  }
  const ArithEvents& events = arith_events();
  counters.arith_overflows += events.overflows - events_before.overflows;
  counters.arith_underflows += events.underflows - events_before.underflows;
  counters.arith_invalid += events.invalid - events_before.invalid;
  return hit;
}

}  // namespace

PatchHit intersect_patch(const RationalPatch& patch, const Ray& ray,
                         const IntersectParams& params, RayCounters& counters,
                         Units* units) {
  return intersect_with(patch, ray, params, counters, units, nullptr);
}

PatchHit intersect_patch_pool(const RationalPatch& patch, const Ray& ray,
                              const IntersectParams& params, RayCounters& counters, Units& units,
                              const PoolTraversal& traverse) {
  return intersect_with(patch, ray, params, counters, &units, &traverse);
}

bool PoolSearch::decided(const RationalPatch& patch, int depth, double t_near, bool& declined,
                         const DfsKey& key) {
  Search& s = impl_.s;
  if (s.pool_nearest != nullptr) s.pool_nearest->decide(key, depth, t_near);
  if (depth == s.params.max_depth) {
    s.leaf(patch, t_near);
    return true;
  }
  return s.stop_early(patch, depth, t_near, declined);
}
bool PoolSearch::divides_at(const RationalPatch& patch, int depth) const {
  return impl_.s.divides_at(patch, depth);
}
bool PoolSearch::pruned(double t_near, const DfsKey& key, int depth) const {
  const Search& s = impl_.s;
  if (s.pool_nearest != nullptr) return s.pool_nearest->pruned(key, depth, t_near);
  return s.pruned(t_near);
}
bool PoolSearch::done() const { return impl_.s.done; }
const RayBoxTester& PoolSearch::tester() const { return impl_.s.tester; }
RayCounters& PoolSearch::counters() { return impl_.s.counters; }
void PoolSearch::count_node() { ++impl_.s.counters.nodes; }
void PoolSearch::abandon(std::int64_t entries) { impl_.s.abandoned += entries; }

}  // namespace rbsim
