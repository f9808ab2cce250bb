// Helpers shared by the patch, shape and tea-set tests.
#pragma once

#include <functional>
#include <string>

#include "golden/patch.h"

namespace rbsim::test {

// Calls f(u, v) on an (n+1) x (n+1) grid covering the domain, edges included, so that
// degenerate edges (poles, the apex, the lid centre) are sampled as well.
inline void for_grid(const RationalPatch& patch, int n,
                     const std::function<void(double u, double v)>& f) {
  for (int a = 0; a <= n; ++a) {
    for (int b = 0; b <= n; ++b) {
      const double u = patch.u_min() + (patch.u_max() - patch.u_min()) * a / n;
      const double v = patch.v_min() + (patch.v_max() - patch.v_min()) * b / n;
      f(u, v);
    }
  }
}

// The message of the GeometryError `f` throws, or "(no GeometryError)" so that a
// substring or equality check on it fails visibly.
inline std::string geometry_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const GeometryError& e) {
    return e.what();
  }
  return "(no GeometryError)";
}

}  // namespace rbsim::test
