// Subdivision kernels (subdivide.h): the Oslo algorithms of Figs. 5 and 6, bisection,
// the subdivision unit of Fig. 8 and the Bézier midpoint path, on random patches of every
// order pair 2..8.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <sstream>
#include <string>

#include <glm/geometric.hpp>

#include "golden/evaluate.h"
#include "golden/patch.h"
#include "random_patch.h"
#include "golden/shapes.h"
#include "golden/teaset.h"
#include "golden/subdivide.h"

// Counts heap allocations so the steady-state hot path can be checked for none.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// GCC cannot see that every operator new of this program is the malloc-based one above.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace rbsim {
namespace {

using testing::KnotKind;
using testing::patch_size;
using testing::random_patch;

constexpr KnotKind kKinds[] = {KnotKind::clamped, KnotKind::unclamped, KnotKind::repeated};

SubdivisionOptions with(OsloVariant v, bool postpone = false, bool fast = false) {
  SubdivisionOptions o;
  o.oslo = v;
  o.postpone_division = postpone;
  o.skip_bezier = fast;
  return o;
}

std::string label(int k, int l, KnotKind kind, int seed) {
  std::ostringstream s;
  s << "k=" << k << " l=" << l << " " << testing::name(kind) << " seed=" << seed;
  return s.str();
}

double max_norm(const RationalPatch& p) {
  double m = 0.0;
  for (const HPoint& x : p.points) m = std::max(m, glm::length(x));
  return m;
}

// True homogeneous point (points / factors).
HPoint true_point(const RationalPatch& p, std::size_t x) {
  return p.factors.empty() ? p.points[x] : p.points[x] / p.factors[x];
}

void expect_identical(const RationalPatch& a, const RationalPatch& b, const std::string& what) {
  EXPECT_EQ(a.order_u, b.order_u) << what;
  EXPECT_EQ(a.order_v, b.order_v) << what;
  ASSERT_EQ(a.count_u, b.count_u) << what;
  ASSERT_EQ(a.count_v, b.count_v) << what;
  EXPECT_EQ(a.knots_u, b.knots_u) << what;
  EXPECT_EQ(a.knots_v, b.knots_v) << what;
  EXPECT_EQ(a.factors, b.factors) << what;
  ASSERT_EQ(a.points.size(), b.points.size()) << what;
  for (std::size_t x = 0; x < a.points.size(); ++x) {
    // Bitwise: == on doubles is exact equality (and no NaN is expected).
    EXPECT_TRUE(a.points[x] == b.points[x]) << what << " point " << x;
  }
}

// The subpatch's domain is the requested half and its knots are clamped at the split.
void expect_half_domain(const RationalPatch& parent, const RationalPatch& sub, int digit,
                        const std::string& what) {
  const double su = 0.5 * (parent.u_min() + parent.u_max());
  const double sv = 0.5 * (parent.v_min() + parent.v_max());
  const bool high_u = digit & 2, high_v = digit & 1;
  EXPECT_EQ(sub.u_min(), high_u ? su : parent.u_min()) << what;
  EXPECT_EQ(sub.u_max(), high_u ? parent.u_max() : su) << what;
  EXPECT_EQ(sub.v_min(), high_v ? sv : parent.v_min()) << what;
  EXPECT_EQ(sub.v_max(), high_v ? parent.v_max() : sv) << what;
  const int k = sub.order_u, l = sub.order_v;
  for (int a = 0; a < k; ++a) {
    EXPECT_EQ(sub.knots_u[high_u ? a : sub.knots_u.size() - 1 - a], su) << what;
  }
  for (int b = 0; b < l; ++b) {
    EXPECT_EQ(sub.knots_v[high_v ? b : sub.knots_v.size() - 1 - b], sv) << what;
  }
  EXPECT_NO_THROW(validate(sub)) << what;
}

// Every sampled point of the subpatch equals the parent at the same parameters, and lies
// in the convex hull of the subpatch's control points (P4): inside their bounding box and,
// for random directions, between the extreme projections.
void expect_subpatch_matches(const RationalPatch& parent, const RationalPatch& sub,
                             std::mt19937_64& rng, const std::string& what) {
  const double size = patch_size(parent);
  const double tol = 1e-12 * size;
  Vec3 lo(HUGE_VAL), hi(-HUGE_VAL);
  for (int i = 0; i < sub.count_u; ++i) {
    for (int j = 0; j < sub.count_v; ++j) {
      ASSERT_GT(sub.at(i, j).w, 0.0) << what;
      lo = glm::min(lo, sub.cartesian(i, j));
      hi = glm::max(hi, sub.cartesian(i, j));
    }
  }
  std::normal_distribution<double> gauss;
  Vec3 dirs[6];
  double dmin[6], dmax[6];
  for (int d = 0; d < 6; ++d) {
    dirs[d] = glm::normalize(Vec3(gauss(rng), gauss(rng), gauss(rng)));
    dmin[d] = HUGE_VAL;
    dmax[d] = -HUGE_VAL;
    for (int i = 0; i < sub.count_u; ++i) {
      for (int j = 0; j < sub.count_v; ++j) {
        const double x = glm::dot(dirs[d], sub.cartesian(i, j));
        dmin[d] = std::min(dmin[d], x);
        dmax[d] = std::max(dmax[d], x);
      }
    }
  }
  constexpr int kGrid = 6;
  double worst = 0.0;
  for (int a = 0; a <= kGrid; ++a) {
    for (int b = 0; b <= kGrid; ++b) {
      const double u = sub.u_min() + (sub.u_max() - sub.u_min()) * a / kGrid;
      const double v = sub.v_min() + (sub.v_max() - sub.v_min()) * b / kGrid;
      const Vec3 q = evaluate_point(sub, u, v);
      worst = std::max(worst, glm::length(q - evaluate_point(parent, u, v)));
      for (int c = 0; c < 3; ++c) {
        EXPECT_GE(q[c], lo[c] - tol) << what << " bbox";
        EXPECT_LE(q[c], hi[c] + tol) << what << " bbox";
      }
      for (int d = 0; d < 6; ++d) {
        const double x = glm::dot(dirs[d], q);
        EXPECT_GE(x, dmin[d] - tol) << what << " hull";
        EXPECT_LE(x, dmax[d] + tol) << what << " hull";
      }
    }
  }
  EXPECT_LE(worst, tol) << what << ": subpatch departs from parent by " << worst / size
                        << " of the patch size";
}

TEST(BisectionKnots, InsertsMidpointToFullMultiplicity) {
  int split = -1;
  EXPECT_EQ(bisection_knots(bezier_knots(4), 4, 4, &split),
            (std::vector<double>{0, 0, 0, 0, .5, .5, .5, .5, 1, 1, 1, 1}));
  EXPECT_EQ(split, 4);
  // Midpoint already a knot of multiplicity 1: two more copies.
  EXPECT_EQ(bisection_knots({0, 0, 0, .5, 1, 1, 1}, 3, 4, &split),
            (std::vector<double>{0, 0, 0, .5, .5, .5, 1, 1, 1}));
  EXPECT_EQ(split, 3);
  // Already of full multiplicity: nothing to insert.
  EXPECT_EQ(bisection_knots({0, 0, 0, .5, .5, .5, 1, 1, 1}, 3, 6, &split),
            (std::vector<double>{0, 0, 0, .5, .5, .5, 1, 1, 1}));
  EXPECT_EQ(split, 3);
  // Unclamped: the domain is knots[k-1]..knots[count] = [3, 4].
  EXPECT_EQ(bisection_knots({0, 1, 2, 3, 4, 5, 6, 7}, 4, 4, &split),
            (std::vector<double>{0, 1, 2, 3, 3.5, 3.5, 3.5, 3.5, 4, 5, 6, 7}));
  EXPECT_EQ(split, 4);
}

TEST(Subdivide, HalvesHaveHalfDomainsAndClampedKnots) {
  std::mt19937_64 rng(1);
  RationalPatch p = random_patch(rng, 4, 3, KnotKind::clamped, 3, 2);
  for (double& t : p.knots_u) t *= 2.0;  // domain [0, 2] x [0, 1]
  Quad quad;
  subpatches_of(p, quad, with(OsloVariant::modified));
  EXPECT_EQ(quad[0].u_max(), 1.0);
  EXPECT_EQ(quad[2].u_min(), 1.0);
  EXPECT_EQ(quad[1].v_min(), 0.5);
  for (int d = 0; d < 4; ++d) expect_half_domain(p, quad[d], d, "digit " + std::to_string(d));
  EXPECT_EQ(quad[0].count_u + quad[2].count_u, p.count_u + 4);  // 4 copies of s inserted
}

// The main acceptance test: every order pair, three knot kinds, both variants.
TEST(Subdivide, EveryOrderPairMatchesParentAndHull) {
  for (int k = 2; k <= 8; ++k) {
    for (int l = 2; l <= 8; ++l) {
      for (KnotKind kind : kKinds) {
        const int seed = 1000 * k + 10 * l + static_cast<int>(kind);
        std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
        const RationalPatch p = random_patch(rng, k, l, kind, static_cast<int>(rng() % 4),
                                             static_cast<int>(rng() % 4));
        ASSERT_NO_THROW(validate(p));
        for (OsloVariant v : {OsloVariant::classic, OsloVariant::modified}) {
          Quad quad;
          subpatches_of(p, quad, with(v));
          for (int d = 0; d < 4; ++d) {
            const std::string what = label(k, l, kind, seed) +
                                     (v == OsloVariant::classic ? " classic" : " modified") +
                                     " digit " + std::to_string(d);
            expect_half_domain(p, quad[d], d, what);
            expect_subpatch_matches(p, quad[d], rng, what);
          }
        }
      }
    }
  }
}

TEST(Subdivide, ClassicAndModifiedAgree) {
  for (int k = 2; k <= 8; ++k) {
    for (int l = 2; l <= 8; ++l) {
      for (KnotKind kind : kKinds) {
        const int seed = 7 * k + 131 * l + static_cast<int>(kind);
        std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
        const RationalPatch p = random_patch(rng, k, l, kind, 2, 1);
        Quad a, b;
        subpatches_of(p, a, with(OsloVariant::classic));
        subpatches_of(p, b, with(OsloVariant::modified));
        const double tol = 1e-12 * max_norm(p);
        for (int d = 0; d < 4; ++d) {
          ASSERT_EQ(a[d].points.size(), b[d].points.size());
          for (std::size_t x = 0; x < a[d].points.size(); ++x) {
            EXPECT_LE(glm::length(a[d].points[x] - b[d].points[x]), tol)
                << label(k, l, kind, seed) << " digit " << d << " point " << x;
          }
        }
      }
    }
  }
}

// Fig. 6 note: carrying f_mu through successive subdivisions gives the same points as
// dividing every time. Orders up to 8 square the factors 2^7 times per level, so this also
// exercises the exact power-of-two rescaling that keeps them in range. Unclamped patches
// are checked for one level only: deeper along an unclamped edge the outer control points
// are extrapolated blossoms (the sub-domain shrinks, the outer knots stay), and classic,
// modified and postponed then differ from one another by up to 1e-11 at level 3 alike,
// which is conditioning, not the postponement.
TEST(Subdivide, PostponedDivisionMatchesImmediate) {
  long rescales = 0;
  for (int k = 2; k <= 8; ++k) {
    for (int l = 2; l <= 8; ++l) {
      for (KnotKind kind : kKinds) {
        const int seed = 31 * k + l + 1000 * static_cast<int>(kind);
        std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
        const RationalPatch p = random_patch(rng, k, l, kind, 1, 2);
        RationalPatch now = p, later = p, tmp, next;
        SubdivisionWork work;
        const int levels = kind == KnotKind::unclamped ? 1 : 4;
        for (int level = 0; level < levels; ++level) {
          const int digit = static_cast<int>(rng() % 4);
          subpatch_of(now, digit, next, tmp, with(OsloVariant::modified));
          std::swap(now, next);
          subpatch_of(later, digit, next, tmp, with(OsloVariant::modified, true), &work);
          std::swap(later, next);
          ASSERT_EQ(later.factors.size(), later.points.size());
          ASSERT_TRUE(now.factors.empty());
          EXPECT_EQ(now.knots_u, later.knots_u);
          EXPECT_EQ(now.knots_v, later.knots_v);
          const double tol = 1e-12 * max_norm(now);
          for (std::size_t x = 0; x < now.points.size(); ++x) {
            ASSERT_TRUE(std::isfinite(later.factors[x]) && later.factors[x] > 0.0);
            EXPECT_LE(glm::length(true_point(later, x) - now.points[x]), tol)
                << label(k, l, kind, seed) << " level " << level << " point " << x;
          }
          // The postponed patch still evaluates to the parent (evaluate divides by factors).
          if (level == 0) expect_subpatch_matches(p, later, rng, label(k, l, kind, seed));
        }
        rescales += work.rescales;
      }
    }
  }
  EXPECT_GT(rescales, 0) << "high orders must have needed the exact rescaling";
}

TEST(Subdivide, BezierCasteljauMatchesGeneralPath) {
  for (int k = 2; k <= 8; ++k) {
    for (int l = 2; l <= 8; ++l) {
      for (bool rational : {false, true}) {
        std::mt19937_64 rng(static_cast<std::uint64_t>(97 * k + l + (rational ? 5000 : 0)));
        const RationalPatch p = random_patch(rng, k, l, KnotKind::clamped, 0, 0, rational);
        ASSERT_TRUE(p.is_bezier());
        Quad general, casteljau, dispatched;
        subpatches_of(p, general, with(OsloVariant::modified));
        SubdivisionWork work;
        bezier_subpatches_of(p, casteljau, &work);
        subpatches_of(p, dispatched, with(OsloVariant::modified, false, true));
        EXPECT_EQ(work.multiplies, 0);  // adds and halvings only
        EXPECT_EQ(work.divides, 0);
        EXPECT_GT(work.halvings, 0);
        const double tol = 1e-12 * max_norm(p);
        for (int d = 0; d < 4; ++d) {
          const std::string what = label(k, l, KnotKind::clamped, 97 * k + l) + " digit " +
                                   std::to_string(d);
          expect_identical(casteljau[d], dispatched[d], what);
          EXPECT_EQ(casteljau[d].knots_u, general[d].knots_u) << what;
          EXPECT_EQ(casteljau[d].knots_v, general[d].knots_v) << what;
          ASSERT_EQ(casteljau[d].points.size(), general[d].points.size());
          for (std::size_t x = 0; x < general[d].points.size(); ++x) {
            EXPECT_LE(glm::length(casteljau[d].points[x] - general[d].points[x]), tol) << what;
          }
        }
      }
    }
  }
}

TEST(Subdivide, SubpatchOfIsBitIdenticalToSubpatchesOf) {
  const SubdivisionOptions variants[] = {
      with(OsloVariant::classic), with(OsloVariant::modified),
      with(OsloVariant::modified, true), with(OsloVariant::modified, false, true)};
  int seed = 0;
  for (int k = 2; k <= 8; k += 2) {
    for (int l = 2; l <= 8; l += 3) {
      for (KnotKind kind : kKinds) {
        std::mt19937_64 rng(static_cast<std::uint64_t>(++seed));
        const int extra = kind == KnotKind::clamped && seed % 2 ? 0 : 2;  // some Béziers
        RationalPatch p = random_patch(rng, k, l, kind, extra, extra);
        for (int pass = 0; pass < 2; ++pass) {
          for (const SubdivisionOptions& o : variants) {
            Quad quad;
            subpatches_of(p, quad, o);
            RationalPatch one, scratch;
            for (int d = 0; d < 4; ++d) {
              subpatch_of(p, d, one, scratch, o);
              expect_identical(one, quad[d], label(k, l, kind, seed) + " digit " +
                                                 std::to_string(d));
            }
          }
          // Second pass: a patch that carries postponed factors.
          RationalPatch carried, scratch;
          subpatch_of(p, 3, carried, scratch, with(OsloVariant::modified, true));
          p = carried;
        }
      }
    }
  }
}

// Reference Fig. 5 as printed: the full (k x k) table P^[r]_i, one division per step.
std::vector<HPoint> fig5(int k, const std::vector<double>& tau, const std::vector<HPoint>& P,
                         const std::vector<double>& t) {
  std::vector<HPoint> d;
  const int n = static_cast<int>(P.size()) - 1;
  for (int j = 0; j + k < static_cast<int>(t.size()); ++j) {
    const int mu = find_span(tau, k, n + 1, t[j]);
    std::vector<std::vector<HPoint>> table(k + 1, std::vector<HPoint>(P.size()));
    for (int i = mu - k + 1; i <= mu; ++i) table[1][i] = P[i];
    for (int r = 1; r < k; ++r) {
      for (int i = mu - k + 1 + r; i <= mu; ++i) {
        table[r + 1][i] = ((t[j + k - r] - tau[i]) * table[r][i] +
                           (tau[i + k - r] - t[j + k - r]) * table[r][i - 1]) /
                          (tau[i + k - r] - tau[i]);
      }
    }
    d.push_back(table[k][mu]);
  }
  return d;
}

// Reference Fig. 6 as printed, with no rescaling.
std::vector<HPoint> fig6(int k, const std::vector<double>& tau, const std::vector<HPoint>& P,
                         const std::vector<double>& t) {
  std::vector<HPoint> d;
  const int n = static_cast<int>(P.size()) - 1;
  for (int j = 0; j + k < static_cast<int>(t.size()); ++j) {
    const int mu = find_span(tau, k, n + 1, t[j]);
    std::vector<HPoint> R(P);
    std::vector<double> f(P.size(), 1.0);
    for (int r = 1; r < k; ++r) {
      for (int i = mu; i >= mu - k + 1 + r; --i) {
        const double T1 = (t[j + k - r] - tau[i]) * f[i - 1];
        const double T2 = (tau[i + k - r] - t[j + k - r]) * f[i];
        R[i] = T1 * R[i] + T2 * R[i - 1];
        f[i] = (tau[i + k - r] - tau[i]) * f[i - 1] * f[i];
      }
    }
    d.push_back(R[mu] / f[mu]);
  }
  return d;
}

std::vector<HPoint> random_curve(std::mt19937_64& rng, int count) {
  std::uniform_real_distribution<double> c(-1, 1), w(0.1, 10);
  std::vector<HPoint> P;
  for (int i = 0; i < count; ++i) {
    const double x = w(rng);
    P.emplace_back(x * c(rng), x * c(rng), x * c(rng), x);
  }
  return P;
}

// Without the copy shortcut every point is the paper's triangle, bit for bit; copied points
// must equal the old point exactly and the triangle's value within rounding.
TEST(OsloRefine, MatchesFiguresFiveAndSixBitForBit) {
  long rescales = 0;
  for (int k = 2; k <= 8; ++k) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(k));
    const int count = k + 3;
    std::vector<double> tau = testing::random_knots(rng, count, k, KnotKind::clamped);
    // Knots on [0, 40]: the factors of order 8 grow past 2^256, which the kernel rescales,
    // yet stay below the double limit, so the unscaled reference is still exact.
    for (double& x : tau) x *= 40.0;
    const std::vector<HPoint> P = random_curve(rng, count);
    // General refinement: two new knots, one of them twice.
    std::vector<double> t = tau;
    const double a = tau[k - 1] + 0.3 * (tau[count] - tau[k - 1]);
    const double b = tau[k - 1] + 0.71 * (tau[count] - tau[k - 1]);
    t.push_back(a);
    t.push_back(b);
    t.push_back(b);
    std::sort(t.begin(), t.end());
    const std::vector<HPoint> ref5 = fig5(k, tau, P, t), ref6 = fig6(k, tau, P, t);
    std::vector<HPoint> out5, out6;
    std::vector<double> f;
    SubdivisionWork w5, w6;
    oslo_refine(k, tau, P.data(), nullptr, 1, t, with(OsloVariant::classic), out5, f, &w5);
    oslo_refine(k, tau, P.data(), nullptr, 1, t, with(OsloVariant::modified), out6, f, &w6);
    EXPECT_TRUE(f.empty());
    ASSERT_EQ(out5.size(), ref5.size());
    ASSERT_EQ(out6.size(), ref6.size());
    EXPECT_EQ(w5.copied_points + w5.new_points, static_cast<long>(out5.size()));
    EXPECT_GT(w5.copied_points, 0);
    for (std::size_t j = 0; j < out5.size(); ++j) {
      bool copied = false;
      for (const HPoint& p : P) copied = copied || (out5[j] == p && out6[j] == p);
      if (copied) {
        EXPECT_LE(glm::length(ref5[j] - out5[j]), 1e-13 * glm::length(out5[j])) << k << " " << j;
        continue;
      }
      EXPECT_TRUE(out5[j] == ref5[j]) << "classic k=" << k << " j=" << j;
      EXPECT_TRUE(out6[j] == ref6[j]) << "modified k=" << k << " j=" << j;
    }
    rescales += w6.rescales;
  }
  EXPECT_GT(rescales, 0);
}

