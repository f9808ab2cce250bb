// The leaf step of `intersect.leaf: newton` (beyond the paper, whose leaf answers its box's
// t_near): Newton on the exact root surface from the leaf, and, where Newton fails, the
// leaf decided by the surface rather than by its box.
//
// One tolerance states what a hit is: the ray point o + t·d lies within
//   leaf_hit_tolerance = max(newton_tolerance · D, 64 ε · (|o| + |t·d| + |Q|))
// of the surface point Q(u, v), D being the leaf box diagonal and ε the double epsilon. The
// second term is what double precision resolves at those coordinates; it does not shrink
// with depth, so Newton converges at any depth (a bound relative to the leaf alone fell
// below it from depth ~14 on multi-span nets, and Newton "failed" on clear hits).
#pragma once

#include "golden/intersect.h"
#include "golden/patch.h"
#include "golden/ray.h"

namespace rbsim {

double leaf_hit_tolerance(const IntersectParams& params, double leaf_diagonal, const Ray& ray,
                          double t, const Vec3& surface_point);

// Newton on o + t·d = Q(u, v) of the root patch from (t, u, v) of `hit` (whose leaf_box
// must be set). Converged when the residual is within leaf_hit_tolerance and the last step
// either moved the point by no more than that or no longer reduced the residual (the
// rounding floor reached; whichever comes first). Fails when an iterate leaves the domain (the root's, or the leaf's cell with
// NewtonDomain::leaf; 1e-9 relative slack), the Jacobian is singular, params.newton_iterations
// do not converge, or the solution is outside [t_min, t_max]. A converged solution outside
// the leaf's own cell is kept: it is an exact intersection (intersect.cpp has the measured
// reason). Returns true when Newton converged (and then sets t, u, v, newton_converged).
bool refine_newton(const RationalPatch& root, const Ray& ray, const IntersectParams& params,
                   double leaf_u0, double leaf_u1, double leaf_v0, double leaf_v1,
                   PatchHit& hit);

// The leaf decided by the surface after a Newton failure: the closest approach of the ray
// (t in [t_min, t_max]) to the root surface over the leaf's cell, by projected
// Levenberg-Marquardt from the cell's centre. A hit when the ray comes within
// leaf_hit_tolerance of the surface there (a crossing, or a grazing silhouette): then
// (t, u, v) of `hit` are set to that point. Otherwise false: the ray passes the leaf's
// surface (an open rim or trimmed edge inside the box, a crossing in a neighbouring cell or
// patch, or a secondary ray's own surface behind its origin), and traversal goes on.
bool closest_approach(const RationalPatch& root, const Ray& ray, const IntersectParams& params,
                      double leaf_u0, double leaf_u1, double leaf_v0, double leaf_v1,
                      PatchHit& hit);

}  // namespace rbsim
