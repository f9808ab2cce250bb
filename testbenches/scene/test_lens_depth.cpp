// The leaf step on real CAD data at any depth: the IGES sunglasses lens (nine bicubic 16x16
// B-spline surfaces) swept over max_depth 8..24, against OpenCASCADE's line/surface
// intersection (GeomAPI_IntCS) on the same surfaces, polished by Newton on OCCT's own
// evaluation. Built only when OpenCASCADE is found (testbenches/geometry/CMakeLists.txt).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <GeomAPI_IntCS.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_Line.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColStd_Array2OfReal.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <gp_Lin.hxx>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "depth_sweep.h"
#include "geometry_test_util.h"
#include "scene/iges_reader.h"
#include "ray_sampling.h"

namespace rbsim {
namespace {

using testing::SweepTruth;

// Distinct knots and their multiplicities, as OCCT takes them.
void occt_knots(const std::vector<double>& flat, TColStd_Array1OfReal*& knots,
                TColStd_Array1OfInteger*& mults) {
  std::vector<double> k;
  std::vector<int> m;
  for (double x : flat) {
    if (k.empty() || x != k.back()) {
      k.push_back(x);
      m.push_back(1);
    } else {
      ++m.back();
    }
  }
  knots = new TColStd_Array1OfReal(1, static_cast<int>(k.size()));
  mults = new TColStd_Array1OfInteger(1, static_cast<int>(k.size()));
  for (std::size_t i = 0; i < k.size(); ++i) {
    knots->SetValue(static_cast<int>(i) + 1, k[i]);
    mults->SetValue(static_cast<int>(i) + 1, m[i]);
  }
}

Handle(Geom_BSplineSurface) to_occt(const RationalPatch& p) {
  TColgp_Array2OfPnt poles(1, p.count_u, 1, p.count_v);
  TColStd_Array2OfReal weights(1, p.count_u, 1, p.count_v);
  for (int i = 0; i < p.count_u; ++i) {
    for (int j = 0; j < p.count_v; ++j) {
      const Vec3 c = p.cartesian(i, j);
      poles.SetValue(i + 1, j + 1, gp_Pnt(c.x, c.y, c.z));
      weights.SetValue(i + 1, j + 1, p.at(i, j).w);
    }
  }
  TColStd_Array1OfReal *ku = nullptr, *kv = nullptr;
  TColStd_Array1OfInteger *mu = nullptr, *mv = nullptr;
  occt_knots(p.knots_u, ku, mu);
  occt_knots(p.knots_v, kv, mv);
  Handle(Geom_BSplineSurface) s = new Geom_BSplineSurface(
      poles, weights, *ku, *kv, *mu, *mv, p.order_u - 1, p.order_v - 1);
  delete ku;
  delete kv;
  delete mu;
  delete mv;
  return s;
}

struct Crossing {
  double t, u, v;
  std::size_t surface;
};

// Newton on o + t·d = S(u, v) with OCCT's D1, from IntCS's answer (which is accurate to
// about 1e-9); false when it does not settle inside the surface's domain.
bool polish(const Geom_BSplineSurface& s, const Ray& ray, Crossing& c) {
  double u0, u1, v0, v1;
  s.Bounds(u0, u1, v0, v1);
  for (int it = 0; it < 30; ++it) {
    gp_Pnt p;
    gp_Vec su, sv;
    s.D1(c.u, c.v, p, su, sv);
    const Vec3 f = ray.at(c.t) - Vec3(p.X(), p.Y(), p.Z());
    const Vec3 a = ray.direction, b(-su.X(), -su.Y(), -su.Z()), e(-sv.X(), -sv.Y(), -sv.Z());
    const double det = glm::dot(a, glm::cross(b, e));
    if (det == 0.0) return false;
    const Vec3 r = -f;
    const double dt = glm::dot(r, glm::cross(b, e)) / det;
    const double du = glm::dot(a, glm::cross(r, e)) / det;
    const double dv = glm::dot(a, glm::cross(b, r)) / det;
    c.t += dt;
    c.u += du;
    c.v += dv;
    if (c.u < u0 || c.u > u1 || c.v < v0 || c.v > v1) return false;
    if (std::abs(du) + std::abs(dv) == 0.0) break;
  }
  return true;
}

// Nearest crossing over the surfaces. Clear: the ray meets the surface normal at more than
// ~3 degrees from tangent.
SweepTruth lens_truth(const std::vector<Handle(Geom_BSplineSurface)>& surfaces, const Ray& ray) {
  const double len = std::sqrt(glm::dot(ray.direction, ray.direction));
  const Vec3 dir = ray.direction / len;
  Handle(Geom_Line) line =
      new Geom_Line(gp_Lin(gp_Pnt(ray.origin.x, ray.origin.y, ray.origin.z),
                           gp_Dir(dir.x, dir.y, dir.z)));
  SweepTruth tr;
  Crossing best{0.0, 0.0, 0.0, 0};
  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    GeomAPI_IntCS inter(line, surfaces[k]);
    if (!inter.IsDone()) continue;
    for (int i = 1; i <= inter.NbPoints(); ++i) {
      double u, v, w;
      inter.Parameters(i, u, v, w);
      Crossing c{w / len, u, v, k};
      if (!polish(*surfaces[k], ray, c) || c.t < 0.0) continue;
      if (!tr.hit || c.t < best.t) {
        tr.hit = true;
        best = c;
      }
    }
  }
  if (!tr.hit) return tr;
  tr.t = best.t;
  gp_Pnt p;
  gp_Vec su, sv;
  surfaces[best.surface]->D1(best.u, best.v, p, su, sv);
  const gp_Vec n = su.Crossed(sv);
  const double cosine =
      std::abs(n.X() * dir.x + n.Y() * dir.y + n.Z() * dir.z) / n.Magnitude();
  tr.clear = cosine >= 0.05;
  return tr;
}

TEST(LensDepth, ErrorDoesNotGrowWithDepthAgainstOpenCascade) {
  const IgesSurfaces iges = load_iges(testing::data_path("iges/sunglasses_lens.igs"));
  const std::vector<RationalPatch>& patches = iges.patches;
  ASSERT_EQ(patches.size(), 9u);
  std::vector<Handle(Geom_BSplineSurface)> surfaces;
  for (const RationalPatch& p : patches) surfaces.push_back(to_occt(p));
  const Box box = testing::box_of_all(patches);
  const double size = box.diagonal();
  testing::RaySampler sampler(box, 23, 0.0);
  std::vector<Ray> rays;
  std::vector<SweepTruth> truth;
  long truth_hits = 0, truth_clear = 0;
  for (int r = 0; r < 800; ++r) {
    rays.push_back(sampler.next());
    truth.push_back(lens_truth(surfaces, rays.back()));
    truth_hits += truth.back().hit;
    truth_clear += truth.back().clear;
  }
  auto distance = [&](const Vec3& x, std::size_t patch, double u, double v) {
    const gp_Pnt q = surfaces[patch]->Value(u, v);
    return glm::length(x - Vec3(q.X(), q.Y(), q.Z()));
  };
  const std::string table =
      testing::expect_exact_at_any_depth(patches, rays, truth, size, distance, 8, 24, 2);
  std::printf("sunglasses lens (9 bicubic 16x16 surfaces), 800 rays (%ld hit, %ld clearly), "
              "nearest, newton; truth: OCCT GeomAPI_IntCS + Newton:\n%s",
              truth_hits, truth_clear, table.c_str());
  EXPECT_GT(truth_clear, 300);
}

}  // namespace
}  // namespace rbsim
