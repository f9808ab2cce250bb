// Rational B-spline patch: construction helpers and validation (paper §2, eq. 1).
//
// validate() is the gate in front of every model: the chip (Fig. 3) assumes clamped,
// non-decreasing knots, a non-empty domain and positive weights (P3: the homogeneous
// division by w must never see zero or a sign change), so bad data is rejected here with
// a message that names the offending field rather than producing garbage downstream.
#include "golden/patch.h"

#include <cmath>
#include <sstream>
#include <string>

namespace rbsim {

namespace {

[[noreturn]] void fail(const std::string& message) { throw GeometryError(message); }

bool finite(double x) { return std::isfinite(x); }

// Knot-vector checks shared by u and v; `name` is "knots_u" or "knots_v".
void validate_knots(const std::vector<double>& knots, int order, int count,
                    const char* name) {
  const std::size_t expected = static_cast<std::size_t>(count) + order;
  if (knots.size() != expected) {
    std::ostringstream s;
    s << name << ": length " << knots.size() << ", expected " << expected << " (count "
      << count << " + order " << order << ")";
    fail(s.str());
  }
  for (std::size_t i = 0; i < knots.size(); ++i) {
    if (!finite(knots[i])) {
      std::ostringstream s;
      s << name << ": knot " << i << " is not finite (" << knots[i] << ")";
      fail(s.str());
    }
  }
  for (std::size_t i = 1; i < knots.size(); ++i) {
    if (knots[i] < knots[i - 1]) {
      std::ostringstream s;
      s << name << ": decreasing at index " << i << " (" << knots[i - 1] << " > "
        << knots[i] << ")";
      fail(s.str());
    }
  }
  // A run longer than the order gives a basis function with empty support (and, inside the
  // domain, a discontinuity the subdivision of Fig. 6 cannot represent).
  std::size_t run_start = 0;
  for (std::size_t i = 1; i <= knots.size(); ++i) {
    if (i == knots.size() || knots[i] != knots[run_start]) {
      const std::size_t multiplicity = i - run_start;
      if (multiplicity > static_cast<std::size_t>(order)) {
        std::ostringstream s;
        s << name << ": knot " << knots[run_start] << " at index " << run_start
          << " has multiplicity " << multiplicity << ", above the order " << order;
        fail(s.str());
      }
      run_start = i;
    }
  }
  const double lo = knots[static_cast<std::size_t>(order) - 1];
  const double hi = knots[static_cast<std::size_t>(count)];
  if (!(lo < hi)) {
    std::ostringstream s;
    s << name << ": empty domain [" << lo << ", " << hi << "]";
    fail(s.str());
  }
}

void validate_order(int order, int count, const char* axis) {
  if (order < kMinOrder || order > kMaxOrder) {
    std::ostringstream s;
    s << "order_" << axis << " " << order << " outside [" << kMinOrder << ", " << kMaxOrder
      << "]";
    fail(s.str());
  }
  if (count < order) {
    std::ostringstream s;
    s << "count_" << axis << " " << count << " is below order_" << axis << " " << order;
    fail(s.str());
  }
}

// Bit-for-bit equality would call a polynomial patch rational after one subdivision step
// (α·1 + (1-α)·1 need not round to 1), so weights count as equal within this ratio.
constexpr double kWeightEqualityTolerance = 1e-12;

bool clamped_single_span(const std::vector<double>& knots, int order, int count) {
  if (order != count || knots.size() != static_cast<std::size_t>(2 * order)) return false;
  for (int i = 1; i < order; ++i) {
    if (knots[static_cast<std::size_t>(i)] != knots[0]) return false;
    if (knots[static_cast<std::size_t>(order + i)] != knots[static_cast<std::size_t>(order)])
      return false;
  }
  return true;
}

}  // namespace

bool RationalPatch::is_bezier() const {
  return clamped_single_span(knots_u, order_u, count_u) &&
         clamped_single_span(knots_v, order_v, count_v);
}

bool RationalPatch::is_polynomial() const {
  if (points.empty()) return true;
  const double w0 = points[0].w / factor(0, 0);
  for (int i = 0; i < count_u; ++i) {
    for (int j = 0; j < count_v; ++j) {
      const double w = at(i, j).w / factor(i, j);
      if (std::abs(w - w0) > kWeightEqualityTolerance * std::abs(w0)) return false;
    }
  }
  return true;
}

RationalPatch make_patch(int order_u, int order_v, std::vector<double> knots_u,
                         std::vector<double> knots_v,
                         const std::vector<std::vector<glm::dvec4>>& points_xyzw) {
  RationalPatch patch;
  patch.order_u = order_u;
  patch.order_v = order_v;
  patch.count_u = static_cast<int>(points_xyzw.size());
  patch.count_v = points_xyzw.empty() ? 0 : static_cast<int>(points_xyzw[0].size());
  patch.knots_u = std::move(knots_u);
  patch.knots_v = std::move(knots_v);
  patch.points.reserve(static_cast<std::size_t>(patch.count_u) * patch.count_v);
  for (std::size_t i = 0; i < points_xyzw.size(); ++i) {
    if (points_xyzw[i].size() != static_cast<std::size_t>(patch.count_v)) {
      std::ostringstream s;
      s << "points: row " << i << " has " << points_xyzw[i].size() << " points, expected "
        << patch.count_v;
      fail(s.str());
    }
    for (const glm::dvec4& p : points_xyzw[i]) {
      // P3: p = w·(P, 1).
      patch.points.emplace_back(p.w * p.x, p.w * p.y, p.w * p.z, p.w);
    }
  }
  validate(patch);
  return patch;
}

std::vector<double> clamped_uniform_knots(int count, int order) {
  if (order < 1 || count < order) {
    std::ostringstream s;
    s << "clamped_uniform_knots: count " << count << " is below order " << order;
    fail(s.str());
  }
  std::vector<double> knots;
  knots.reserve(static_cast<std::size_t>(count) + order);
  const int spans = count - order + 1;
  for (int i = 0; i < order; ++i) knots.push_back(0.0);
  for (int i = 1; i < spans; ++i) knots.push_back(static_cast<double>(i) / spans);
  for (int i = 0; i < order; ++i) knots.push_back(1.0);
  return knots;
}

std::vector<double> bezier_knots(int order) { return clamped_uniform_knots(order, order); }

void validate(const RationalPatch& patch) {
  validate_order(patch.order_u, patch.count_u, "u");
  validate_order(patch.order_v, patch.count_v, "v");
  const std::size_t expected = static_cast<std::size_t>(patch.count_u) * patch.count_v;
  if (patch.points.size() != expected) {
    std::ostringstream s;
    s << "points: size " << patch.points.size() << ", expected " << expected << " (count_u "
      << patch.count_u << " x count_v " << patch.count_v << ")";
    fail(s.str());
  }
  validate_knots(patch.knots_u, patch.order_u, patch.count_u, "knots_u");
  validate_knots(patch.knots_v, patch.order_v, patch.count_v, "knots_v");
  if (!patch.factors.empty()) {
    if (patch.factors.size() != expected) {
      std::ostringstream s;
      s << "factors: size " << patch.factors.size() << ", expected " << expected
        << " (or empty)";
      fail(s.str());
    }
    for (std::size_t x = 0; x < patch.factors.size(); ++x) {
      const double f = patch.factors[x];
      if (!finite(f) || f <= 0.0) {
        std::ostringstream s;
        s << "factors: control point (" << x / patch.count_v << ", " << x % patch.count_v
          << ") has factor " << f << ", expected finite and > 0";
        fail(s.str());
      }
    }
  }
  for (int i = 0; i < patch.count_u; ++i) {
    for (int j = 0; j < patch.count_v; ++j) {
      const HPoint& p = patch.at(i, j);
      if (!finite(p.w) || p.w <= 0.0) {
        std::ostringstream s;
        s << "weight of control point (" << i << ", " << j << ") is " << p.w
          << ", expected finite and > 0";
        fail(s.str());
      }
      if (!finite(p.x) || !finite(p.y) || !finite(p.z)) {
        std::ostringstream s;
        s << "control point (" << i << ", " << j << ") has a non-finite coordinate (" << p.x
          << ", " << p.y << ", " << p.z << ")";
        fail(s.str());
      }
    }
  }
}

}  // namespace rbsim
