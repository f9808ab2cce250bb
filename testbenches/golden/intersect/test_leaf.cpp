// The leaf step at any depth: a generated multi-span net (a bicubic 16x16 B-spline graph
// z = f(x, y), far from the origin like the IGES lens) swept over max_depth 8..24 against
// an independent truth, a long-double root of z_ray(t) - f(x(t), y(t)) along the ray.
//
// x and y of the net are its Greville abscissae, so x(u) and y(v) are exactly linear
// (linear precision of B-splines) and the truth needs only f, evaluated here from the
// Cox-de Boor basis in long double (not the golden model's de Boor).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "depth_sweep.h"
#include "golden/evaluate.h"
#include "golden/intersect.h"
#include "golden/patch.h"
#include "ray_sampling.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

using testing::SweepTruth;

constexpr int kOrder = 4, kCount = 16;
// Placement and size of the net (the lens: about 2.5 in wide near x = -12.8, y = -2).
constexpr double kX0 = -12.8, kY0 = -2.0, kSide = 2.5, kAmplitude = 0.35;

// A clamped knot vector on [0, 1] with 13 spans of unequal length.
std::vector<double> spans_knots(unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<double> k(kOrder, 0.0);
  const int spans = kCount - kOrder + 1;
  for (int i = 1; i < spans; ++i) k.push_back((i + jitter(rng)) / spans);
  k.insert(k.end(), kOrder, 1.0);
  return k;
}

double greville(const std::vector<double>& knots, int i) {
  double s = 0.0;
  for (int r = 1; r < kOrder; ++r) s += knots[static_cast<std::size_t>(i + r)];
  return s / (kOrder - 1);
}

struct GraphNet {
  RationalPatch patch;
  std::vector<long double> z;  // z[i * kCount + j]
};

