// Box unit and ray-box unit kernels (paper §3, Fig. 2; P4: the control-point box contains
// the subpatch, so a ray that misses the box misses the subpatch).
#include "golden/box.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace rbsim {

double Box::diagonal() const { return std::sqrt(glm::dot(hi - lo, hi - lo)); }

namespace {

// Two doubles in one SSE register (GCC/Clang vector extension): x / w and y / w of a point,
// or z / w of two points, in one packed division, so two points take three divisions
// instead of six (perf: box_of was division-bound). A packed IEEE division rounds each
// lane as the scalar one does: the same bits.
typedef double Pair __attribute__((vector_size(16)));

void extend(Box& box, const Vec3& c) {
  box.lo = glm::min(box.lo, c);
  box.hi = glm::max(box.hi, c);
}

}  // namespace

Box box_of(const RationalPatch& patch) {
  // Divide exactly as RationalPatch::cartesian does (x / w, not x * (1 / w)) so a box is
  // bit-identical to the box of the Cartesian net whichever model computes it. Postponed
  // factors need no handling: (R/f).xyz / (R/f).w = R.xyz / R.w.
  Box box;
  const std::vector<HPoint>& pts = patch.points;
  const std::size_t n = pts.size();
  if (n == 0) return box;
  const HPoint& p0 = pts[0];
  box.lo = box.hi = Vec3(p0.x / p0.w, p0.y / p0.w, p0.z / p0.w);
  std::size_t i = 1;
  for (; i + 2 <= n; i += 2) {  // the points in order, as the one-by-one loop
    const HPoint& a = pts[i];
    const HPoint& b = pts[i + 1];
    const Pair xy_a = Pair{a.x, a.y} / Pair{a.w, a.w};
    const Pair xy_b = Pair{b.x, b.y} / Pair{b.w, b.w};
    const Pair z = Pair{a.z, b.z} / Pair{a.w, b.w};
    extend(box, Vec3(xy_a[0], xy_a[1], z[0]));
    extend(box, Vec3(xy_b[0], xy_b[1], z[1]));
  }
  if (i < n) {
    const HPoint& p = pts[i];
    extend(box, Vec3(p.x / p.w, p.y / p.w, p.z / p.w));
  }
  return box;
}

bool box_divides(const RationalPatch& patch, bool polynomial) {
  return !polynomial || !patch.factors.empty() || !all_weights_equal(patch.points, 1.0);
}

namespace {

// Outward rounding of one quotient bound (fp32/fixed): the exact quotient lies within one
// unit roundoff of the rounded one.
double widen_down(const ArithFormat& f, double q) {
  return round_down(f, q - unit_roundoff(f, std::fabs(q)));
}
double widen_up(const ArithFormat& f, double q) {
  return round_up(f, q + unit_roundoff(f, std::fabs(q)));
}

template <class T>
Box box_in(const RationalPatch& patch, const ArithFormat& format) {
  Box box;
  const std::size_t n = patch.points.size();
  if (n == 0) return box;
  const auto quotient = [](double x, double w) { return store(load<T>(x) / load<T>(w)); };
  const HPoint& p0 = patch.points[0];
  box.lo = box.hi = Vec3(quotient(p0.x, p0.w), quotient(p0.y, p0.w), quotient(p0.z, p0.w));
  for (std::size_t i = 1; i < n; ++i) {
    const HPoint& p = patch.points[i];
    const Vec3 c(quotient(p.x, p.w), quotient(p.y, p.w), quotient(p.z, p.w));
    box.lo = glm::min(box.lo, c);
    box.hi = glm::max(box.hi, c);
  }
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = widen_down(format, box.lo[a]);
    box.hi[a] = widen_up(format, box.hi[a]);
  }
  return box;
}

}  // namespace

namespace {

// The box of the points' x, y, z when every weight is exactly 1 and there are no factors
// (x / 1 = x: box_of(patch) bit for bit), with the weight check in the same pass; false
// (the box unset) at the first other weight. Four points per step, reduced as a tree before
// meeting the running bounds: one dependent min/max per four points instead of per point.
// glm::min/max keep their first argument on ties and every merge puts the earlier points
// first, so each bound is the earliest extreme point's coordinate, as in box_of's
// sequential loop (signed zeros included).
bool unit_weight_box(const RationalPatch& patch, Box& box) {
  const std::vector<HPoint>& pts = patch.points;
  const std::size_t n = pts.size();
  if (!patch.factors.empty() || n == 0) return n == 0 && patch.factors.empty();
  const auto xyz = [&](std::size_t i) { return Vec3(pts[i].x, pts[i].y, pts[i].z); };
  const std::uint64_t one = bits_of(1.0);
  const auto off_one = [&](std::size_t i) { return bits_of(pts[i].w) ^ one; };  // 0: w is 1
  if (off_one(0) != 0) return false;
  box.lo = box.hi = xyz(0);
  std::size_t i = 1;
  for (; i + 4 <= n; i += 4) {
    if ((off_one(i) | off_one(i + 1) | off_one(i + 2) | off_one(i + 3)) != 0) return false;
    const Vec3 a = xyz(i), b = xyz(i + 1), c = xyz(i + 2), d = xyz(i + 3);
    box.lo = glm::min(box.lo, glm::min(glm::min(a, b), glm::min(c, d)));
    box.hi = glm::max(box.hi, glm::max(glm::max(a, b), glm::max(c, d)));
  }
  for (; i < n; ++i) {
    if (off_one(i) != 0) return false;
    box.lo = glm::min(box.lo, xyz(i));
    box.hi = glm::max(box.hi, xyz(i));
  }
  return true;
}

}  // namespace

