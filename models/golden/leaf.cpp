// The leaf step (leaf.h): Newton refinement and the leaf decided by the surface.
#include "golden/leaf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "golden/evaluate.h"

namespace rbsim {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Rounding floor of a residual, in ulps of the coordinates' magnitude: o + t·d and de Boor
// each round by a few ulps; 64 leaves room for rational nets' weight ratios.
constexpr double kFloorUlps = 64.0;

// A converged Newton solution is an exact ray-surface intersection, so it is accepted
// wherever it lies in the root domain, not only in the leaf's cell. Boxes are supersets of
// their subpatches (P4): a ray often enters a leaf box and crosses the surface in another
// cell (grazing rays: many cells away), and the box fallback's t_near, an underestimate,
// then wins `nearest` against the true hit. Measured on the accuracy testbench (depth 10,
// 1500 rays each): a cell-only rule (1e-9 slack) left 252 of 569 sphere hits, 380 of 453
// cylinder hits and 261 of 282 torus hits off by ~1e-3 of the scene size; the root-domain
// rule leaves none. The root domain matters because evaluate() clamps (u, v) to it.
constexpr double kSlack = 1e-9;

// Levenberg-Marquardt steps of the closest approach. The leaf's surface is nearly flat, so
// a crossing converges quadratically in a few; a tangency (silhouette) converges linearly,
// its distance falling about 4x a step, so 32 take a leaf-sized start below 1e-18 of it.
constexpr int kClosestIterations = 32;

double det3(const Vec3& a, const Vec3& b, const Vec3& c) { return glm::dot(a, glm::cross(b, c)); }

double length(const Vec3& x) { return std::sqrt(glm::dot(x, x)); }

double rounding_floor(const Ray& ray, double t, const Vec3& q) {
  return kFloorUlps * kEps * (length(ray.origin) + std::abs(t) * length(ray.direction) + length(q));
}

// The damped Gauss-Newton step (H + lambda·(diag H + mu))·x = -(g + H·x_fixed) over the
// free variables, the others held at their given x (moves onto a bound); Gaussian
// elimination with partial pivoting. False when singular.
bool solve_damped(const double (&h)[3][3], const double (&g)[3], const bool (&free)[3],
                  double lambda, double (&x)[3]) {
  int idx[3];
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    if (free[i]) idx[n++] = i;
  }
  if (n == 0) return false;
  const double mu = 1e-12 * (h[0][0] + h[1][1] + h[2][2]) + std::numeric_limits<double>::min();
  double a[3][4];
  for (int r = 0; r < n; ++r) {
    double rhs = -g[idx[r]];
    for (int c = 0; c < 3; ++c) {
      if (!free[c]) rhs -= h[idx[r]][c] * x[c];
    }
    for (int c = 0; c < n; ++c) a[r][c] = h[idx[r]][idx[c]];
    a[r][r] += lambda * (h[idx[r]][idx[r]] + mu);
    a[r][n] = rhs;
  }
  for (int c = 0; c < n; ++c) {
    int pivot = c;
    for (int r = c + 1; r < n; ++r) {
      if (std::abs(a[r][c]) > std::abs(a[pivot][c])) pivot = r;
    }
    if (!(std::abs(a[pivot][c]) > 0.0)) return false;
    if (pivot != c) {
      for (int k = 0; k <= n; ++k) std::swap(a[c][k], a[pivot][k]);
    }
    for (int r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k <= n; ++k) a[r][k] -= f * a[c][k];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    double s = a[r][n];
    for (int k = r + 1; k < n; ++k) s -= a[r][k] * x[idx[k]];
    x[idx[r]] = s / a[r][r];
  }
  return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
}

// A projected step from x within [lo, hi]: a variable the step would carry past a bound is
// moved onto it and held there, and the others are solved again (at most once per
// variable), so the step stays a descent direction of the linear model.
bool projected_step(const double (&h)[3][3], const double (&g)[3], const bool (&start_free)[3],
                    double lambda, const double (&x)[3], const double (&lo)[3],
                    const double (&hi)[3], double (&y)[3]) {
  bool free[3];
  double step[3];
  for (int i = 0; i < 3; ++i) {
    free[i] = start_free[i];
    step[i] = 0.0;
  }
  for (int pass = 0; pass < 3; ++pass) {
    if (!solve_damped(h, g, free, lambda, step)) return false;
    bool clamped = false;
    for (int i = 0; i < 3; ++i) {
      if (!free[i]) continue;
      const double target = std::clamp(x[i] + step[i], lo[i], hi[i]);
      if (target != x[i] + step[i]) {
        step[i] = target - x[i];
        free[i] = false;
        clamped = true;
      }
    }
    if (!clamped) break;
  }
  for (int i = 0; i < 3; ++i) y[i] = std::clamp(x[i] + step[i], lo[i], hi[i]);
  return true;
}

}  // namespace

double leaf_hit_tolerance(const IntersectParams& params, double leaf_diagonal, const Ray& ray,
                          double t, const Vec3& surface_point) {
  return std::max(params.newton_tolerance * leaf_diagonal,
                  rounding_floor(ray, t, surface_point));
}

