// Evaluation of a rational B-spline patch (paper §2, eq. 1) by 4-D de Boor (P5).
//
// Everything is computed on the homogeneous net: de Boor along v for the k rows that
// support the point, then de Boor along u on the results. The first derivative of a
// B-spline of order k falls out of the penultimate de Boor level,
//   C'(x) = (k-1) (P_mu^[k-1] - P_{mu-1}^[k-1]) / (tau_{mu+1} - tau_mu),
// (the two points are blossoms B(x..x, tau_{mu+1}) and B(x..x, tau_mu), and the blossom is
// affine in each argument), so one pass yields q, q_u, q_v and the mixed q_uv that the
// degenerate-normal limit needs.
#include "golden/evaluate.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>

namespace rbsim {

namespace {

using Row = std::array<HPoint, kMaxOrder>;

struct CurveValue {
  HPoint value;
  HPoint derivative;
};

// The weights of de Boor's triangle at parameter x: they depend on the knots, the span and
// x only, so the k rows of a patch share one set, and so do a value and its derivative
// (perf: the divisions of alpha were most of de_boor's time, recomputed per row).
struct DeBoorWeights {
  int order = 0;
  double alpha[kMaxOrder][kMaxOrder];       // level r, point i - base
  double one_minus[kMaxOrder][kMaxOrder];   // 1 - alpha
  double derivative_scale = 0.0;            // (order - 1) / (tau_{mu+1} - tau_mu)
};

void de_boor_weights(int order, const std::vector<double>& knots, int span, double x,
                     DeBoorWeights& w) {
  const int base = span - order + 1;
  w.order = order;
  const double h = knots[span + 1] - knots[span];
  w.derivative_scale = static_cast<double>(order - 1) / h;
  for (int r = 1; r < order; ++r) {
    for (int i = span; i >= base + r; --i) {
      const double lo = knots[i];
      const double hi = knots[i + order - r];
      const double alpha = (x - lo) / (hi - lo);
      w.alpha[r][i - base] = alpha;
      w.one_minus[r][i - base] = 1.0 - alpha;
    }
  }
}

// De Boor on the k points p[0..k-1] = P_{span-k+1..span} with the weights at x. Levels
// follow Fig. 5 with every new knot equal to x, one array of length k updated in place.
CurveValue de_boor(const DeBoorWeights& w, Row& p) {
  const int order = w.order;
  CurveValue result;
  for (int r = 1; r < order; ++r) {
    if (r == order - 1) result.derivative = w.derivative_scale * (p[order - 1] - p[order - 2]);
    for (int li = order - 1; li >= r; --li) {
      p[li] = w.alpha[r][li] * p[li] + w.one_minus[r][li] * p[li - 1];
    }
  }
  result.value = p[order - 1];
  return result;
}

struct Spans {
  double u, v;  // clamped parameters
  int su, sv;
};

Spans locate(const RationalPatch& patch, double u, double v) {
  Spans s;
  s.u = std::clamp(u, patch.u_min(), patch.u_max());
  s.v = std::clamp(v, patch.v_min(), patch.v_max());
  s.su = find_span(patch.knots_u, patch.order_u, patch.count_u, s.u);
  s.sv = find_span(patch.knots_v, patch.order_v, patch.count_v, s.v);
  return s;
}

// Loads the l true homogeneous points of row i that support span sv (points / factors:
// the carried factors of Fig. 6).
void load_row(const RationalPatch& patch, int i, int sv, Row& row) {
  const int l = patch.order_v;
  for (int b = 0; b < l; ++b) {
    const int j = sv - l + 1 + b;
    row[b] = patch.at(i, j);
    if (!patch.factors.empty()) row[b] /= patch.factor(i, j);
  }
}

struct Jet {
  HPoint q, qu, qv, quv;
};

Jet homogeneous_jet(const RationalPatch& patch, const Spans& s) {
  const int k = patch.order_u;
  Row values{}, dvs{}, row{};
  DeBoorWeights wv, wu;
  de_boor_weights(patch.order_v, patch.knots_v, s.sv, s.v, wv);
  de_boor_weights(k, patch.knots_u, s.su, s.u, wu);
  for (int a = 0; a < k; ++a) {
    load_row(patch, s.su - k + 1 + a, s.sv, row);
    const CurveValue c = de_boor(wv, row);
    values[a] = c.value;
    dvs[a] = c.derivative;
  }
  Jet jet;
  const CurveValue cu = de_boor(wu, values);
  const CurveValue cv = de_boor(wu, dvs);
  jet.q = cu.value;
  jet.qu = cu.derivative;
  jet.qv = cv.value;
  jet.quv = cv.derivative;
  return jet;
}

struct CartesianJet {
  Vec3 p, pu, pv, puv;
};

// Quotient rule on Q = q.xyz / q.w, and its mixed partial from differentiating
// w Q_v = q_v - Q w_v in u: w Q_uv = q_uv - Q_u w_v - Q_v w_u - Q w_uv.
CartesianJet cartesian_jet(const Jet& j) {
  const double w = j.q.w;
  CartesianJet c;
  c.p = Vec3(j.q) / w;
  c.pu = (Vec3(j.qu) - c.p * j.qu.w) / w;
  c.pv = (Vec3(j.qv) - c.p * j.qv.w) / w;
  c.puv = (Vec3(j.quv) - c.pu * j.qv.w - c.pv * j.qu.w - c.p * j.quv.w) / w;
  return c;
}

// Relative size below which a partial or a cross product counts as vanished. Rounding in
// a collapsed control row (e.g. sin/cos-built sphere poles) leaves |dv| near 1e-16 of
// the patch scale; a genuine tangent is many orders larger.
constexpr double kDegenerate = 1e-9;

bool usable(const Vec3& n, double scale) {
  const double len = glm::length(n);
  return std::isfinite(len) && len > scale;
}

// Bounding-box diagonal of the Cartesian control points supporting the point: the length
// scale that the partials (times a span width) are compared with.
double support_scale(const RationalPatch& patch, const Spans& s) {
  Vec3 lo(HUGE_VAL), hi(-HUGE_VAL);
  for (int i = s.su - patch.order_u + 1; i <= s.su; ++i) {
    for (int j = s.sv - patch.order_v + 1; j <= s.sv; ++j) {
      const Vec3 p = patch.cartesian(i, j);
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
  return glm::length(hi - lo);
}

// +1 when the inside of the domain lies towards larger t from t (t in the lower half).
double inward(double t, double lo, double hi) { return (t - lo <= hi - t) ? 1.0 : -1.0; }

}  // namespace

int find_span(const std::vector<double>& knots, int order, int count, double t) {
  const double lo = knots[order - 1];
  const double hi = knots[count];
  t = std::clamp(t, lo, hi);
  // Last knot <= t among knots[k-1 .. count-1]; strictly below knots[s+1] when t < hi.
  const auto first = knots.begin() + order;
  const auto last = knots.begin() + count;
  int s = static_cast<int>(std::upper_bound(first, last, t) - knots.begin()) - 1;
  // At t == hi the span found may be empty (knots[count-1] == hi); the domain is non-empty,
  // so step back to the last span of positive width.
  while (s > order - 1 && !(knots[s] < knots[s + 1])) --s;
  return s;
}

HPoint evaluate_homogeneous(const RationalPatch& patch, double u, double v) {
  const Spans s = locate(patch, u, v);
  const int k = patch.order_u;
  Row values{}, row{};
  DeBoorWeights wv, wu;
  de_boor_weights(patch.order_v, patch.knots_v, s.sv, s.v, wv);
  de_boor_weights(k, patch.knots_u, s.su, s.u, wu);
  for (int a = 0; a < k; ++a) {
    load_row(patch, s.su - k + 1 + a, s.sv, row);
    values[a] = de_boor(wv, row).value;
  }
  return de_boor(wu, values).value;
}

Vec3 evaluate_point(const RationalPatch& patch, double u, double v) {
  const HPoint q = evaluate_homogeneous(patch, u, v);
  return Vec3(q) / q.w;
}

SurfacePoint evaluate(const RationalPatch& patch, double u, double v) {
  const Spans s = locate(patch, u, v);
  const CartesianJet c = cartesian_jet(homogeneous_jet(patch, s));
  SurfacePoint out;
  out.position = c.p;
  out.du = c.pu;
  out.dv = c.pv;

  const double scale = support_scale(patch, s);
  const double hu = patch.knots_u[s.su + 1] - patch.knots_u[s.su];
  const double hv = patch.knots_v[s.sv + 1] - patch.knots_v[s.sv];
  const double len_u = glm::length(c.pu) * hu;  // lengths comparable with `scale`
  const double len_v = glm::length(c.pv) * hv;
  const Vec3 n = glm::cross(c.pu, c.pv);
  const bool du_gone = !(len_u > kDegenerate * scale);
  const bool dv_gone = !(len_v > kDegenerate * scale);
  if (!du_gone && !dv_gone && glm::length(n) > kDegenerate * glm::length(c.pu) * glm::length(c.pv)) {
    out.normal = n / glm::length(n);
    return out;
  }

  // Degenerate point. A collapsed control row makes dv vanish along a u-edge; just inside,
  // dv(u0 + h) = h Q_uv + O(h^2), so du x dv / |du x dv| -> sign(h) du x Q_uv (first
  // non-vanishing term of the Taylor expansion), which is the exact limit from inside.
  const double su = inward(s.u, patch.u_min(), patch.u_max());
  const double sv = inward(s.v, patch.v_min(), patch.v_max());
  Vec3 limit(0.0);
  const double second = kDegenerate * scale * scale;
  if (dv_gone && !du_gone) {
    limit = su * glm::cross(c.pu, c.puv) * (hu * hv);
  } else if (du_gone && !dv_gone) {
    limit = sv * glm::cross(c.puv, c.pv) * (hu * hv);
  }
  if (usable(limit, second)) {
    out.normal = glm::normalize(limit);
    return out;
  }

  // Both partials vanish or the second-order term is itself degenerate: take the cross
  // product of the partials a small step inside the domain, then the control net's quad.
  const double step = 1e-4;
  const double u_in = s.u + su * step * (patch.u_max() - patch.u_min());
  const double v_in = s.v + sv * step * (patch.v_max() - patch.v_min());
  const CartesianJet inside = cartesian_jet(homogeneous_jet(patch, locate(patch, u_in, v_in)));
  const Vec3 n_in = glm::cross(inside.pu, inside.pv);
  if (usable(n_in, 0.0)) {
    out.normal = glm::normalize(n_in);
    return out;
  }
  const int i0 = s.su - patch.order_u + 1, i1 = s.su;
  const int j0 = s.sv - patch.order_v + 1, j1 = s.sv;
  const Vec3 quad = glm::cross(patch.cartesian(i1, j1) - patch.cartesian(i0, j0),
                               patch.cartesian(i0, j1) - patch.cartesian(i1, j0));
  out.normal = usable(quad, 0.0) ? glm::normalize(quad) : Vec3(0.0, 0.0, 1.0);
  return out;
}

}  // namespace rbsim
