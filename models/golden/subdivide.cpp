// Subdivision kernels of the bisecting units (paper §4, Figs. 5, 6 and 8).
//
// Every new control point d_j is computed by its own triangle (Fig. 5 / Fig. 6), which
// depends on j, the knot vectors and the old points only. That is what makes a half computed
// alone bit-identical to the same half computed with its sibling: both run the very same
// per-j operations, and bisect_u/bisect_v only choose which j to run.
//
// Numerical range of Fig. 6: f_i := (tau' - tau_i) f_{i-1} f_i squares the factors at every
// level, so f_mu^[k] is a product of 2^(k-1) - 1 knot differences, and a carried factor
// enters the next subdivision raised to 2^(k-1). In double that underflows within one
// refinement for order 8 on a sub-domain of width 2^-8, and within two postponed bisections
// of a bicubic. Since only R_i/f_i matters, a pair (R_i, f_i) whose f_i leaves
// [2^-256, 2^256] is scaled by the same power of two. Such a scaling is exact, and every
// later product of the triangle meets the two pairs it combines with equal total scale
// (T1 R_i and T2 R_{i-1} both carry the scales of pairs i and i-1), so each R/f, and the
// final quotient, is bit-identical to the unscaled Fig. 6 whenever that stays in range. In
// hardware it is an exponent adjustment, counted in SubdivisionWork::rescales.
#include "golden/subdivide.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "golden/evaluate.h"

