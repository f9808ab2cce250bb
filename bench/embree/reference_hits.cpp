// Ground truth for scenes without a closed form (the tea set, the default scene): the
// golden model at depth 24 with Newton seeds each hit, then Newton on o + t·d = Q(u, v)
// in long double (homogeneous de Boor, eq. 1, evaluated in long double) polishes it.
//
//   reference_hits SCENE.yaml RAYS.csv OUT.csv
//
// Output: the `rbsim rays` CSV (rays_csv.h); counters are those of the seeding query.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "golden/evaluate.h"
#include "scene/output_file.h"
#include "scene/query.h"
#include "scene/rays_csv.h"
#include "scene/scene.h"

namespace {

using LD = long double;

struct LPoint {
  LD p[4] = {0, 0, 0, 0};
};

// de Boor in one parameter over `count` homogeneous points (stride apart), long double.
LPoint de_boor(const std::vector<double>& knots, int order, int count, const LPoint* pts,
               int stride, LD t) {
  const int span = rbsim::find_span(knots, order, count, static_cast<double>(t));
  std::vector<LPoint> d(static_cast<std::size_t>(order));
  for (int j = 0; j < order; ++j) d[static_cast<std::size_t>(j)] = pts[(span - order + 1 + j) * stride];
  for (int r = 1; r < order; ++r) {
    for (int j = order - 1; j >= r; --j) {
      const int i = span - order + 1 + j;
      const LD a = (t - knots[static_cast<std::size_t>(i)]) /
                   (static_cast<LD>(knots[static_cast<std::size_t>(i + order - r)]) - knots[static_cast<std::size_t>(i)]);
      for (int c = 0; c < 4; ++c) {
        d[static_cast<std::size_t>(j)].p[c] =
            (1 - a) * d[static_cast<std::size_t>(j - 1)].p[c] + a * d[static_cast<std::size_t>(j)].p[c];
      }
    }
  }
  return d[static_cast<std::size_t>(order - 1)];
}

void eval(const rbsim::RationalPatch& patch, LD u, LD v, LD out[3]) {
  std::vector<LPoint> col(static_cast<std::size_t>(patch.count_u)), net(patch.points.size());
  for (std::size_t k = 0; k < patch.points.size(); ++k) {
    const rbsim::HPoint& q = patch.points[k];
    net[k] = LPoint{{q.x, q.y, q.z, q.w}};
  }
  for (int i = 0; i < patch.count_u; ++i) {
    col[static_cast<std::size_t>(i)] =
        de_boor(patch.knots_v, patch.order_v, patch.count_v, &net[static_cast<std::size_t>(i) * patch.count_v], 1, v);
  }
  const LPoint q = de_boor(patch.knots_u, patch.order_u, patch.count_u, col.data(), 1, u);
  for (int c = 0; c < 3; ++c) out[c] = q.p[c] / q.p[3];
}

// Newton on F(t, u, v) = o + t d - Q(u, v) with a central-difference Jacobian in long
// double (step 1e-7 of the domain: truncation ~1e-14, well below the double answer's ulp).
bool polish(const rbsim::RationalPatch& patch, const rbsim::Ray& ray, rbsim::SceneHit& h) {
  LD t = h.t, u = h.u, v = h.v;
  const LD du = 1e-7L * (patch.u_max() - patch.u_min()), dv = 1e-7L * (patch.v_max() - patch.v_min());
  for (int it = 0; it < 20; ++it) {
    LD q[3], qu0[3], qu1[3], qv0[3], qv1[3];
    eval(patch, u, v, q);
    eval(patch, u - du, v, qu0);
    eval(patch, u + du, v, qu1);
    eval(patch, u, v - dv, qv0);
    eval(patch, u, v + dv, qv1);
    LD f[3], J[3][3];
    const LD o[3] = {ray.origin.x, ray.origin.y, ray.origin.z};
    const LD d[3] = {ray.direction.x, ray.direction.y, ray.direction.z};
    for (int c = 0; c < 3; ++c) {
      f[c] = o[c] + t * d[c] - q[c];
      J[c][0] = d[c];
      J[c][1] = -(qu1[c] - qu0[c]) / (2 * du);
      J[c][2] = -(qv1[c] - qv0[c]) / (2 * dv);
    }
    const LD det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                   J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                   J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    if (det == 0) return false;
    LD x[3];
    for (int k = 0; k < 3; ++k) {  // Cramer's rule
      LD m[3][3];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[r][c] = c == k ? f[r] : J[r][c];
      x[k] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
              m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
              m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) / det;
    }
    t -= x[0];
    u -= x[1];
    v -= x[2];
    if (u < patch.u_min() || u > patch.u_max() || v < patch.v_min() || v > patch.v_max()) return false;
    if (std::fabs(x[0]) <= 1e-18L * (1 + std::fabs(t))) break;
  }
  h.t = static_cast<double>(t);
  h.u = static_cast<double>(u);
  h.v = static_cast<double>(v);
  h.point = ray.at(h.t);
  h.normal = rbsim::evaluate(patch, h.u, h.v).normal;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: reference_hits SCENE.yaml RAYS.csv OUT.csv\n");
    return 2;
  }
  try {
    const rbsim::Scene scene = rbsim::load_scene(argv[1]);
    const std::vector<rbsim::Ray> rays = rbsim::load_rays_csv(argv[2]);
    rbsim::IntersectParams params;
    params.max_depth = 24;
    params.leaf = rbsim::LeafEstimate::newton;
    params.hit = rbsim::HitPolicy::nearest;
    std::string out = std::string(rbsim::kRaysOutputHeader) + "\n";
    long unpolished = 0;
    for (const rbsim::Ray& r : rays) {
      rbsim::RayCounters counters;
      rbsim::SceneHit h = rbsim::intersect_scene(scene, r, params, counters);
      if (h.hit && !polish(scene.patches[static_cast<std::size_t>(h.patch)], r, h)) ++unpolished;
      rbsim::append_ray_row(out, h, counters);
    }
    rbsim::AtomicOutputFile file(argv[3]);
    file.write(out);
    file.commit();
    std::printf("rays %zu unpolished %ld\n", rays.size(), unpolished);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reference_hits: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
