// Random rational B-spline patches for the evaluation and subdivision tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "golden/patch.h"

namespace rbsim::testing {

enum class KnotKind { clamped, unclamped, repeated };

inline const char* name(KnotKind kind) {
  switch (kind) {
    case KnotKind::clamped: return "clamped";
    case KnotKind::unclamped: return "unclamped";
    case KnotKind::repeated: return "repeated";
  }
  return "?";
}

// count + order non-decreasing knots. clamped: order-fold ends on [0, 1] with random interior
// knots; unclamped: every knot distinct and random (the domain is knots[k-1]..knots[count]);
// repeated: clamped, with interior knots of multiplicity up to order - 1.
inline std::vector<double> random_knots(std::mt19937_64& rng, int count, int order,
                                        KnotKind kind) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> knots;
  if (kind == KnotKind::unclamped) {
    // Jittered uniform spacing (spans 0.4..1.6 of the mean), as real unclamped and periodic
    // B-splines have. Fully random knots can leave a domain 1/100 of the knot range, where
    // the control points are extrapolated blossoms whose rounding is amplified far beyond
    // 1e-12 whatever the algorithm.
    for (int i = 0; i < count + order; ++i) {
      knots.push_back((i + 0.6 * (unit(rng) - 0.5)) / (count + order) * 3.0 - 1.0);
    }
    return knots;
  }
  knots.assign(static_cast<std::size_t>(order), 0.0);
  std::vector<double> interior;
  while (static_cast<int>(interior.size()) < count - order) {
    const double x = 0.02 + 0.96 * unit(rng);
    int copies = 1;
    if (kind == KnotKind::repeated) {
      copies = 1 + static_cast<int>(rng() % static_cast<unsigned>(order - 1));
    }
    copies = std::min(copies, count - order - static_cast<int>(interior.size()));
    interior.insert(interior.end(), static_cast<std::size_t>(copies), x);
  }
  std::sort(interior.begin(), interior.end());
  knots.insert(knots.end(), interior.begin(), interior.end());
  knots.insert(knots.end(), static_cast<std::size_t>(order), 1.0);
  return knots;
}

// Random patch: Cartesian points in [-1, 1]^3, weights in [0.1, 10] (log-uniform).
inline RationalPatch random_patch(std::mt19937_64& rng, int k, int l, KnotKind kind,
                                  int extra_u, int extra_v, bool rational = true) {
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  std::uniform_real_distribution<double> log_w(std::log(0.1), std::log(10.0));
  RationalPatch p;
  p.order_u = k;
  p.order_v = l;
  p.count_u = k + extra_u;
  p.count_v = l + extra_v;
  p.knots_u = random_knots(rng, p.count_u, k, kind);
  p.knots_v = random_knots(rng, p.count_v, l, kind);
  for (int i = 0; i < p.count_u * p.count_v; ++i) {
    const double w = rational ? std::exp(log_w(rng)) : 1.0;
    const double x = coord(rng), y = coord(rng), z = coord(rng);
    p.points.emplace_back(w * x, w * y, w * z, w);
  }
  return p;
}

// Bounding-box diagonal of the Cartesian control points: the patch size tolerances scale
// with.
inline double patch_size(const RationalPatch& p) {
  Vec3 lo(HUGE_VAL), hi(-HUGE_VAL);
  for (int i = 0; i < p.count_u; ++i) {
    for (int j = 0; j < p.count_v; ++j) {
      lo = glm::min(lo, p.cartesian(i, j));
      hi = glm::max(hi, p.cartesian(i, j));
    }
  }
  return glm::length(hi - lo);
}

}  // namespace rbsim::testing
