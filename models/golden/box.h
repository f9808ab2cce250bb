// Axis-aligned box of a subpatch's Cartesian control points and the ray-box slab test
// (paper §3: the box is a superset of the convex hull, P4, so a ray that hits the surface
// hits the box). These are the kernels of the BoxUnit and RayBoxUnit.
#pragma once

#include <algorithm>
#include <utility>

#include "golden/number.h"
#include "golden/patch.h"
#include "golden/ray.h"

namespace rbsim {

struct Box {
  Vec3 lo{0.0};
  Vec3 hi{0.0};
  Vec3 extent() const { return hi - lo; }
  double diagonal() const;
};

// Box of the Cartesian control points P_ij = p_ij.xyz / p_ij.w.
Box box_of(const RationalPatch& patch);

// The box unit in the datapath's number format: each x / w is divided in the
// format's number type and, in fp32 and fixed point, every bound is widened outward by the
// quotient's rounding (one unit roundoff, then rounded onto the grid), so the box contains
// the exact quotients' box; fp64 is box_of(patch) bit for bit. With `polynomial`
// (skip.polynomial) a patch without factors whose weights are all exactly 1 needs no
// division (x / 1 = x exactly, so the box is the same bit for bit). Another constant
// weight c is divided per point as before: dividing only the six bounds would also be exact
// (division by c > 0 rounds monotonically) but costs the unit more cycles than its
// pipelined per-point divider for the patch sizes of the paper (16 points).
// `divided`, when given, receives whether the unit divided (box_divides(patch,
// polynomial)): the weights are checked in the same pass as the box, not scanned again.
Box box_of(const RationalPatch& patch, const ArithFormat& format, bool polynomial,
           bool* divided = nullptr);
// Whether the box unit divides for `patch` (false: polynomial with all weights 1).
bool box_divides(const RationalPatch& patch, bool polynomial);

struct RayBoxHit {
  bool hit = false;
  double t_near = 0.0;  // entry, clamped to ray.t_min
  double t_far = 0.0;   // exit, clamped to ray.t_max
};

// Slab test. Precomputed reciprocal direction keeps the kernel division-free per box.
//
// In fp32 and fixed point (number.h) the test is conservative: the box is first grown by
// `margin` (the subdivision error bound of the format, set by intersect_patch) and rounded
// outward onto the format's grid, the slab arithmetic runs in the format, and each slab's
// [t0, t1] is widened by the arithmetic's own rounding bound; an axis whose reciprocal or
// products overflow constrains nothing. So a rounded box never loses a hit the exact box
// has (docs/numerics.md). fp64 with margin 0 is the reference test, unchanged.
struct RayBoxTester {
  explicit RayBoxTester(const Ray& ray);
  RayBoxTester(const Ray& ray, const ArithFormat& format, double margin);
  // Inline for fp64 without a margin (every box test of an fp64 frame): out of line, the
  // returned hit goes through memory, and its copy can stall on store forwarding.
  RayBoxHit test(const Box& box) const {
    if (format.format != NumberFormat::fp64 || margin != 0.0) return test_in_format(box);
    RayBoxHit result;
    double t_near = ray.t_min;
    double t_far = ray.t_max;
    for (int axis = 0; axis < 3; ++axis) {
      const double o = ray.origin[axis];
      const double lo = box.lo[axis];
      const double hi = box.hi[axis];
      if (ray.direction[axis] == 0.0) {
        // Parallel to this slab: inside it for every t, or never (a closed slab: an origin
        // on a face plane is inside, matching t_near <= t_far for touching rays).
        if (o < lo || o > hi) return result;
        continue;
      }
      const double inv = inv_direction[axis];
      double t0 = (lo - o) * inv;
      double t1 = (hi - o) * inv;
      if (inv < 0.0) std::swap(t0, t1);
      t_near = std::max(t_near, t0);
      t_far = std::min(t_far, t1);
    }
    result.t_near = t_near;
    result.t_far = t_far;
    result.hit = t_near <= t_far;
    return result;
  }
  // The slab test in `format` with outward rounding and `margin` (box.cpp).
  RayBoxHit test_in_format(const Box& box) const;

  Ray ray;
  Vec3 inv_direction;
  ArithFormat format;
  double margin = 0.0;
};

}  // namespace rbsim
