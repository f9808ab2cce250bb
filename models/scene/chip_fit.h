// The chip's size limits (paper §5: "k <= 5 and a control point net of 5 by 5 are
// sufficient"): its registers hold patches of order <= max_order and at most max_net
// control points per direction (arch.max_order, arch.max_net). The host splits a larger
// net into chip-sized pieces by knot insertion before sending it: a knot inserted to full
// multiplicity (= order) cuts the B-spline into two independent B-splines on the two
// sub-domains, the same surface in the same (u, v) (Oslo algorithm, Fig. 5, the golden
// kernel oslo_refine). A patch whose order exceeds max_order cannot be split to fit (knot
// insertion keeps the degree): it is an error naming the patch.
//
// The split is part of building a run's scene (fit_scene_to_chip), from the run's limits,
// so the golden model and the chip trace the same pieces and their hits stay
// bit-identical; hit outputs name the input patch (Scene::source_patch).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "golden/patch.h"
#include "scene/query.h"

namespace rbsim {

// The paper's registers, the defaults of arch.max_order and arch.max_net too.
inline constexpr int kDefaultMaxOrder = 5;
inline constexpr int kDefaultMaxNet = 5;

struct ChipLimits {
  int max_order = kDefaultMaxOrder;  // k, l <= max_order
  int max_net = kDefaultMaxNet;      // count_u, count_v <= max_net (>= max_order)
};

// Pieces of `patch` with at most limits.max_net points per direction, in (u, v) order
// (u pieces outer, v inner); the patch itself when it fits. Throws GeometryError when an
// order exceeds limits.max_order.
std::vector<RationalPatch> split_to_fit(const RationalPatch& patch, const ChipLimits& limits);

// What the split did to a scene (stats.txt [scene], report.json scene).
struct FitReport {
  int patches_in = 0;
  int patches_out = 0;
  int fit_as_is = 0;  // input patches within both limits
  int fit_paper = 0;  // input patches of order <= 5 with <= 5 x 5 points (the paper's §5)
  std::map<std::pair<int, int>, int> orders;  // (order_u, order_v) -> input patches
  std::map<std::pair<int, int>, int> nets;    // (count_u, count_v) -> input patches
};

// Replaces the scene's patches by their chip-sized pieces: shapes' patch ranges, trims and
// source_patch follow. Throws InputError "SOURCE:LINE: shape: patch N has order K, above
// arch.max_order M" (SOURCE, LINE: the shape's scene file and line).
FitReport fit_scene_to_chip(Scene& scene, const ChipLimits& limits, const std::string& source);

}  // namespace rbsim