TEST(OsloRefine, CopiedPointsAreExactAndCounted) {
  std::mt19937_64 rng(17);
  const int k = 3, count = 9;  // uniform knots i/7: the midpoint 0.5 is not a knot
  const std::vector<double> tau = clamped_uniform_knots(count, k);
  const std::vector<HPoint> P = random_curve(rng, count);
  int split = 0;
  const std::vector<double> t = bisection_knots(tau, k, count, &split);
  ASSERT_EQ(t.size(), tau.size() + 3);
  for (OsloVariant v : {OsloVariant::classic, OsloVariant::modified}) {
    std::vector<HPoint> out;
    std::vector<double> f;
    SubdivisionWork w;
    oslo_refine(k, tau, P.data(), nullptr, 1, t, with(v), out, f, &w);
    ASSERT_EQ(out.size(), static_cast<std::size_t>(count + 3));
    // The first index of s is `split`; windows t_{j+1..j+k-1} free of s are old windows.
    long expected_copies = 0;
    for (int j = 0; j < static_cast<int>(out.size()); ++j) {
      const bool before = j + k - 1 < split;
      const bool after = j + 1 > split + k - 1;
      if (before) {
        EXPECT_TRUE(out[j] == P[j]) << j;
      }
      if (after) {
        EXPECT_TRUE(out[j] == P[j - 3]) << j;
      }
      expected_copies += before || after;
    }
    EXPECT_EQ(w.copied_points, expected_copies);
    EXPECT_EQ(w.new_points, static_cast<long>(out.size()) - expected_copies);
  }
}

