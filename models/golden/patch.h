// Rational tensor-product B-spline patch in homogeneous coordinates (paper §2, eq. 1).
//
// A control point is stored as p = w·(P, 1) (P3: the w component is the weight). The
// surface is q(u,v) = Σ p_ij N_ik(u) N_jl(v) and its Cartesian image Q = q / q^w. All
// methods that work coordinate-wise on 3-D B-splines work on the 4-D homogeneous net (P5),
// which is what the subdivision kernels rely on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace rbsim {

using Vec3 = glm::dvec3;
using HPoint = glm::dvec4;  // homogeneous control point (w·x, w·y, w·z, w)

// Orders accepted by validation. The paper's chip targets k <= 5; the golden model goes
// further because CAD data (e.g. the IGES torus of degree 12) needs it.
inline constexpr int kMinOrder = 2;
inline constexpr int kMaxOrder = 16;

// Thrown for geometry that must not reach the chip (bad knots, weights, coordinates).
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RationalPatch {
  int order_u = 0;  // k: order (degree + 1) along u
  int order_v = 0;  // l: order along v
  int count_u = 0;  // m + 1 control points along u
  int count_v = 0;  // n + 1 control points along v
  std::vector<double> knots_u;  // count_u + order_u values, non-decreasing
  std::vector<double> knots_v;  // count_v + order_v values
  // Homogeneous control points, index i * count_v + j (i along u, j along v).
  std::vector<HPoint> points;
  // Postponed-division factors of the modified Oslo algorithm (Fig. 6): the true
  // homogeneous point is points[x] / factors[x]. Empty means all ones.
  std::vector<double> factors;

  HPoint& at(int i, int j) { return points[static_cast<std::size_t>(i) * count_v + j]; }
  const HPoint& at(int i, int j) const {
    return points[static_cast<std::size_t>(i) * count_v + j];
  }
  double factor(int i, int j) const {
    return factors.empty() ? 1.0 : factors[static_cast<std::size_t>(i) * count_v + j];
  }

  // Parameter domain [u0, u1] x [v0, v1]: knots_u[order_u-1] .. knots_u[count_u].
  double u_min() const { return knots_u[order_u - 1]; }
  double u_max() const { return knots_u[count_u]; }
  double v_min() const { return knots_v[order_v - 1]; }
  double v_max() const { return knots_v[count_v]; }

  // Cartesian control point P_ij = p_ij.xyz / p_ij.w (f cancels: (R/f).xyz/(R/f).w).
  Vec3 cartesian(int i, int j) const {
    const HPoint& p = at(i, j);
    return Vec3(p.x / p.w, p.y / p.w, p.z / p.w);
  }

  // True when every knot vector is a single Bézier span (order == count, clamped).
  bool is_bezier() const;
  // True when every weight is equal (the patch is polynomial after scaling).
  bool is_polynomial() const;
};

// The bits of x: the weight scans below and box_of's unit-weight pass compare weights by
// their bits (no branch per point).
inline std::uint64_t bits_of(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// True when every point's w == c (skip.polynomial's weight scans: takes_polynomial_path,
// box_divides). For c neither zero nor NaN, w == c exactly when the bits are equal, so the
// scan ORs the bits' differences, four points per step: no branch per point (about twice
// as fast as the compare-and-branch loop on the 16-point patches of the hot path).
inline bool all_weights_equal(const std::vector<HPoint>& points, double c) {
  const std::size_t n = points.size();
  if (c == 0.0 || c != c) {
    for (const HPoint& p : points) {
      if (p.w != c) return false;
    }
    return true;
  }
  const std::uint64_t cb = bits_of(c);
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const std::uint64_t diff = (bits_of(points[i].w) ^ cb) | (bits_of(points[i + 1].w) ^ cb) |
                               (bits_of(points[i + 2].w) ^ cb) | (bits_of(points[i + 3].w) ^ cb);
    if (diff != 0) return false;
  }
  for (; i < n; ++i) {
    if (bits_of(points[i].w) != cb) return false;
  }
  return true;
}

// Builds a patch from Cartesian points and weights: points_xyzw[i][j] = (x, y, z, w).
// Throws GeometryError (see validate) on bad input.
RationalPatch make_patch(int order_u, int order_v, std::vector<double> knots_u,
                         std::vector<double> knots_v,
                         const std::vector<std::vector<glm::dvec4>>& points_xyzw);

// Clamped uniform knot vector for `count` control points of order `order` on [0, 1].
std::vector<double> clamped_uniform_knots(int count, int order);
// Bézier knot vector: `order` zeros then `order` ones.
std::vector<double> bezier_knots(int order);

// Checks orders, knot-vector lengths, monotonicity, multiplicity <= order, a non-empty
// domain, finite coordinates and finite positive weights. Throws GeometryError naming the
// problem (e.g. "knots_u: length 7, expected 8 (count 4 + order 4)").
void validate(const RationalPatch& patch);

}  // namespace rbsim
