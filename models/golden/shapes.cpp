// Exact quadrics and surfaces of revolution as rational B-spline patches (Piegl & Tiller,
// "The NURBS Book", §7.5 circles and §8.5 Traversal A8.1 surfaces of revolution).
//
// Orientation convention: u runs counter-clockwise about the axis and v runs along the
// profile towards +axis (or outward for the torus), so du x dv points away from the axis
// for every closed shape here (outward normals, which the shading in the demo assumes).
#include "golden/shapes.h"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

namespace rbsim {

namespace {

[[noreturn]] void fail(const std::string& message) { throw GeometryError(message); }

// cos/sin of an angle in degrees, exact at multiples of 45° so that a full circle closes
// bit-exactly (cos 90° computed in radians is 6e-17, not 0) and the 9-point circle's
// corner control points land exactly on the bounding square.
double cos_deg(double degrees);
double sin_deg(double degrees) { return cos_deg(90.0 - degrees); }
double cos_deg(double degrees) {
  const double octant = degrees / 45.0;
  if (octant == std::floor(octant)) {
    const double half = std::sqrt(0.5);
    static const double table[8] = {1.0, half, 0.0, -half, -1.0, -half, 0.0, half};
    const long k = static_cast<long>(std::fmod(std::fmod(octant, 8.0) + 8.0, 8.0));
    return table[k];
  }
  constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;
  return std::cos(degrees * kRadiansPerDegree);
}

void require_positive(double value, const char* what) {
  if (!std::isfinite(value) || value <= 0.0) {
    std::ostringstream s;
    s << what << " " << value << ", expected finite and > 0";
    fail(s.str());
  }
}

Vec3 unit_axis(Vec3 axis) {
  const double length = glm::length(axis);
  if (!std::isfinite(length) || length <= 0.0) fail("axis must be a finite non-zero vector");
  return axis / length;
}

// A unit vector orthogonal to the unit vector `a`, chosen deterministically from the world
// axis least aligned with it (so axis z gives x, and make_circle's frame is (x, y)).
Vec3 perpendicular(Vec3 a) {
  Vec3 h(0.0, 0.0, 1.0);
  if (std::abs(a.x) <= std::abs(a.y) && std::abs(a.x) <= std::abs(a.z)) {
    h = Vec3(1.0, 0.0, 0.0);
  } else if (std::abs(a.y) <= std::abs(a.z)) {
    h = Vec3(0.0, 1.0, 0.0);
  }
  return glm::normalize(h - glm::dot(h, a) * a);
}

HPoint homogeneous(Vec3 p, double w) { return HPoint(w * p, w); }

// Quadratic rational arc layout of A8.1: `degrees` split into 1-4 equal arcs of at most
// 90°, 2·arcs + 1 control points.
struct ArcLayout {
  int arcs = 0;
  double step = 0.0;        // degrees per arc
  double mid_weight = 0.0;  // cos(step / 2), the weight of each arc's middle point
  double mid_tan = 0.0;     // tan(step / 2): tangent-line offset of the middle point
  std::vector<double> knots;
};

ArcLayout arc_layout(double degrees) {
  if (!std::isfinite(degrees) || degrees <= 0.0 || degrees > 360.0) {
    std::ostringstream s;
    s << "revolution angle " << degrees << " degrees, expected in (0, 360]";
    fail(s.str());
  }
  ArcLayout arc;
  arc.arcs = degrees <= 90.0 ? 1 : degrees <= 180.0 ? 2 : degrees <= 270.0 ? 3 : 4;
  arc.step = degrees / arc.arcs;
  arc.mid_weight = cos_deg(arc.step / 2.0);
  arc.mid_tan = sin_deg(arc.step / 2.0) / arc.mid_weight;
  arc.knots = {0.0, 0.0, 0.0};
  for (int k = 1; k < arc.arcs; ++k) {
    const double t = static_cast<double>(k) / arc.arcs;
    arc.knots.push_back(t);
    arc.knots.push_back(t);
  }
  arc.knots.insert(arc.knots.end(), {1.0, 1.0, 1.0});
  return arc;
}

// Control points (Cartesian position, arc weight) of the arc center + r(cos θ e1 + sin θ e2),
// θ in [0, degrees]. Middle points sit where the end tangents meet (A8.1).
void arc_points(const ArcLayout& arc, Vec3 center, Vec3 e1, Vec3 e2, double radius,
                std::vector<Vec3>& positions, std::vector<double>& weights) {
  for (int k = 0; k <= arc.arcs; ++k) {
    const double theta = k * arc.step;
    const Vec3 radial = cos_deg(theta) * e1 + sin_deg(theta) * e2;
    if (k > 0) {
      const double prev = (k - 1) * arc.step;
      const Vec3 start = cos_deg(prev) * e1 + sin_deg(prev) * e2;
      const Vec3 tangent = -sin_deg(prev) * e1 + cos_deg(prev) * e2;
      positions.push_back(center + radius * (start + arc.mid_tan * tangent));
      weights.push_back(arc.mid_weight);
    }
    positions.push_back(center + radius * radial);
    weights.push_back(1.0);
  }
}

RationalCurve arc_curve(Vec3 center, Vec3 e1, Vec3 e2, double radius, double degrees) {
  const ArcLayout arc = arc_layout(degrees);
  std::vector<Vec3> positions;
  std::vector<double> weights;
  arc_points(arc, center, e1, e2, radius, positions, weights);
  RationalCurve curve;
  curve.order = 3;
  curve.knots = arc.knots;
  for (std::size_t x = 0; x < positions.size(); ++x)
    curve.points.push_back(homogeneous(positions[x], weights[x]));
  return curve;
}

// Straight segment a -> b as an order-2 curve (profile of the cylinder and cone).
RationalCurve segment(Vec3 a, Vec3 b) {
  RationalCurve curve;
  curve.order = 2;
  curve.knots = {0.0, 0.0, 1.0, 1.0};
  curve.points = {homogeneous(a, 1.0), homogeneous(b, 1.0)};
  return curve;
}

}  // namespace

RationalCurve make_circle(Vec3 center, Vec3 axis, double radius) {
  require_positive(radius, "circle radius");
  const Vec3 a = unit_axis(axis);
  const Vec3 e1 = perpendicular(a);
  return arc_curve(center, e1, glm::cross(a, e1), radius, 360.0);
}

std::vector<RationalPatch> make_revolution(const RationalCurve& profile, Vec3 axis_point,
                                           Vec3 axis, double degrees) {
  const Vec3 a = unit_axis(axis);
  const ArcLayout arc = arc_layout(degrees);
  if (profile.knots.size() != profile.points.size() + static_cast<std::size_t>(profile.order)) {
    std::ostringstream s;
    s << "profile: " << profile.knots.size() << " knots for " << profile.points.size()
      << " points of order " << profile.order << ", expected "
      << profile.points.size() + static_cast<std::size_t>(profile.order);
    fail(s.str());
  }
  RationalPatch patch;
  patch.order_u = 3;
  patch.order_v = profile.order;
  patch.count_u = 2 * arc.arcs + 1;
  patch.count_v = static_cast<int>(profile.points.size());
  patch.knots_u = arc.knots;
  patch.knots_v = profile.knots;
  patch.points.resize(static_cast<std::size_t>(patch.count_u) * patch.count_v);
  for (int j = 0; j < patch.count_v; ++j) {
    const HPoint& hp = profile.points[static_cast<std::size_t>(j)];
    if (!std::isfinite(hp.w) || hp.w <= 0.0) {
      std::ostringstream s;
      s << "profile: weight of point " << j << " is " << hp.w << ", expected finite and > 0";
      fail(s.str());
    }
    const Vec3 p = Vec3(hp) / hp.w;
    // Each profile point sweeps its own circle about its foot on the axis; a point on the
    // axis (sphere and cone poles) sweeps a circle of radius 0, i.e. a collapsed row.
    const Vec3 foot = axis_point + glm::dot(p - axis_point, a) * a;
    Vec3 e1 = p - foot;
    const double radius = glm::length(e1);
    e1 = radius > 0.0 ? e1 / radius : perpendicular(a);
    std::vector<Vec3> positions;
    std::vector<double> weights;
    arc_points(arc, foot, e1, glm::cross(a, e1), radius, positions, weights);
    for (int i = 0; i < patch.count_u; ++i) {
      // A8.1: the surface weight is the profile weight times the arc weight.
      patch.at(i, j) = homogeneous(positions[static_cast<std::size_t>(i)],
                                   hp.w * weights[static_cast<std::size_t>(i)]);
    }
  }
  validate(patch);
  return {patch};
}

std::vector<RationalPatch> make_sphere(Vec3 center, double radius) {
  require_positive(radius, "sphere radius");
  const Vec3 a(0.0, 0.0, 1.0);
  // Semicircle from the south pole (v = 0) through +x to the north pole (v = 1).
  const RationalCurve profile = arc_curve(center, -a, Vec3(1.0, 0.0, 0.0), radius, 180.0);
  return make_revolution(profile, center, a);
}

std::vector<RationalPatch> make_cylinder(Vec3 base, Vec3 axis, double radius, double height) {
  require_positive(radius, "cylinder radius");
  require_positive(height, "cylinder height");
  const Vec3 a = unit_axis(axis);
  const Vec3 rim = base + radius * perpendicular(a);
  return make_revolution(segment(rim, rim + height * a), base, a);
}

std::vector<RationalPatch> make_cone(Vec3 base, Vec3 axis, double radius, double height) {
  require_positive(radius, "cone radius");
  require_positive(height, "cone height");
  const Vec3 a = unit_axis(axis);
  return make_revolution(segment(base + radius * perpendicular(a), base + height * a), base,
                         a);
}

std::vector<RationalPatch> make_torus(Vec3 center, Vec3 axis, double major_radius,
                                      double minor_radius) {
  require_positive(major_radius, "torus major radius");
  require_positive(minor_radius, "torus minor radius");
  const Vec3 a = unit_axis(axis);
  const Vec3 x = perpendicular(a);
  // Tube circle in the (x, axis) half-plane starting at its outermost point and turning
  // towards +axis, so that du x dv points away from the tube's centre line.
  const RationalCurve profile = arc_curve(center + major_radius * x, x, a, minor_radius, 360.0);
  return make_revolution(profile, center, a);
}

std::vector<RationalPatch> make_bilinear(Vec3 p00, Vec3 p10, Vec3 p01, Vec3 p11) {
  return {make_patch(2, 2, bezier_knots(2), bezier_knots(2),
                     {{glm::dvec4(p00, 1.0), glm::dvec4(p01, 1.0)},
                      {glm::dvec4(p10, 1.0), glm::dvec4(p11, 1.0)}})};
}

void transform_patch(RationalPatch& patch, const glm::dmat4& matrix) {
  // Linear in homogeneous space, so it commutes with the postponed-division factors
  // (M·(p/f) = (M·p)/f) and with de Boor evaluation. A projective M is exact too, but may
  // make a weight non-positive: validate() rejects that.
  RationalPatch result = patch;
  for (HPoint& p : result.points) p = matrix * p;
  validate(result);  // before assigning: a rejected transform leaves `patch` untouched
  patch = std::move(result);
}

}  // namespace rbsim