namespace rbsim {

namespace {

constexpr double kFactorHigh = 0x1p+256;
constexpr double kFactorLow = 0x1p-256;

// How d_j is obtained: a copy of P_copy (copy >= 0) or the triangle over span mu.
struct Step {
  int copy;
  int mu;
};

// The old point whose inner knot window tau_{i+1..i+k-1} equals t_{j+1..j+k-1} (then
// d_j = P_i, both being the blossom at the same arguments of a polynomial piece their
// supports share), or -1. When the window is one value v repeated k-1 times, two old points
// may carry it (v of multiplicity k, a break of the curve); the one on the same side of v as
// N_j's support is the copy.
int copy_source(int k, const std::vector<double>& tau, int count, const std::vector<double>& t,
                int j) {
  const double v = t[j + 1];
  int p = 1;
  while (p < k - 1 && t[j + 1 + p] == v) ++p;
  const int upper = static_cast<int>(std::upper_bound(tau.begin(), tau.end(), v) - tau.begin());
  int i;
  if (p < k - 1) {
    i = upper - p - 1;  // tau_{i+1..i+p} = v, tau_{i+p+1} the first knot above v
  } else if (t[j] < v) {
    i = static_cast<int>(std::lower_bound(tau.begin(), tau.end(), v) - tau.begin()) - 1;
  } else {
    i = upper - k;  // support starts at v: the old point whose support continues past v
  }
  if (i < 0 || i >= count) return -1;
  for (int q = 0; q < k - 1; ++q) {
    if (tau[i + 1 + q] != t[j + 1 + q]) return -1;
  }
  return i;
}

void plan_steps(int k, const std::vector<double>& tau, int count, const std::vector<double>& t,
                int j0, int j1, std::vector<Step>& plan) {
  plan.resize(static_cast<std::size_t>(j1 - j0));
  for (int j = j0; j < j1; ++j) {
    Step& s = plan[static_cast<std::size_t>(j - j0)];
    s.copy = copy_source(k, tau, count, t, j);
    // Fig. 5: tau_mu <= t_j < tau_{mu+1}, clamped to the domain's non-empty spans (outside
    // the domain, the first/last domain piece is the one N_j's support shares).
    s.mu = s.copy >= 0 ? -1 : find_span(tau, k, count, t[j]);
  }
}

struct Curve {
  const HPoint* points;
  const double* factors;  // null = all ones
  int stride;
  // Polynomial path (W = false): the true weight R_w / f of every point, the output w of a
  // computed point that is divided (a postponed one gets w = f: takes_polynomial_path).
  double weight = 1.0;
};

struct Sink {
  HPoint* points;
  double* factors;  // non-null only when postponing the division
  int stride;
};

// Knots as the arithmetic sees them: the patch's own (root parameters), or mapped to the
// unit interval of the subpatch's domain (FactorRemedy::unit_knots). Which old and new
// points a triangle combines (the plan) always comes from the root-parameter knots.
struct Knots {
  const double* tau;
  const double* t;
};

// Four lanes (w·x, w·y, w·z, w) in the format T. Lane by lane, exactly the operations glm
// performs on a dvec4, so T = double is bit-identical to the untemplated kernels. W = false
// is the polynomial path (skip.polynomial): the w lane is neither loaded nor computed (it
// stays T{}; the caller writes the known weight with to_hpoint(w)), and x, y, z run the
// very same operations, so they are bit-identical to the 4-lane path's.
template <class T, bool W = true>
struct Lanes {
  // W = false (polynomial: all weights equal): the w lane is not part of the result, which
  // takes the exact common weight instead, and the work counts 3 lanes (the chip's saving).
  // The software still computes all four lanes: they are independent, so x, y, z are the
  // same, and three lanes made the compiler store (z, w) half-packed so the next row's loads
  // stalled on store forwarding (perf: teapot golden rays 2x slower than four lanes).
  T x, y, z, w;
  static Lanes from(const HPoint& p) {
    return Lanes{load<T>(p.x), load<T>(p.y), load<T>(p.z), load<T>(p.w)};
  }
  HPoint to_hpoint() const { return HPoint(store(x), store(y), store(z), store(w)); }
  HPoint to_hpoint(double weight) const {
    return HPoint(store(x), store(y), store(z), W ? store(w) : weight);
  }
  Lanes divided(T d) const { return Lanes{x / d, y / d, z / d, w / d}; }
  // (a · p + b · q) / d, the affine step of Fig. 5.
  static Lanes affine(T a, const Lanes& p, T b, const Lanes& q, T d) {
    return Lanes{(a * p.x + b * q.x) / d, (a * p.y + b * q.y) / d, (a * p.z + b * q.z) / d,
                 (a * p.w + b * q.w) / d};
  }
  // a · p + b · q, the division-free step of Fig. 6.
  static Lanes combine(T a, const Lanes& p, T b, const Lanes& q) {
    return Lanes{a * p.x + b * q.x, a * p.y + b * q.y, a * p.z + b * q.z, a * p.w + b * q.w};
  }
  static Lanes midpoint(const Lanes& p, const Lanes& q, T half) {
    return Lanes{(p.x + q.x) * half, (p.y + q.y) * half, (p.z + q.z) * half,
                 (p.w + q.w) * half};
  }
  static constexpr long kLanes = W ? 4 : 3;
};

void track_factor(double f, SubdivisionWork& w) {
  if (f == 0.0 || !std::isfinite(f)) {
    ++w.f_zero;
    return;
  }
  const double e = std::log2(std::fabs(f));
  w.f_log2_min = std::min(w.f_log2_min, e);
  w.f_log2_max = std::max(w.f_log2_max, e);
}

// Fig. 5, one array of length k updated in place for descending i.
template <class T, bool W>
HPoint classic_point(int k, const Knots& kn, const Curve& c, int j, int mu,
                     SubdivisionWork& w) {
  using L = Lanes<T, W>;
  L p[kMaxOrder];
  const int base = mu - k + 1;
  for (int a = 0; a < k; ++a) {
    p[a] = L::from(c.points[(base + a) * c.stride]);
    if (c.factors) {
      p[a] = p[a].divided(load<T>(c.factors[(base + a) * c.stride]));
      w.divides += L::kLanes;
    }
  }
  for (int r = 1; r < k; ++r) {
    const T x = load<T>(kn.t[j + k - r]);
    for (int i = mu; i >= base + r; --i) {
      const int li = i - base;
      const T ti = load<T>(kn.tau[i]);
      const T tk = load<T>(kn.tau[i + k - r]);
      p[li] = L::affine(x - ti, p[li], tk - x, p[li - 1], tk - ti);
    }
    const long steps = k - r;
    w.adds += steps * (3 + L::kLanes);  // 3 knot differences + the lanes
    w.multiplies += steps * 2 * L::kLanes;
    w.divides += steps * L::kLanes;
  }
  return p[k - 1].to_hpoint(c.weight);
}

// Fig. 6 exactly: T1 = (t - tau_i) f_{i-1}, T2 = (tau' - t) f_i, R_i = T1 R_i + T2 R_{i-1},
// f_i = (tau' - tau_i) f_{i-1} f_i. R_i/f_i equals the classic P_i^[r+1]:
// (a f_{i-1} R_i + b f_i R_{i-1}) / (c f_{i-1} f_i) = (a R_i/f_i + b R_{i-1}/f_{i-1}) / c.
template <class T, bool W>
void modified_point(int k, const Knots& kn, const Curve& c, int j, int mu, bool postpone,
                    HPoint& out, double* out_f, SubdivisionWork& w) {
  using L = Lanes<T, W>;
  L R[kMaxOrder];
  T f[kMaxOrder];
  const int base = mu - k + 1;
  const bool track = w.track_factors;  // read once: stores to R and f may alias w
  for (int a = 0; a < k; ++a) {
    R[a] = L::from(c.points[(base + a) * c.stride]);
    f[a] = load<T>(c.factors ? c.factors[(base + a) * c.stride] : 1.0);
  }
  for (int r = 1; r < k; ++r) {
    const T x = load<T>(kn.t[j + k - r]);
    for (int i = mu; i >= base + r; --i) {
      const int li = i - base;
      const T ti = load<T>(kn.tau[i]);
      const T tk = load<T>(kn.tau[i + k - r]);
      const T T1 = (x - ti) * f[li - 1];
      const T T2 = (tk - x) * f[li];
      R[li] = L::combine(T1, R[li], T2, R[li - 1]);
      f[li] = (tk - ti) * f[li - 1] * f[li];
      if constexpr (std::is_same_v<T, double>) {
        // The fp64 reference's exponent adjustment (file comment); fp32 and fixed have none.
        if (!(f[li] >= kFactorLow && f[li] <= kFactorHigh)) {
          const int e = std::ilogb(f[li]);
          f[li] = std::ldexp(f[li], -e);
          R[li] = L{std::ldexp(R[li].x, -e), std::ldexp(R[li].y, -e),
                    std::ldexp(R[li].z, -e), W ? std::ldexp(R[li].w, -e) : 0.0};
          ++w.rescales;
        }
      }
      if (track) track_factor(store(f[li]), w);
    }
    const long steps = k - r;
    w.adds += steps * (3 + L::kLanes);              // 3 knot differences + the lanes
    w.multiplies += steps * (4 + 2 * L::kLanes);    // T1, T2, 2 per lane, 2 for f
  }
  if (postpone) {
    *out_f = store(f[k - 1]);
    out = R[k - 1].to_hpoint(*out_f);  // polynomial: R_w = 1 · f exactly
  } else {
    out = R[k - 1].divided(f[k - 1]).to_hpoint(c.weight);  // (*)
    w.divides += L::kLanes;
  }
}

// Runs the plan on one curve: d_{j0 + n} for every step n, written to sink[n].
template <class T, bool W>
void refine_curve(int k, const Knots& kn, const Curve& c, int j0, const std::vector<Step>& plan,
                  const SubdivisionOptions& options, const Sink& sink, SubdivisionWork& w) {
  const bool modified = options.oslo == OsloVariant::modified;
  const bool postpone = modified && options.postpone_division;
  for (std::size_t n = 0; n < plan.size(); ++n) {
    const Step& s = plan[n];
    const int j = j0 + static_cast<int>(n);
    HPoint& out = sink.points[static_cast<int>(n) * sink.stride];
    double* out_f = postpone ? &sink.factors[static_cast<int>(n) * sink.stride] : nullptr;
    if (s.copy >= 0) {
      ++w.copied_points;
      // Loaded into the format and stored back: a root point in double enters fp32 or
      // fixed here, like every computed one.
      const Lanes<T> p = Lanes<T>::from(c.points[s.copy * c.stride]);
      const double f = c.factors ? c.factors[s.copy * c.stride] : 1.0;
      if (postpone) {
        out = p.to_hpoint();
        *out_f = store(load<T>(f));
      } else if (c.factors) {
        out = p.divided(load<T>(f)).to_hpoint();  // the carried division, due now
        w.divides += 4;
      } else {
        out = p.to_hpoint();
      }
      continue;
    }
    ++w.new_points;
    if (modified) {
      modified_point<T, W>(k, kn, c, j, s.mu, postpone, out, out_f, w);
    } else {
      out = classic_point<T, W>(k, kn, c, j, s.mu, w);
    }
  }
}

void refine_curve_in(const ArithFormat& format, int k, const Knots& kn, const Curve& c,
                     int j0, const std::vector<Step>& plan, const SubdivisionOptions& options,
                     const Sink& sink, SubdivisionWork& w, bool polynomial = false) {
  with_number_type(format, [&](auto zero) {
    if (polynomial) {
      refine_curve<decltype(zero), false>(k, kn, c, j0, plan, options, sink, w);
    } else {
      refine_curve<decltype(zero), true>(k, kn, c, j0, plan, options, sink, w);
    }
  });
}

// The true weight of a polynomial patch (takes_polynomial_path): the common w, or 1 for a
// carried-factor patch whose w equal its factors.
double polynomial_weight(const RationalPatch& p) {
  return p.factors.empty() ? p.points[0].w : 1.0;
}

// Scratch of the hot path, reused across calls (no allocation in steady state).
struct Scratch {
  std::vector<double> knots;
  std::vector<Step> plan;
  std::vector<double> unit_tau, unit_t;  // FactorRemedy::unit_knots
  RationalPatch low_u, high_u;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// FactorRemedy::unit_knots: the affine map of the domain [tau_{k-1}, tau_count] onto
// [0, 1]. Knot differences, and so the Fig. 6 factors, then stay near 1 at every depth
// instead of shrinking as 2^-depth; R/f and the new points are unchanged in exact
// arithmetic (the Oslo triangle is invariant under an affine map of all knots).
void unit_interval(const std::vector<double>& knots, double a, double b,
                   std::vector<double>& out) {
  out.resize(knots.size());
  const double width = b - a;
  for (std::size_t i = 0; i < knots.size(); ++i) out[i] = (knots[i] - a) / width;
}

// Whether a Bézier bisection takes the polynomial path: already known (a half of a patch
// checked before: halves inherit it), or found by the bisection itself (kUnknown).
enum class PolyPath { unknown, yes, no };

PolyPath poly_path(bool polynomial) { return polynomial ? PolyPath::yes : PolyPath::no; }

bool bezier_bisect(const RationalPatch& in, bool along_u, RationalPatch* low,
                   RationalPatch* high, const SubdivisionOptions& options, PolyPath path,
                   SubdivisionWork& w);

// One bisecting unit along u (curves are the columns) or v (the rows).
void bisect(const RationalPatch& in, bool along_u, Half half, RationalPatch& out,
            const SubdivisionOptions& options, SubdivisionWork* work) {
  if (&in == &out) throw std::invalid_argument("bisect: input and output must differ");
  if (takes_bezier_path(in, options)) {
    SubdivisionWork local;
    bezier_bisect(in, along_u, half == Half::low ? &out : nullptr,
                  half == Half::high ? &out : nullptr, options, PolyPath::unknown,
                  work ? *work : local);
    return;
  }
  Scratch& sc = scratch();
  const int k = along_u ? in.order_u : in.order_v;
  const int count = along_u ? in.count_u : in.count_v;
  const std::vector<double>& tau = along_u ? in.knots_u : in.knots_v;
  int split = 0;
  bisection_knots_into(tau, k, count, sc.knots, &split);
  const std::vector<double>& t = sc.knots;
  const int total = static_cast<int>(t.size()) - k;
  const int j0 = half == Half::low ? 0 : split;
  const int j1 = half == Half::low ? split : total;
  plan_steps(k, tau, count, t, j0, j1, sc.plan);
  Knots kn{tau.data(), t.data()};
  if (uses_unit_knots(options.arith.remedy)) {
    const double a = tau[static_cast<std::size_t>(k) - 1];
    const double b = tau[static_cast<std::size_t>(count)];
    unit_interval(tau, a, b, sc.unit_tau);
    unit_interval(t, a, b, sc.unit_t);
    kn = Knots{sc.unit_tau.data(), sc.unit_t.data()};
  }

  const bool postpone = options.oslo == OsloVariant::modified && options.postpone_division;
  const int n_out = j1 - j0;
  out.order_u = in.order_u;
  out.order_v = in.order_v;
  out.count_u = along_u ? n_out : in.count_u;
  out.count_v = along_u ? in.count_v : n_out;
  // Low half: t up to and including the k copies of s; high half: from them on.
  (along_u ? out.knots_u : out.knots_v).assign(t.begin() + j0, t.begin() + j1 + k);
  if (along_u) {
    out.knots_v = in.knots_v;
  } else {
    out.knots_u = in.knots_u;
  }
  const std::size_t size = static_cast<std::size_t>(out.count_u) * out.count_v;
  out.points.resize(size);
  if (postpone) {
    out.factors.resize(size);
  } else {
    out.factors.clear();
  }

  SubdivisionWork local;
  SubdivisionWork& w = work ? *work : local;
  const int curves = along_u ? in.count_v : in.count_u;
  const bool polynomial = takes_polynomial_path(in, options);
  w.polynomial_path = polynomial;
  const double weight = polynomial ? polynomial_weight(in) : 1.0;
  for (int c = 0; c < curves; ++c) {
    const int in_start = along_u ? c : c * in.count_v;
    const int out_start = along_u ? c : c * out.count_v;
    const Curve curve{&in.points[static_cast<std::size_t>(in_start)],
                      in.factors.empty() ? nullptr : &in.factors[static_cast<std::size_t>(in_start)],
                      along_u ? in.count_v : 1, weight};
    const Sink sink{&out.points[static_cast<std::size_t>(out_start)],
                    postpone ? &out.factors[static_cast<std::size_t>(out_start)] : nullptr,
                    along_u ? out.count_v : 1};
    refine_curve_in(options.arith, k, kn, curve, j0, sc.plan, options, sink, w, polynomial);
  }
}

// Midpoint de Casteljau on one curve of k points: the triangle's left edge is the low
// half, its right edge the high half; both come from the same triangle. Returns whether
// every input w equals `c` (the polynomial test, made on the loads the triangle needs
// anyway). The lane-dependent work (adds, halvings) is counted by the caller.
// W = false (polynomial, weight c): (c + c) / 2 = c exactly, so the skipped w lane would
// have held c and the 3-lane result is bit-identical to the 4-lane one.
// K > 0: the order known at compile time (the chip's orders, 2..5, registers of 5 x 5
// points): the triangle unrolls and q stays in registers (perf: the generic loop was 16 %
// of a golden frame); K = 0 takes `order` at run time. The same operations in the same
// order either way, so the same bits.
template <class T, bool W, int K = 0>
bool casteljau_curve(int order, const HPoint* in, int in_stride, HPoint* low, HPoint* high,
                     int out_stride, double weight, double c, SubdivisionWork& w) {
  using L = Lanes<T, W>;
  const int k = K > 0 ? K : order;
  if (k < 1) return true;  // (orders are >= 2: tells the compiler q[0] is loaded)
  L q[K > 0 ? K : kMaxOrder];
  const T half = load<T>(0.5);
  bool same = true;
  for (int a = 0; a < k; ++a) {
    const HPoint& p = in[a * in_stride];
    same &= p.w == c;
    q[a] = L::from(p);
  }
  if (low) low[0] = q[0].to_hpoint(weight);
  if (high) high[(k - 1) * out_stride] = q[k - 1].to_hpoint(weight);
  for (int r = 1; r < k; ++r) {
    for (int i = 0; i < k - r; ++i) q[i] = L::midpoint(q[i], q[i + 1], half);
    if (low) low[r * out_stride] = q[0].to_hpoint(weight);
    if (high) high[(k - 1 - r) * out_stride] = q[k - 1 - r].to_hpoint(weight);
  }
  const long written = (low ? 1 : 0) + (high ? 1 : 0);
  w.copied_points += written;
  w.new_points += written * (k - 1);
  return same;
}

// casteljau_curve with the order as a compile-time constant for the chip's orders.
template <class T, bool W>
bool casteljau_curve_of(int k, const HPoint* in, int in_stride, HPoint* low, HPoint* high,
                        int out_stride, double weight, double c, SubdivisionWork& w) {
  switch (k) {
    case 2: return casteljau_curve<T, W, 2>(k, in, in_stride, low, high, out_stride, weight, c, w);
    case 3: return casteljau_curve<T, W, 3>(k, in, in_stride, low, high, out_stride, weight, c, w);
    case 4: return casteljau_curve<T, W, 4>(k, in, in_stride, low, high, out_stride, weight, c, w);
    case 5: return casteljau_curve<T, W, 5>(k, in, in_stride, low, high, out_stride, weight, c, w);
    default: return casteljau_curve<T, W>(k, in, in_stride, low, high, out_stride, weight, c, w);
  }
}

// out = in with the knots of [first, last) set to s, element by element into out's own
// buffer when the sizes match: vector assignment calls memmove, and the next loads of
// single knots wait for its wide stores (perf: ~10 % of a golden frame in the copies).
void copy_knots(const std::vector<double>& in, std::vector<double>& out, std::size_t first = 0,
                std::size_t last = 0, double s = 0.0) {
  if (out.size() != in.size()) out.resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) out[i] = i >= first && i < last ? s : in[i];
}

void bezier_half_shape(const RationalPatch& in, bool along_u, Half half, RationalPatch& out) {
  out.order_u = in.order_u;
  out.order_v = in.order_v;
  out.count_u = in.count_u;
  out.count_v = in.count_v;
  const std::vector<double>& split = along_u ? in.knots_u : in.knots_v;
  const std::size_t k = static_cast<std::size_t>(along_u ? in.order_u : in.order_v);
  const double s = 0.5 * (split.front() + split.back());
  // The low half's upper k knots become s, the high half's lower k.
  const std::size_t first = half == Half::low ? k : 0;
  copy_knots(in.knots_u, out.knots_u, along_u ? first : 0, along_u ? first + k : 0, s);
  copy_knots(in.knots_v, out.knots_v, along_u ? 0 : first, along_u ? 0 : first + k, s);
  out.points.resize(in.points.size());
  out.factors.clear();
}

// Bisects a Bézier patch along one axis into `low` and/or `high` (either may be null).
// Returns whether it took the polynomial path (takes_polynomial_path(in, options)).
bool bezier_bisect(const RationalPatch& in, bool along_u, RationalPatch* low,
                   RationalPatch* high, const SubdivisionOptions& options, PolyPath path,
                   SubdivisionWork& w) {
  if (!in.factors.empty()) {
    throw std::invalid_argument("bezier_subpatches_of: patch carries postponed factors");
  }
  if (&in == low || &in == high) {
    throw std::invalid_argument("bisect: input and output must differ");
  }
  if (low) bezier_half_shape(in, along_u, Half::low, *low);
  if (high) bezier_half_shape(in, along_u, Half::high, *high);
  const int k = along_u ? in.order_u : in.order_v;
  const int curves = along_u ? in.count_v : in.count_u;
  const int stride = along_u ? in.count_v : 1;
  const double c = in.points.empty() ? 1.0 : in.points[0].w;
  const auto run = [&](auto zero, auto four_lanes, double weight) {
    using T = decltype(zero);
    bool same = true;
    for (int j = 0; j < curves; ++j) {
      const std::size_t start = static_cast<std::size_t>(along_u ? j : j * in.count_v);
      HPoint* lo = low ? &low->points[start] : nullptr;
      HPoint* hi = high ? &high->points[start] : nullptr;
      same &= casteljau_curve_of<T, decltype(four_lanes)::value>(k, &in.points[start], stride,
                                                                  lo, hi, stride, weight, c, w);
    }
    return same;
  };
  // In fp64 the w lane of a polynomial curve (every w == c, c != 0 so the equality is bit
  // for bit) holds (c + c) / 2 = c exactly at every level unless c + c overflows: the
  // 4-lane kernel's output is then the 3-lane one bit for bit. It runs faster on the host:
  // with the w lane unused the compiler drops it and packs (x, y, z) across the lanes'
  // 16-byte pairs (shuffles and spills: perf, casteljau_curve<double, false> 1.5x the
  // 4-lane time). So fp64 runs the 4-lane kernel first and learns from its loads whether
  // the patch is polynomial (takes_polynomial_path of a Bézier patch without factors: the
  // switch on and every w == c), with no separate scan of the weights.
  const bool four_lane_w = c != 0.0 && std::isfinite(c + c);
  bool polynomial = path == PolyPath::yes;
  if (options.arith.format == NumberFormat::fp64 && path != PolyPath::no && four_lane_w) {
    const bool same = run(0.0, std::true_type{}, 1.0);
    if (path == PolyPath::unknown) {
      polynomial = options.skip_polynomial && !in.points.empty() && same;
    }
  } else {
    if (path == PolyPath::unknown) polynomial = takes_polynomial_path(in, options);
    with_number_type(options.arith, [&](auto zero) {
      if (polynomial) {
        run(zero, std::false_type{}, c);
      } else {
        run(zero, std::true_type{}, 1.0);
      }
    });
  }
  // The chip's lanes: three on the polynomial path (the w lane is skipped).
  const long lanes = polynomial ? Lanes<double, false>::kLanes : Lanes<double, true>::kLanes;
  const long steps = static_cast<long>(curves) * k * (k - 1) / 2;  // sum of k - r, r = 1..k-1
  w.adds += lanes * steps;
  w.halvings += lanes * steps;
  return polynomial;
}

void bezier_quadrants(const RationalPatch& patch, Quad& out, const SubdivisionOptions& options,
                      SubdivisionWork* work) {
  SubdivisionWork local;
  SubdivisionWork& w = work ? *work : local;
  Scratch& sc = scratch();
  // Halves of a polynomial patch are polynomial (same weight): one check for all three.
  const bool polynomial =
      bezier_bisect(patch, true, &sc.low_u, &sc.high_u, options, PolyPath::unknown, w);
  bezier_bisect(sc.low_u, false, &out[0], &out[1], options, poly_path(polynomial), w);
  bezier_bisect(sc.high_u, false, &out[2], &out[3], options, poly_path(polynomial), w);
  w.bezier_path = true;
  w.polynomial_path = polynomial;
}

}  // namespace

bool takes_bezier_path(const RationalPatch& patch, const SubdivisionOptions& options) {
  return options.skip_bezier && patch.factors.empty() && patch.is_bezier();
}

bool takes_polynomial_path(const RationalPatch& patch, const SubdivisionOptions& options) {
  if (!options.skip_polynomial || patch.points.empty()) return false;
  if (patch.factors.empty()) {
    const double c = patch.points[0].w;
    const bool postpone = options.oslo == OsloVariant::modified && options.postpone_division;
    // Postponed, the w lane would hold c·f: exact (and recognisable next level) for c = 1.
    if (postpone && c != 1.0 && !takes_bezier_path(patch, options)) return false;
    return all_weights_equal(patch.points, c);
  }
  for (std::size_t i = 0; i < patch.points.size(); ++i) {
    if (patch.points[i].w != patch.factors[i]) return false;
  }
  return true;
}

void oslo_refine(int order, const std::vector<double>& tau, const HPoint* points,
                 const double* factors, int stride, const std::vector<double>& t,
                 const SubdivisionOptions& options, std::vector<HPoint>& out,
                 std::vector<double>& out_f, SubdivisionWork* work) {
  const int count = static_cast<int>(tau.size()) - order;
  const int total = static_cast<int>(t.size()) - order;
  std::vector<Step>& plan = scratch().plan;
  plan_steps(order, tau, count, t, 0, total, plan);
  const bool postpone = options.oslo == OsloVariant::modified && options.postpone_division;
  out.resize(static_cast<std::size_t>(total));
  if (postpone) {
    out_f.resize(static_cast<std::size_t>(total));
  } else {
    out_f.clear();
  }
  SubdivisionWork local;
  std::vector<double>& unit_tau = scratch().unit_tau;
  std::vector<double>& unit_t = scratch().unit_t;
  Knots kn{tau.data(), t.data()};
  if (uses_unit_knots(options.arith.remedy)) {
    const double a = tau[static_cast<std::size_t>(order) - 1];
    const double b = tau[static_cast<std::size_t>(count)];
    unit_interval(tau, a, b, unit_tau);
    unit_interval(t, a, b, unit_t);
    kn = Knots{unit_tau.data(), unit_t.data()};
  }
  refine_curve_in(options.arith, order, kn, Curve{points, factors, stride}, 0, plan, options,
                  Sink{out.data(), postpone ? out_f.data() : nullptr, 1}, work ? *work : local);
}

void bisection_knots_into(const std::vector<double>& knots, int order, int count,
                          std::vector<double>& out, int* split_index) {
  const double s = 0.5 * (knots[static_cast<std::size_t>(order) - 1] +
                          knots[static_cast<std::size_t>(count)]);
  const auto range = std::equal_range(knots.begin(), knots.end(), s);
  const int insert = order - static_cast<int>(range.second - range.first);
  out.assign(knots.begin(), range.second);
  out.insert(out.end(), static_cast<std::size_t>(insert), s);
  out.insert(out.end(), range.second, knots.end());
  if (split_index) *split_index = static_cast<int>(range.first - knots.begin());
}

std::vector<double> bisection_knots(const std::vector<double>& knots, int order, int count,
                                    int* split_index) {
  std::vector<double> out;
  bisection_knots_into(knots, order, count, out, split_index);
  return out;
}

void bisect_u(const RationalPatch& in, Half half, RationalPatch& out,
              const SubdivisionOptions& options, SubdivisionWork* work) {
  bisect(in, true, half, out, options, work);
}

void bisect_v(const RationalPatch& in, Half half, RationalPatch& out,
              const SubdivisionOptions& options, SubdivisionWork* work) {
  bisect(in, false, half, out, options, work);
}

void subpatches_of(const RationalPatch& patch, Quad& out, const SubdivisionOptions& options,
                   SubdivisionWork* work) {
  if (takes_bezier_path(patch, options)) {
    bezier_quadrants(patch, out, options, work);
    return;
  }
  Scratch& sc = scratch();
  bisect_u(patch, Half::low, sc.low_u, options, work);
  const bool polynomial = work && work->polynomial_path;  // of `patch` (bisect sets it)
  bisect_u(patch, Half::high, sc.high_u, options, work);
  bisect_v(sc.low_u, Half::low, out[0], options, work);
  bisect_v(sc.low_u, Half::high, out[1], options, work);
  bisect_v(sc.high_u, Half::low, out[2], options, work);
  bisect_v(sc.high_u, Half::high, out[3], options, work);
  if (work) {
    work->bezier_path = false;
    work->polynomial_path = polynomial;
  }
}

void subpatch_of(const RationalPatch& patch, int digit, RationalPatch& out,
                 RationalPatch& scratch_patch, const SubdivisionOptions& options,
                 SubdivisionWork* work) {
  if (digit < 0 || digit > 3) throw std::invalid_argument("subpatch_of: digit outside 0..3");
  const Half hu = (digit & 2) ? Half::high : Half::low;
  const Half hv = (digit & 1) ? Half::high : Half::low;
  if (takes_bezier_path(patch, options)) {
    // As bisect_u then bisect_v, with one path check for both (the u half inherits the
    // Bézier and polynomial properties, as in bezier_quadrants).
    SubdivisionWork local;
    SubdivisionWork& w = work ? *work : local;
    const auto half_of = [](Half h, RationalPatch& p, Half want) {
      return h == want ? &p : nullptr;
    };
    const bool poly = bezier_bisect(patch, true, half_of(hu, scratch_patch, Half::low),
                                    half_of(hu, scratch_patch, Half::high), options,
                                    PolyPath::unknown, w);
    bezier_bisect(scratch_patch, false, half_of(hv, out, Half::low), half_of(hv, out, Half::high),
                  options, poly_path(poly), w);
    w.bezier_path = true;
    w.polynomial_path = poly;
    return;
  }
  bisect_u(patch, hu, scratch_patch, options, work);
  const bool polynomial = work && work->polynomial_path;  // of `patch` (bisect sets it)
  bisect_v(scratch_patch, hv, out, options, work);
  if (work) {
    work->bezier_path = false;
    work->polynomial_path = polynomial;
  }
}

void bezier_subpatches_of(const RationalPatch& patch, Quad& out, SubdivisionWork* work) {
  SubdivisionOptions options;
  options.skip_polynomial = false;  // the 4-lane reference of the fast path
  bezier_quadrants(patch, out, options, work);
}

void bisect_halves(const RationalPatch& in, bool along_u, RationalPatch* low,
                   RationalPatch* high, const SubdivisionOptions& options,
                   SubdivisionWork* work, const KernelPath* known) {
  if (known ? known->bezier : takes_bezier_path(in, options)) {
    SubdivisionWork local;
    SubdivisionWork& w = work ? *work : local;
    w.bezier_path = true;
    w.polynomial_path = bezier_bisect(in, along_u, low, high, options,
                                      known ? poly_path(known->polynomial) : PolyPath::unknown, w);
    return;
  }
  if (low) bisect(in, along_u, Half::low, *low, options, work);
  if (high) bisect(in, along_u, Half::high, *high, options, work);
}

void divide_factors(const RationalPatch& in, RationalPatch& out,
                    const SubdivisionOptions& options, SubdivisionWork* work) {
  if (&in == &out) throw std::invalid_argument("divide_factors: input and output must differ");
  out = in;
  out.factors.clear();
  if (in.factors.empty()) return;
  SubdivisionWork local;
  SubdivisionWork& w = work ? *work : local;
  with_number_type(options.arith, [&](auto zero) {
    using T = decltype(zero);
    for (std::size_t i = 0; i < in.points.size(); ++i) {
      out.points[i] = Lanes<T>::from(in.points[i]).divided(load<T>(in.factors[i])).to_hpoint();
    }
  });
  w.divides += 4L * static_cast<long>(in.points.size());
}

}  // namespace rbsim
