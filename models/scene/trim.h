// Trimmed faces: the part of a patch's (u, v) domain a CAD face keeps, bounded by its
// trim curves (the face's outer wire and its holes) approximated by polylines. A point is
// inside when a ray from it crosses the curves an odd number of times (even-odd rule:
// holes need no orientation, so a wire's direction does not matter).
//
// The curves are kept as chains (one polyline per trim edge) whose union is the closed
// loops; the test counts crossings chain by chain, so it needs neither the edge order of
// a wire nor loops closed by the reader (a CAD wire lists its edges in any order, and
// a seam edge of a periodic face appears twice). Chains are within Trim::tolerance
// (parametric units, stated by the reader) of the exact trim curves: a point closer than
// that to a curve may be classified either way. The test runs on the host after the chip
// answers (query.h: intersect_scene).
#pragma once

#include <cstddef>
#include <vector>

#include <glm/vec2.hpp>

namespace rbsim {

struct Trim {
  std::vector<std::vector<glm::dvec2>> chains;  // polylines; together they close
  double tolerance = 0.0;                       // max (u, v) distance chain - exact curve
  glm::dvec2 lo{0.0}, hi{0.0};                  // bounds of every chain point (finish())

  // Appends a closed loop as one chain (its first point repeated at the end).
  void add_loop(std::vector<glm::dvec2> loop);
  // Computes the bounds; call after filling chains.
  void finish();
  // Even-odd test of (u, v) against every chain segment.
  bool contains(double u, double v) const;
  // Total number of polyline points (memory and test cost).
  std::size_t points() const;
};

}  // namespace rbsim
