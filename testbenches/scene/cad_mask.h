// The primary-hit mask of a run config through rbsim's scene query (the golden model,
// which the chip matches bit for bit, with the trims) against OpenCASCADE casting the
// same camera rays at the same B-rep (IntCurvesFace_ShapeIntersector::PerformNearest).
// A pixel whose masks differ counts as an edge pixel when some pixel within `band` pixels
// of it (Chebyshev distance) has another OCCT answer (a miss where it hits, or another
// face): an edge of the B-rep (a silhouette, a hole, or two faces' common edge) crosses
// it, and the two tracers may fall on either side (rbsim's leaf resolution, the trims'
// polyline tolerance, OCCT's own tolerance). Shared by test_cad_mask (a small frame) and
// bench/cad_mask (full-size frames, and an lt run's pixels.bin).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <IntCurvesFace_ShapeIntersector.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <Precision.hxx>
#include <gp_Lin.hxx>

#include <glm/geometric.hpp>

#include "scene/cad_occt.h"
#include "render/camera.h"
#include "scene/query.h"
#include "render/run_config.h"

namespace rbsim::cad_mask {

struct Masks {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rbsim, occt;  // 1: primary hit
  std::vector<double> rbsim_t, occt_t;    // hit distance (ray parameter), NaN on a miss
  std::vector<int> occt_face;             // OCCT's hit face (1-based), 0 on a miss
};

inline Masks cast(const RunConfig& config, const TopoDS_Shape& shape) {
  Masks m;
  const CameraSettings& cs = config.settings.camera;
  m.width = cs.width;
  m.height = cs.height;
  const Camera camera(cs);
  IntCurvesFace_ShapeIntersector occt;
  occt.Load(shape, Precision::Confusion());
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  const std::size_t n = static_cast<std::size_t>(m.width) * m.height;
  m.rbsim.assign(n, 0);
  m.occt.assign(n, 0);
  m.rbsim_t.assign(n, std::nan(""));
  m.occt_t.assign(n, std::nan(""));
  m.occt_face.assign(n, 0);
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * m.width + x;
      const Ray ray = camera.primary(x, y);
      RayCounters counters;
      const SceneHit h = intersect_scene(config.scene, ray, config.settings.intersect, counters);
      if (h.hit) {
        m.rbsim[i] = 1;
        m.rbsim_t[i] = h.t * glm::length(ray.direction);
      }
      const Vec3 d = glm::normalize(ray.direction);
      occt.PerformNearest(gp_Lin(gp_Pnt(ray.origin.x, ray.origin.y, ray.origin.z),
                                 gp_Dir(d.x, d.y, d.z)),
                          0.0, Precision::Infinite());
      if (occt.IsDone() && occt.NbPnt() > 0) {
        m.occt[i] = 1;
        m.occt_t[i] = occt.WParameter(1);
        m.occt_face[i] = faces.FindIndex(occt.Face(1));
      }
    }
  }
  return m;
}

struct Comparison {
  std::int64_t pixels = 0, hits_both = 0, misses_both = 0;
  std::int64_t mismatches = 0;          // masks differ
  std::int64_t mismatches_outside = 0;  // ... and no OCCT edge within the band
  std::int64_t depth_outside = 0;       // both hit, depths differ by > depth_tol, no depth edge near
};

// `other` replaces Masks::rbsim when given (an lt run's mask from pixels.bin).
inline Comparison compare(const Masks& m, int band, double depth_tol,
                          const std::vector<std::uint8_t>* other = nullptr) {
  const std::vector<std::uint8_t>& mine = other != nullptr ? *other : m.rbsim;
  Comparison c;
  auto at = [&](int x, int y) { return static_cast<std::size_t>(y) * m.width + x; };
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      const std::size_t i = at(x, y);
      ++c.pixels;
      bool mask_edge = false, depth_edge = false;
      for (int dy = -band; dy <= band; ++dy) {
        for (int dx = -band; dx <= band; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= m.width || yy >= m.height) continue;
          const std::size_t j = at(xx, yy);
          if (m.occt[j] != m.occt[i] || m.occt_face[j] != m.occt_face[i]) mask_edge = true;
          if (m.occt[j] && m.occt[i] && std::abs(m.occt_t[j] - m.occt_t[i]) > depth_tol)
            depth_edge = true;
        }
      }
      if (mine[i] != m.occt[i]) {
        ++c.mismatches;
        if (!mask_edge) ++c.mismatches_outside;
        continue;
      }
      if (!mine[i]) {
        ++c.misses_both;
        continue;
      }
      ++c.hits_both;
      if (other == nullptr && std::abs(m.rbsim_t[i] - m.occt_t[i]) > depth_tol && !depth_edge)
        ++c.depth_outside;
    }
  }
  return c;
}

}  // namespace rbsim::cad_mask