GraphNet graph_net() {
  GraphNet g;
  const std::vector<double> ku = spans_knots(3), kv = spans_knots(4);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> phase(0.0, 6.283185307179586);
  const double p1 = phase(rng), p2 = phase(rng), p3 = phase(rng);
  std::vector<std::vector<glm::dvec4>> pts(kCount, std::vector<glm::dvec4>(kCount));
  for (int i = 0; i < kCount; ++i) {
    for (int j = 0; j < kCount; ++j) {
      const double a = greville(ku, i), b = greville(kv, j);
      const double z = kAmplitude * (std::sin(5.0 * a + p1) * std::cos(4.0 * b + p2) +
                                     0.5 * std::sin(9.0 * (a + b) + p3));
      pts[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
          glm::dvec4(kX0 + kSide * a, kY0 + kSide * b, z, 1.0);
      g.z.push_back(z);
    }
  }
  g.patch = make_patch(kOrder, kOrder, ku, kv, pts);
  return g;
}

// Cox-de Boor basis N_{i,k}(t) of the clamped vector, all i, in long double.
std::vector<long double> basis(const std::vector<double>& knots, long double t) {
  const std::size_t n = knots.size() - 1;
  std::vector<long double> N(n, 0.0L);
  for (std::size_t i = 0; i < n; ++i) {
    const bool last = knots[i + 1] == knots.back() && knots[i] < knots[i + 1];
    if ((t >= knots[i] && t < knots[i + 1]) || (last && t == knots.back())) N[i] = 1.0L;
  }
  for (int k = 2; k <= kOrder; ++k) {
    for (std::size_t i = 0; i + k <= n; ++i) {
      long double left = 0.0L, right = 0.0L;
      const long double d1 = knots[i + k - 1] - knots[i], d2 = knots[i + k] - knots[i + 1];
      if (d1 > 0) left = (t - knots[i]) / d1 * N[i];
      if (d2 > 0) right = (knots[i + k] - t) / d2 * N[i + 1];
      N[i] = left + right;
    }
  }
  N.resize(kCount);
  return N;
}

long double graph_z(const GraphNet& g, long double u, long double v) {
  const auto bu = basis(g.patch.knots_u, u), bv = basis(g.patch.knots_v, v);
  long double z = 0.0L;
  for (int i = 0; i < kCount; ++i) {
    for (int j = 0; j < kCount; ++j) z += bu[i] * bv[j] * g.z[static_cast<std::size_t>(i * kCount + j)];
  }
  return z;
}

// The ray's height above the graph at t, with (u, v) of the point below it; false outside
// the domain.
bool height_above(const GraphNet& g, const Ray& ray, long double t, long double& h) {
  const long double x = ray.origin.x + t * ray.direction.x, y = ray.origin.y + t * ray.direction.y;
  const long double u = (x - kX0) / kSide, v = (y - kY0) / kSide;
  if (!(u >= 0.0L && u <= 1.0L && v >= 0.0L && v <= 1.0L)) return false;
  h = ray.origin.z + t * ray.direction.z - graph_z(g, u, v);
  return true;
}

// Nearest sign change of the height along the ray, bisected to long-double precision.
// Clear: the crossing is 1e-3 of the side inside the domain, the ray meets the graph's
// normal at more than ~3 degrees from tangent, and no sample before it comes within 1e-3
// of the side of the graph without crossing (a near-silhouette).
SweepTruth graph_truth(const GraphNet& g, const Ray& ray, double t_far) {
  constexpr int kSamples = 6000;
  SweepTruth tr;
  long double prev_h = 0.0L;
  bool have_prev = false;
  bool graze = false;
  long double prev_prev_abs = 1e30L;
  for (int s = 0; s <= kSamples; ++s) {
    const long double t = t_far * s / kSamples;
    long double h = 0.0L;
    if (!height_above(g, ray, t, h)) {
      have_prev = false;
      continue;
    }
    if (have_prev && (prev_h > 0) != (h > 0)) {
      long double lo = t - t_far / kSamples, hi = t;
      const bool lo_positive = prev_h > 0;
      for (int it = 0; it < 200; ++it) {
        const long double mid = 0.5L * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        long double hm = 0.0L;
        if (!height_above(g, ray, mid, hm)) break;
        ((hm > 0) == lo_positive ? lo : hi) = mid;
      }
      tr.hit = true;
      tr.t = static_cast<double>(0.5L * (lo + hi));
      break;
    }
    if (have_prev && std::fabs(static_cast<double>(prev_h)) <= 1e-3 * kSide &&
        std::fabs(static_cast<double>(prev_h)) <= prev_prev_abs &&
        std::fabs(static_cast<double>(prev_h)) <= std::fabs(static_cast<double>(h))) {
      graze = true;
    }
    prev_prev_abs = have_prev ? std::fabs(prev_h) : 1e30L;
    prev_h = h;
    have_prev = true;
  }
  if (!tr.hit || graze) return tr;
  const Vec3 p = ray.at(tr.t);
  const double u = (p.x - kX0) / kSide, v = (p.y - kY0) / kSide;
  constexpr double kIn = 1e-3;
  if (u < kIn || u > 1.0 - kIn || v < kIn || v > 1.0 - kIn) return tr;
  // Normal from central differences of f (1e-6 of the domain).
  const double e = 1e-6;
  const double fu = static_cast<double>(graph_z(g, u + e, v) - graph_z(g, u - e, v)) / (2 * e);
  const double fv = static_cast<double>(graph_z(g, u, v + e) - graph_z(g, u, v - e)) / (2 * e);
  const Vec3 n = glm::normalize(Vec3(-fu / kSide, -fv / kSide, 1.0));
  const double cosine = std::abs(glm::dot(n, glm::normalize(ray.direction)));
  tr.clear = cosine >= 0.05;
  return tr;
}

TEST(LeafDepth, GeneratedNetErrorDoesNotGrowWithDepth) {
  const GraphNet g = graph_net();
  const std::vector<RationalPatch> patches{g.patch};
  const Box box = testing::box_of_all(patches);
  const double size = box.diagonal();
  testing::RaySampler sampler(box, 17, 0.05);
  std::vector<Ray> rays;
  std::vector<SweepTruth> truth;
  long clear = 0;
  for (int r = 0; r < 800; ++r) {
    rays.push_back(sampler.next());
    // Origins are 2 diagonals from the centre: past t = 4 / |d|·size·... the ray has left.
    const double t_far = 4.0 * size / std::sqrt(glm::dot(rays.back().direction, rays.back().direction));
    truth.push_back(graph_truth(g, rays.back(), t_far));
    clear += truth.back().clear;
  }
  auto distance = [&](const Vec3& p, std::size_t, double u, double v) {
    const Vec3 q(kX0 + kSide * u, kY0 + kSide * v, static_cast<double>(graph_z(g, u, v)));
    return glm::length(p - q);
  };
  const std::string table =
      testing::expect_exact_at_any_depth(patches, rays, truth, size, distance, 8, 24, 1);
  std::printf("generated 16x16 bicubic net, 800 rays (%ld clearly hit), nearest, newton:\n%s",
              clear, table.c_str());
  EXPECT_GT(clear, 300);
}

// Secondary rays from the tea set's surfaces, as the renderer spawns them: from a surface
// point moved off along the normal by render.ray_epsilon (1e-5) times the scene diagonal
// plus render.leaf_offset times the leaf size, towards the side it was moved to (at least
// ~17 degrees off the tangent plane). The origin's own leaf box may still hold it; Newton
// from there converges behind the origin (t < 0), and the leaf must then be a miss, not the
// box's t_near: no hit on the origin's patch within 10 offsets of its surface point (a
// neighbour across a crease may be hit: the teaspoon's rim). Without the offset's leaf
// term the box estimate hits itself; the newton leaf still does not.
TEST(LeafSelfHit, SecondaryRaysFromTheTeaSetFindNoSelfHit) {
  const std::vector<std::pair<std::string, std::vector<RationalPatch>>> pieces = {
      {"teapot", teapot()}, {"teacup", teacup()}, {"teaspoon", teaspoon()}};
  constexpr int kDepth = 12;
  for (const auto& [name, patches] : pieces) {
    const double diagonal = testing::box_of_all(patches).diagonal();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (const double leaf_offset : {2.0, 0.0}) {
      int self_newton = 0, self_box = 0, rays = 0;
      std::int64_t rejections = 0;
      for (int r = 0; r < 600; ++r) {
        const int index = static_cast<int>(rng() % patches.size());
        const RationalPatch& patch = patches[static_cast<std::size_t>(index)];
        const double u = patch.u_min() + unit(rng) * (patch.u_max() - patch.u_min());
        const double v = patch.v_min() + unit(rng) * (patch.v_max() - patch.v_min());
        const SurfacePoint sp = evaluate(patch, u, v);
        const Vec3 n = rng() % 2 == 0 ? sp.normal : -sp.normal;  // either side
        const double offset =
            1e-5 * diagonal + leaf_offset * std::ldexp(box_of(patch).diagonal(), -kDepth);
        Vec3 w;
        do {
          w = glm::normalize(Vec3(normal(rng), normal(rng), normal(rng)));
        } while (glm::dot(w, n) < 0.3);
        Ray ray;
        ray.origin = sp.position + offset * n;
        ray.direction = w;
        ++rays;
        for (const LeafEstimate leaf : {LeafEstimate::newton, LeafEstimate::box}) {
          IntersectParams params;
          params.max_depth = kDepth;
          params.leaf = leaf;
          RayCounters c;
          int hit_patch = -1;
          const PatchHit h = testing::nearest_over(patches, ray, params, c, &hit_patch);
          const bool self = h.hit && hit_patch == index &&
                            glm::length(ray.at(h.t) - sp.position) <= 10.0 * offset;
          (leaf == LeafEstimate::newton ? self_newton : self_box) += self;
          if (leaf == LeafEstimate::newton) rejections += c.newton_rejections;
        }
      }
      std::printf("%s, leaf_offset %g: %d secondary rays, self-hits newton %d, box %d; "
                  "newton_rejections %lld\n",
                  name.c_str(), leaf_offset, rays, self_newton, self_box,
                  static_cast<long long>(rejections));
      EXPECT_EQ(self_newton, 0) << name << " leaf_offset " << leaf_offset;
      if (leaf_offset == 0.0) {
        EXPECT_GT(self_box, 0) << name;  // the box estimate needs the leaf term
      }
    }
  }
}

}  // namespace
}  // namespace rbsim