Box box_of(const RationalPatch& patch, const ArithFormat& format, bool polynomial,
           bool* divided) {
  Box box;
  const bool undivided = polynomial && unit_weight_box(patch, box);
  if (divided) *divided = !undivided;
  if (undivided) return box;
  if (format.format == NumberFormat::fp64) return box_of(patch);
  return with_number_type(format, [&](auto zero) { return box_in<decltype(zero)>(patch, format); });
}

RayBoxTester::RayBoxTester(const Ray& r) : ray(r) {
  // 1/0 = ±inf is harmless: test() never multiplies it, zero components take the
  // parallel-slab branch instead (which avoids 0 · inf = NaN for origins on a slab plane).
  inv_direction = Vec3(1.0 / r.direction.x, 1.0 / r.direction.y, 1.0 / r.direction.z);
}

RayBoxTester::RayBoxTester(const Ray& r, const ArithFormat& f, double m)
    : RayBoxTester(r) {
  format = f;
  margin = m;
}

namespace {

RayBoxHit slab_result(double t_near, double t_far) {
  RayBoxHit result;
  result.t_near = t_near;
  result.t_far = t_far;
  result.hit = t_near <= t_far;
  return result;
}

// Rounding bound of t = (lo - o) · (1 / d) computed in T, relative to the exact value for
// the exact (unrounded) origin: fp32 rounds o, 1/d, the difference and the product (each
// <= 2^-24 relative, doubled for safety: 2^-23); fixed rounds o, d and 1/d (half an lsb each,
// times |1/d|, |t/d| resp. |lo - o|) and the product (half an lsb), lo - o being exact.
double slab_error(const ArithFormat& format, double t, double diff, double o, double inv) {
  if (format.format == NumberFormat::fixed) {
    const double lsb = std::ldexp(1.0, -format.frac_bits);
    return lsb * (std::fabs(inv) + std::fabs(diff) + std::fabs(t) * std::fabs(inv) + 1.0);
  }
  const double d = std::ldexp(1.0, format.format == NumberFormat::fp32 ? -23 : -52);
  return d * (3.0 * std::fabs(t) + std::fabs(o) * std::fabs(inv)) + 1e-300;
}

template <class T>
RayBoxHit slab_test(const RayBoxTester& tester, const Box& box) {
  const Ray& ray = tester.ray;
  const ArithFormat& format = tester.format;
  RayBoxHit result;
  double t_near = ray.t_min;
  double t_far = ray.t_max;
  ArithEvents& events = arith_events();
  bool near_parallel[3] = {false, false, false};
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = round_down(format, box.lo[axis] - tester.margin);
    const double hi = round_up(format, box.hi[axis] + tester.margin);
    const double o = ray.origin[axis];
    if (ray.direction[axis] == 0.0) {
      if (o < lo || o > hi) return result;  // parallel slab, as in the reference
      continue;
    }
    const ArithEvents before = events;
    const T to = load<T>(o);
    const T inv = load<T>(1.0) / load<T>(ray.direction[axis]);
    const T d0 = load<T>(lo) - to;
    const T d1 = load<T>(hi) - to;
    double t0 = store(d0 * inv);
    double t1 = store(d1 * inv);
    const double inv_d = store(inv);
    // Saturated or infinite: a near-parallel axis, checked after the others below. Its
    // events are the ray-box unit's detection of that case, not a wrong result (the axis
    // is decided by the ray's span instead), so they are not counted as range events: the
    // counters report only overflows that reach an output (issue 23).
    if (events.overflows + events.invalid != before.overflows + before.invalid ||
        !std::isfinite(inv_d) || inv_d == 0.0) {
      near_parallel[axis] = true;
      events = before;
      continue;
    }
    if (inv_d < 0.0) std::swap(t0, t1);
    const double err = slab_error(format, std::max(std::fabs(t0), std::fabs(t1)),
                                  std::max(std::fabs(store(d0)), std::fabs(store(d1))), o,
                                  inv_d);
    t0 -= err;
    t1 += err;
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  // A near-parallel axis: over [t_near, t_far] of the other slabs the ray's coordinate
  // spans o + t d (in double: exact enough, the direction being tiny there); it must meet
  // [lo, hi]. Dropping the axis instead would be conservative but lets far boxes through.
  for (int axis = 0; axis < 3; ++axis) {
    if (!near_parallel[axis] || !std::isfinite(t_far)) continue;
    const double a = ray.origin[axis] + t_near * ray.direction[axis];
    const double b = ray.origin[axis] + t_far * ray.direction[axis];
    const double slack = std::fabs(ray.direction[axis]) * (t_far - t_near) * 1e-12 +
                         2.0 * unit_roundoff(format, std::fabs(ray.origin[axis]));
    const double lo = box.lo[axis] - tester.margin - slack;
    const double hi = box.hi[axis] + tester.margin + slack;
    if (std::max(a, b) < lo || std::min(a, b) > hi) return RayBoxHit{};
  }
  return slab_result(t_near, t_far);
}

}  // namespace

RayBoxHit RayBoxTester::test_in_format(const Box& box) const {
  return with_number_type(format, [&](auto zero) { return slab_test<decltype(zero)>(*this, box); });
}

}  // namespace rbsim
