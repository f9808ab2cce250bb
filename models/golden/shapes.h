// Exact shapes as rational B-spline patches, by the standard constructions of Piegl &
// Tiller, "The NURBS Book" (ch. 7 and 8): quadratic rational circles with weights
// (1, √2/2, 1, ...) on a 9-point, 4-arc full circle, and surfaces of revolution built from
// them. Every builder returns validated patches.
#pragma once

#include <vector>

#include <glm/mat4x4.hpp>

#include "golden/patch.h"

namespace rbsim {

// A rational B-spline curve in homogeneous coordinates (a profile for revolution).
struct RationalCurve {
  int order = 0;
  std::vector<double> knots;   // points.size() + order values
  std::vector<HPoint> points;  // w·(P, 1)
};

// Full circle in the plane through `center` orthogonal to `axis` as a 9-point quadratic
// rational curve on knots {0,0,0,¼,¼,½,½,¾,¾,1,1,1}.
RationalCurve make_circle(Vec3 center, Vec3 axis, double radius);

// Sphere: revolution of a 5-point semicircle, a 9x5 net (u around the axis, v pole to
// pole); the pole rows collapse to one point each.
std::vector<RationalPatch> make_sphere(Vec3 center, double radius);
// Side surface of a circular cylinder from `base` along `axis` (unit direction taken).
std::vector<RationalPatch> make_cylinder(Vec3 base, Vec3 axis, double radius, double height);
// Side surface of a circular cone: base circle of `radius` at `base`, apex at
// base + height·axis (the apex row collapses to one point).
std::vector<RationalPatch> make_cone(Vec3 base, Vec3 axis, double radius, double height);
// Torus: revolution of a circle of `minor_radius` at distance `major_radius`, 9x9 net.
std::vector<RationalPatch> make_torus(Vec3 center, Vec3 axis, double major_radius,
                                      double minor_radius);
// Revolution of a rational profile curve (in any plane containing the axis) about the
// line through `axis_point` along `axis`, by `degrees` (360 = full turn).
std::vector<RationalPatch> make_revolution(const RationalCurve& profile, Vec3 axis_point,
                                           Vec3 axis, double degrees = 360.0);
// Bilinear patch through four corners (order 2 x 2): p00 at (u0,v0), p10 at (u1,v0), ...
std::vector<RationalPatch> make_bilinear(Vec3 p00, Vec3 p10, Vec3 p01, Vec3 p11);

// Applies an affine transform to a patch: p' = M·p on homogeneous points is exact for
// rational patches (weights are unchanged by an affine map).
void transform_patch(RationalPatch& patch, const glm::dmat4& matrix);

}  // namespace rbsim
