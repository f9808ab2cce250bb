// Evaluation of a rational B-spline patch: homogeneous de Boor (eq. 1), first partial
// derivatives by the quotient rule, and the unit normal.
#pragma once

#include "golden/patch.h"

namespace rbsim {

struct SurfacePoint {
  Vec3 position;  // Q(u, v) = q / q^w
  Vec3 du;        // dQ/du = (q_u - Q q^w_u) / q^w
  Vec3 dv;        // dQ/dv
  Vec3 normal;    // unit normal; defined at degenerate points (see evaluate)
};

// Index of the knot span containing t, clamped to the patch domain, for order k and
// `count` control points: knots[s] <= t < knots[s+1], k-1 <= s <= count-1.
int find_span(const std::vector<double>& knots, int order, int count, double t);

// Homogeneous point q(u, v) (de Boor in 4-D, P5). (u, v) is clamped to the domain.
HPoint evaluate_homogeneous(const RationalPatch& patch, double u, double v);

// Cartesian point Q(u, v).
Vec3 evaluate_point(const RationalPatch& patch, double u, double v);

// Point, partials and unit normal. Where du x dv vanishes (a control row collapsed to one
// point, as at sphere poles and the teapot lid) the normal is the limit taken from
// inside the domain: the first non-vanishing Taylor term, du x Q_uv (or Q_uv x dv) with
// the sign of the inward direction; if that also vanishes, the cross product of the
// partials a small step inside, and last the normal of the control net's quad there.
SurfacePoint evaluate(const RationalPatch& patch, double u, double v);

}  // namespace rbsim
