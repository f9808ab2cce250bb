// The alternative a user would pick to just render the picture: tessellate
// every root patch into a uniform n x n grid in (u, v) on the golden surface (evaluate.h),
// trace the rays with Embree 3, and write the same per-ray CSV as `rbsim rays` so that
// tools/bench measures both with one error function.
//
//   embree_rays SCENE.yaml RAYS.csv OUT.csv N
//
// Prints one line "triangles T build_s B trace_s S" (host seconds). The hit's (u, v) and
// normal come from the triangle's barycentrics: (u, v) and the vertex normals (unit normals
// of the exact surface at the grid points) interpolated, as a smooth-shading renderer does.
#include <embree3/rtcore.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "golden/evaluate.h"
#include "scene/input_error.h"
#include "scene/output_file.h"
#include "scene/rays_csv.h"
#include "scene/scene.h"

namespace {

using rbsim::Vec3;

struct Mesh {
  std::vector<float> vertices;  // xyz per grid point
  std::vector<unsigned> indices;
  std::vector<Vec3> normals;    // per grid point
  std::vector<double> us, vs;   // per grid point
  std::vector<int> patch_of_triangle;
};

Mesh tessellate(const rbsim::Scene& scene, int n) {
  Mesh m;
  for (std::size_t p = 0; p < scene.patches.size(); ++p) {
    const rbsim::RationalPatch& patch = scene.patches[p];
    const unsigned base = static_cast<unsigned>(m.normals.size());
    for (int a = 0; a <= n; ++a) {
      for (int b = 0; b <= n; ++b) {
        const double u = patch.u_min() + (patch.u_max() - patch.u_min()) * a / n;
        const double v = patch.v_min() + (patch.v_max() - patch.v_min()) * b / n;
        const rbsim::SurfacePoint s = rbsim::evaluate(patch, u, v);
        m.vertices.insert(m.vertices.end(), {static_cast<float>(s.position.x),
                                             static_cast<float>(s.position.y),
                                             static_cast<float>(s.position.z)});
        m.normals.push_back(s.normal);
        m.us.push_back(u);
        m.vs.push_back(v);
      }
    }
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        const unsigned i00 = base + static_cast<unsigned>(a * (n + 1) + b);
        const unsigned i10 = i00 + static_cast<unsigned>(n + 1), i01 = i00 + 1, i11 = i10 + 1;
        m.indices.insert(m.indices.end(), {i00, i10, i11, i00, i11, i01});
        m.patch_of_triangle.push_back(static_cast<int>(p));
        m.patch_of_triangle.push_back(static_cast<int>(p));
      }
    }
  }
  return m;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: embree_rays SCENE.yaml RAYS.csv OUT.csv N\n");
    return 2;
  }
  try {
    const rbsim::Scene scene = rbsim::load_scene(argv[1]);
    const std::vector<rbsim::Ray> rays = rbsim::load_rays_csv(argv[2]);
    const int n = std::atoi(argv[4]);
    if (n < 1) throw std::runtime_error("N must be >= 1");

    const auto t_build = std::chrono::steady_clock::now();
    const Mesh mesh = tessellate(scene, n);
    RTCDevice device = rtcNewDevice(nullptr);
    RTCScene rtc_scene = rtcNewScene(device);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const std::size_t nv = mesh.vertices.size() / 3, nt = mesh.indices.size() / 3;
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    std::copy(mesh.vertices.begin(), mesh.vertices.end(), vb);
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
    std::copy(mesh.indices.begin(), mesh.indices.end(), ib);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(rtc_scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(rtc_scene);
    const double build_s = seconds_since(t_build);

    std::string out = std::string(rbsim::kRaysOutputHeader) + "\n";
    const auto t_trace = std::chrono::steady_clock::now();
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (const rbsim::Ray& r : rays) {
      RTCRayHit rh{};
      rh.ray.org_x = static_cast<float>(r.origin.x);
      rh.ray.org_y = static_cast<float>(r.origin.y);
      rh.ray.org_z = static_cast<float>(r.origin.z);
      rh.ray.dir_x = static_cast<float>(r.direction.x);
      rh.ray.dir_y = static_cast<float>(r.direction.y);
      rh.ray.dir_z = static_cast<float>(r.direction.z);
      rh.ray.tnear = static_cast<float>(r.t_min);
      rh.ray.tfar = std::isfinite(r.t_max) ? static_cast<float>(r.t_max) : INFINITY;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(rtc_scene, &context, &rh);
      rbsim::SceneHit h;
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        const unsigned* tri = &mesh.indices[3 * static_cast<std::size_t>(rh.hit.primID)];
        const double b1 = rh.hit.u, b2 = rh.hit.v, b0 = 1.0 - b1 - b2;
        h.hit = true;
        h.t = rh.ray.tfar;
        h.patch = mesh.patch_of_triangle[rh.hit.primID];
        h.u = b0 * mesh.us[tri[0]] + b1 * mesh.us[tri[1]] + b2 * mesh.us[tri[2]];
        h.v = b0 * mesh.vs[tri[0]] + b1 * mesh.vs[tri[1]] + b2 * mesh.vs[tri[2]];
        h.point = r.at(h.t);
        const Vec3 nn = b0 * mesh.normals[tri[0]] + b1 * mesh.normals[tri[1]] +
                        b2 * mesh.normals[tri[2]];
        h.normal = glm::length(nn) > 0.0 ? nn / glm::length(nn) : nn;
      }
      rbsim::append_ray_row(out, h, rbsim::RayCounters{});
    }
    const double trace_s = seconds_since(t_trace);
    rtcReleaseScene(rtc_scene);
    rtcReleaseDevice(device);
    rbsim::AtomicOutputFile file(argv[3]);
    file.write(out);
    file.commit();
    std::printf("triangles %zu build_s %.6f trace_s %.6f\n", nt, build_s, trace_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embree_rays: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
