// A ray o + t·d, t in [t_min, t_max]. d need not be unit length; t is in units of |d|.
#pragma once

#include <limits>

#include "golden/patch.h"

namespace rbsim {

struct Ray {
  Vec3 origin{0.0};
  Vec3 direction{0.0, 0.0, 1.0};
  double t_min = 0.0;
  double t_max = std::numeric_limits<double>::infinity();
  // Ray cone (skip.adaptive_depth, intersect.h): the width of the ray's footprint at
  // distance s = t·|d| from the origin is cone_width + cone_spread · s (cone_spread: the
  // spread angle in radians, small-angle). Both 0 (rays CSV, tests): no footprint, the
  // traversal always goes to max_depth. The chip has it in its CONE registers, written
  // with the ray when its adaptive depth uses it (HostInterface, docs/tlm.md).
  double cone_width = 0.0;
  double cone_spread = 0.0;

  Vec3 at(double t) const { return origin + t * direction; }
  bool has_cone() const { return cone_width > 0.0 || cone_spread > 0.0; }
};

}  // namespace rbsim