bool refine_newton(const RationalPatch& root, const Ray& ray, const IntersectParams& params,
                   double leaf_u0, double leaf_u1, double leaf_v0, double leaf_v1,
                   PatchHit& hit) {
  // The domain Newton may move in: the root's, or (NewtonDomain::leaf) the leaf's cell.
  const bool in_leaf = params.newton_domain == NewtonDomain::leaf;
  const double lo_u = in_leaf ? leaf_u0 : root.u_min(), hi_u = in_leaf ? leaf_u1 : root.u_max();
  const double lo_v = in_leaf ? leaf_v0 : root.v_min(), hi_v = in_leaf ? leaf_v1 : root.v_max();
  const double slack_u = kSlack * (hi_u - lo_u);
  const double slack_v = kSlack * (hi_v - lo_v);
  const double diagonal = hit.leaf_box.diagonal();
  const double d_length = length(ray.direction);

  double t = hit.t, u = hit.u, v = hit.v;
  double step = std::numeric_limits<double>::infinity();  // how far the last step moved
  double last = step;                                     // the residual before it
  for (int it = 0; it <= params.newton_iterations; ++it) {
    const SurfacePoint sp = evaluate(root, u, v);
    const Vec3 f = ray.at(t) - sp.position;
    const double residual = length(f);
    const double bound = leaf_hit_tolerance(params, diagonal, ray, t, sp.position);
    // Within the bound, and either the step that got here was within it too (quadratic
    // convergence: the residual is now far below) or it made no progress (rounding noise).
    if (residual <= bound && (step <= bound || residual > 0.5 * last)) {
      if (!(t >= ray.t_min && t <= ray.t_max)) return false;
      hit.t = t;
      hit.u = u;
      hit.v = v;
      hit.newton_converged = true;
      return true;
    }
    if (it == params.newton_iterations) break;
    last = residual;
    // F(t, u, v) = o + t·d - Q(u, v); J = [d, -Q_u, -Q_v]; solve J·Δ = -F (Cramer).
    const Vec3 a = ray.direction, b = -sp.du, c = -sp.dv, r = -f;
    const double det = det3(a, b, c);
    const double norms = std::sqrt(glm::dot(a, a) * glm::dot(b, b) * glm::dot(c, c));
    if (!(std::abs(det) > 1e-12 * norms)) return false;  // singular or NaN
    const double dt = det3(r, b, c) / det;
    const double du = det3(a, r, c) / det;
    const double dv = det3(a, b, r) / det;
    t += dt;
    u += du;
    v += dv;
    step = std::max(std::abs(dt) * d_length, length(du * sp.du + dv * sp.dv));
    // evaluate() clamps to the root domain, so an iterate outside it would converge to a
    // wrong point (or not at all).
    if (!(u >= lo_u - slack_u && u <= hi_u + slack_u && v >= lo_v - slack_v &&
          v <= hi_v + slack_v) ||
        !std::isfinite(t)) {
      return false;
    }
  }
  return false;
}

bool closest_approach(const RationalPatch& root, const Ray& ray, const IntersectParams& params,
                      double leaf_u0, double leaf_u1, double leaf_v0, double leaf_v1,
                      PatchHit& hit) {
  const double diagonal = hit.leaf_box.diagonal();
  const double lo[3] = {ray.t_min, leaf_u0, leaf_v0};
  const double hi[3] = {ray.t_max, leaf_u1, leaf_v1};
  const Vec3& d = ray.direction;
  const double dd = glm::dot(d, d);
  double x[3] = {0.0, 0.5 * (leaf_u0 + leaf_u1), 0.5 * (leaf_v0 + leaf_v1)};
  SurfacePoint sp = evaluate(root, x[1], x[2]);
  x[0] = std::clamp(glm::dot(d, sp.position - ray.origin) / dd, lo[0], hi[0]);
  Vec3 f = ray.at(x[0]) - sp.position;
  double r = length(f);
  double lambda = 1e-6;
  for (int it = 0; it < kClosestIterations; ++it) {
    if (r <= leaf_hit_tolerance(params, diagonal, ray, x[0], sp.position)) break;
    // Gauss-Newton on |F|^2 with J = [d, -Q_u, -Q_v]; a variable at a bound that the
    // gradient pushes outward is held there (projected step).
    const Vec3 col[3] = {d, -sp.du, -sp.dv};
    double h[3][3], g[3];
    bool free[3];
    for (int i = 0; i < 3; ++i) {
      g[i] = glm::dot(col[i], f);
      for (int j = 0; j < 3; ++j) h[i][j] = glm::dot(col[i], col[j]);
      free[i] = !((x[i] <= lo[i] && g[i] > 0.0) || (x[i] >= hi[i] && g[i] < 0.0));
    }
    bool improved = false;
    double moved = 0.0;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      double y[3];
      SurfacePoint sq;
      Vec3 fy(0.0);
      double ry = r;
      if (projected_step(h, g, free, lambda, x, lo, hi, y)) {
        sq = evaluate(root, y[1], y[2]);
        fy = ray.at(y[0]) - sq.position;
        ry = length(fy);
      }
      if (!(ry < r)) {
        lambda *= 30.0;
        continue;
      }
      improved = true;
      moved = length(ray.at(y[0]) - ray.at(x[0])) + length(sq.position - sp.position);
      std::copy(y, y + 3, x);
      sp = sq;
      f = fy;
      r = ry;
      lambda = std::max(lambda * 0.1, 1e-12);
    }
    // No descent left, or steps below what doubles resolve: the closest approach is found.
    if (!improved || moved <= rounding_floor(ray, x[0], sp.position)) break;
  }
  if (!(r <= leaf_hit_tolerance(params, diagonal, ray, x[0], sp.position))) return false;
  hit.t = x[0];
  hit.u = x[1];
  hit.v = x[2];
  return true;
}

}  // namespace rbsim
