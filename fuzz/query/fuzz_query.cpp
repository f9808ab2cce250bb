// The patch validator and one scene query: the input's bytes are a patch (orders, counts,
// knot steps, control points, weights) and a ray, all on a coarse grid so that most inputs
// are valid patches and reach the intersection kernels (the YAML targets give the
// validator arbitrary doubles). A patch make_patch accepts is queried as a one-shape scene
// through the golden model, as `rbsim rays` does; every answer must be finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "fuzz_common.h"
#include "golden/patch.h"
#include "scene/query.h"

namespace {

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t u8() { return at_ < size_ ? data_[at_++] : 0; }
  double coordinate() {  // -512 .. 512 in steps of 1/64
    const auto v = static_cast<std::int16_t>(u8() | (u8() << 8));
    return v / 64.0;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const int order_u = 2 + in.u8() % 5, order_v = 2 + in.u8() % 5;  // up to the paper's 6
  const int count_u = order_u + in.u8() % 4, count_v = order_v + in.u8() % 4;
  auto knots = [&](int n) {
    std::vector<double> k;
    double t = in.coordinate();
    for (int i = 0; i < n; ++i) {
      k.push_back(t);
      t += (in.u8() % 8) / 4.0;  // steps of 0 (repeated knots) to 1.75
    }
    return k;
  };
  std::vector<double> ku = knots(count_u + order_u), kv = knots(count_v + order_v);
  std::vector<std::vector<glm::dvec4>> net(static_cast<std::size_t>(count_u),
                                           std::vector<glm::dvec4>(count_v));
  for (auto& row : net) {
    for (glm::dvec4& p : row) {
      const double x = in.coordinate(), y = in.coordinate(), z = in.coordinate();
      const double w = (in.u8() % 64) / 16.0;  // 0 (refused by the validator) .. 3.9375
      p = glm::dvec4(x, y, z, w);
    }
  }
  rbsim::Ray ray;
  ray.origin = rbsim::Vec3(in.coordinate(), in.coordinate(), in.coordinate());
  ray.direction = rbsim::Vec3(in.coordinate(), in.coordinate(), in.coordinate());
  if (ray.direction == rbsim::Vec3(0.0)) ray.direction = rbsim::Vec3(0.0, 0.0, 1.0);
  rbsim::RationalPatch patch;
  try {
    patch = rbsim::make_patch(order_u, order_v, std::move(ku), std::move(kv), net);
  } catch (const rbsim::GeometryError&) {
    return 0;
  }
  rbsim::Scene scene;
  scene.add_shape(rbsim::ShapeKind::patch, {patch});
  // The query's settings follow the ray, so that a byte of 0 (or an input that ends
  // before them) is the default query: Fig. 4 staged, nearest hit, Newton leaves, Fig. 6
  // subdivision in fp64. Every other setting `rbsim rays` and the renderer offer is
  // reachable: the paper's hit policy and leaf estimate, the recursive traversal, classic
  // Oslo, the postponed division, both fast paths off, fp32 and fixed point with each
  // factor remedy, and any path_length up to the depth.
  rbsim::IntersectParams params;
  // Depth 1..6 (fp32 1..5, fixed point 1..4), set below with the format: a ray through a
  // degenerate patch, or through boxes an overflowed format made useless, visits up to
  // 4^depth leaves, each a Newton solve on the root patch (a fixed-point leaf costs ~0.3 ms
  // here: at depth 6 one input took 2.7 s). Fig. 4's stage boundaries stay reachable
  // because path_length is fuzzed down to 1; the stress suite goes deeper on real patches.
  const std::uint8_t depth = in.u8();
  const std::uint8_t query = in.u8(), numbers = in.u8();
  constexpr rbsim::HitPolicy kHits[] = {rbsim::HitPolicy::nearest, rbsim::HitPolicy::first,
                                        rbsim::HitPolicy::any, rbsim::HitPolicy::nearest};
  params.hit = kHits[query & 3];
  if (query & 4) params.leaf = rbsim::LeafEstimate::box;
  if (query & 8) params.algorithm = rbsim::Traversal::recursive;
  if (query & 16) params.newton_domain = rbsim::NewtonDomain::leaf;
  if (query & 32) params.subdivision.oslo = rbsim::OsloVariant::classic;
  params.subdivision.postpone_division = (query & 64) != 0;
  params.subdivision.skip_bezier = params.subdivision.skip_polynomial = !(query & 128);
  constexpr rbsim::NumberFormat kFormats[] = {rbsim::NumberFormat::fp64, rbsim::NumberFormat::fp32,
                                              rbsim::NumberFormat::fixed, rbsim::NumberFormat::fp64};
  constexpr rbsim::FactorRemedy kRemedies[] = {
      rbsim::FactorRemedy::none, rbsim::FactorRemedy::stage_division,
      rbsim::FactorRemedy::unit_knots, rbsim::FactorRemedy::both};
  params.subdivision.arith.format = kFormats[numbers & 3];
  params.subdivision.arith.remedy = kRemedies[(numbers >> 2) & 3];
  params.path_length = 1 + ((numbers >> 4) + 3) % 16;  // 0 -> 4, the default
  const int max_depth = params.subdivision.arith.format == rbsim::NumberFormat::fixed ? 4
                        : params.subdivision.arith.format == rbsim::NumberFormat::fp32 ? 5
                                                                                     : 6;
  params.max_depth = 1 + depth % max_depth;
  rbsim::RayCounters counters;
  const rbsim::SceneHit hit = rbsim::intersect_scene(scene, ray, params, counters);
  if (hit.hit && !(std::isfinite(hit.t) && std::isfinite(hit.u) && std::isfinite(hit.v)))
    std::abort();
  return 0;
}
