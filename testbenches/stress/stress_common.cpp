#include "stress_common.h"

#include "golden/subdivide.h"

namespace rbsim::stress {

double leaf_diagonal(const std::vector<RationalPatch>& patches, int depth) {
  // Four levels make every subpatch of these shapes small enough that its box halves with
  // each further bisection (measured: the ratio between levels 3 and 4 is 0.50..0.56).
  constexpr int kCoarse = 4;
  const SubdivisionOptions exact;
  double worst = 0.0;
  std::vector<RationalPatch> level = patches;
  for (int d = 0; d < kCoarse && d < depth; ++d) {
    std::vector<RationalPatch> children;
    children.reserve(level.size() * 4);
    for (const RationalPatch& p : level) {
      Quad quad;
      subpatches_of(p, quad, exact);
      children.insert(children.end(), quad.begin(), quad.end());
    }
    level = std::move(children);
  }
  for (const RationalPatch& p : level) worst = std::max(worst, box_of(p).diagonal());
  const int below = std::max(0, depth - kCoarse);
  return 2.0 * worst * std::ldexp(1.0, -below);
}

}  // namespace rbsim::stress