TEST(OsloRefine, OperationCountsPerTriangle) {
  // Cubic Bézier with 0.5 inserted once (Boehm): k-1 = 3 new points, the ends copied.
  std::mt19937_64 rng(2);
  const std::vector<double> tau = bezier_knots(4);
  const std::vector<double> t{0, 0, 0, 0, 0.5, 1, 1, 1, 1};
  const std::vector<HPoint> P = random_curve(rng, 4);
  std::vector<HPoint> out;
  std::vector<double> f;
  SubdivisionWork classic, modified, postponed;
  oslo_refine(4, tau, P.data(), nullptr, 1, t, with(OsloVariant::classic), out, f, &classic);
  oslo_refine(4, tau, P.data(), nullptr, 1, t, with(OsloVariant::modified), out, f, &modified);
  oslo_refine(4, tau, P.data(), nullptr, 1, t, with(OsloVariant::modified, true), out, f,
              &postponed);
  EXPECT_EQ(classic.new_points, 3);
  EXPECT_EQ(classic.copied_points, 2);
  // 6 steps per triangle; classic step: 3 knot differences + 4 lane adds, 8 lane
  // multiplies, 4 lane divides.
  EXPECT_EQ(classic.adds, 3 * 6 * 7);
  EXPECT_EQ(classic.multiplies, 3 * 6 * 8);
  EXPECT_EQ(classic.divides, 3 * 6 * 4);
  // Modified step: T1, T2, 8 lane multiplies, 2 for f; one final division (*) per point.
  EXPECT_EQ(modified.adds, 3 * 6 * 7);
  EXPECT_EQ(modified.multiplies, 3 * 6 * 12);
  EXPECT_EQ(modified.divides, 3 * 4);
  EXPECT_EQ(postponed.divides, 0);
  EXPECT_EQ(f.size(), 5u);
  EXPECT_EQ(f[0], 1.0);  // copied point: factor carried unchanged
  // A Bézier de Casteljau split: k(k-1)/2 midpoints per curve, 4 lanes each.
  RationalPatch bez;
  bez.order_u = bez.order_v = bez.count_u = bez.count_v = 4;
  bez.knots_u = bez.knots_v = tau;
  bez.points.assign(16, HPoint(1, 2, 3, 1));
  Quad quad;
  SubdivisionWork cw;
  bezier_subpatches_of(bez, quad, &cw);
  EXPECT_EQ(cw.adds, (4 + 2 * 4) * 6 * 4);  // 4 columns, then 4 rows in each u half
  EXPECT_EQ(cw.halvings, cw.adds);
  EXPECT_EQ(cw.new_points + cw.copied_points, 4 * 8 + 2 * 4 * 8);
}

TEST(Subdivide, NoAllocationInSteadyState) {
  std::mt19937_64 rng(23);
  const RationalPatch p = random_patch(rng, 4, 3, KnotKind::unclamped, 3, 2);
  for (const SubdivisionOptions& o :
       {with(OsloVariant::modified), with(OsloVariant::modified, true)}) {
    Quad quad;
    RationalPatch out, scratch, deeper;
    auto run = [&] {
      subpatches_of(p, quad, o);
      subpatch_of(p, 2, out, scratch, o);
      subpatch_of(out, 1, deeper, scratch, o);
    };
    run();  // warm-up sizes every buffer
    const long before = g_allocations.load();
    for (int n = 0; n < 5; ++n) run();
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
}

// Rational subdivision is exact: three levels of every sphere patch stay on the sphere, for
// both Oslo variants and with the division postponed throughout.
TEST(Subdivide, SphereSubpatchesStayOnTheSphere) {
  const Vec3 c(1.0, 2.0, -0.5);
  const double r = 2.0;
  for (const SubdivisionOptions& o : {with(OsloVariant::classic), with(OsloVariant::modified),
                                      with(OsloVariant::modified, true)}) {
    for (const RationalPatch& patch : make_sphere(c, r)) {
      std::vector<RationalPatch> level{patch};
      for (int depth = 0; depth < 3; ++depth) {
        std::vector<RationalPatch> next;
        for (const RationalPatch& p : level) {
          Quad quad;
          subpatches_of(p, quad, o);
          next.insert(next.end(), quad.begin(), quad.end());
        }
        level.swap(next);
      }
      ASSERT_EQ(level.size(), 64u);
      double worst = 0.0;
      for (const RationalPatch& p : level) {
        for (double a : {0.0, 0.3, 1.0}) {
          for (double b : {0.0, 0.6, 1.0}) {
            const double u = p.u_min() + (p.u_max() - p.u_min()) * a;
            const double v = p.v_min() + (p.v_max() - p.v_min()) * b;
            worst = std::max(worst, std::abs(glm::length(evaluate_point(p, u, v) - c) - r));
          }
        }
      }
      EXPECT_LE(worst, 1e-14 * r);
    }
  }
}

TEST(Subdivide, TeapotCasteljauMatchesGeneralPath) {
  for (const RationalPatch& patch : teapot()) {
    ASSERT_TRUE(patch.is_bezier());
    Quad general, fast;
    subpatches_of(patch, general, with(OsloVariant::modified));
    subpatches_of(patch, fast, with(OsloVariant::modified, false, true));
    const double tol = 1e-12 * max_norm(patch);
    for (int d = 0; d < 4; ++d) {
      for (std::size_t x = 0; x < general[d].points.size(); ++x) {
        EXPECT_LE(glm::length(general[d].points[x] - fast[d].points[x]), tol);
      }
    }
  }
}

// Validation accepts orders up to 16 (CAD data such as a degree-12 torus). There f_mu of
// Fig. 6 is a product of 2^15 - 1 knot differences per refinement, far outside double
// range; with the exact rescaling the subpatches still match the parent to rounding.
TEST(Subdivide, OrdersUpToSixteenStayExact) {
  for (int k : {12, 16}) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(k));
    const RationalPatch p = random_patch(rng, k, k - 3, KnotKind::repeated, 2, 2);
    for (bool postpone : {false, true}) {
      RationalPatch cur = p, tmp, next;
      SubdivisionWork work;
      for (int level = 0; level < 3; ++level) {
        subpatch_of(cur, (level + 1) % 4, next, tmp, with(OsloVariant::modified, postpone),
                    &work);
        std::swap(cur, next);
        expect_subpatch_matches(p, cur, rng, "order " + std::to_string(k) + " level " +
                                                 std::to_string(level));
      }
      EXPECT_GT(work.rescales, 0);
    }
  }
}

}  // namespace
}  // namespace rbsim
