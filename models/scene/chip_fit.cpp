#include "scene/chip_fit.h"

#include <algorithm>

#include <fmt/format.h>

#include "scene/input_error.h"
#include "golden/subdivide.h"

namespace rbsim {
namespace {

// The distinct interior knot nearest the middle control point, or NaN when the direction
// is a single span (count == order: nothing to cut).
double cut_value(const std::vector<double>& knots, int order, int count) {
  const double lo = knots[static_cast<std::size_t>(order - 1)];
  const double hi = knots[static_cast<std::size_t>(count)];
  const int mid = (count + order) / 2;
  double best = std::nan("");
  int best_dist = 1 << 30;
  for (int i = order; i < count; ++i) {
    const double k = knots[static_cast<std::size_t>(i)];
    if (k <= lo || k >= hi) continue;
    const int dist = std::abs(i - mid);
    if (dist < best_dist) {
      best_dist = dist;
      best = k;
    }
  }
  return best;
}

// Cuts `p` at knot value s along u (along_u) or v into two patches.
std::pair<RationalPatch, RationalPatch> cut(const RationalPatch& p, bool along_u, double s) {
  const int order = along_u ? p.order_u : p.order_v;
  const int other = along_u ? p.count_v : p.count_u;
  const std::vector<double>& tau = along_u ? p.knots_u : p.knots_v;
  const auto range = std::equal_range(tau.begin(), tau.end(), s);
  const int split = static_cast<int>(range.first - tau.begin());  // low piece's points
  std::vector<double> t(tau.begin(), range.second);
  t.insert(t.end(), static_cast<std::size_t>(order - (range.second - range.first)), s);
  t.insert(t.end(), range.second, tau.end());
  const int total = static_cast<int>(t.size()) - order;

  SubdivisionOptions classic;  // Fig. 5: fp64, one division per affine step
  classic.oslo = OsloVariant::classic;
  std::vector<HPoint> refined(static_cast<std::size_t>(total) * other);
  std::vector<HPoint> curve;
  std::vector<double> unused_f;
  for (int c = 0; c < other; ++c) {
    // Along u the curve of column c is points[i * count_v + c] (stride count_v).
    const HPoint* first = along_u ? &p.points[static_cast<std::size_t>(c)]
                                  : &p.points[static_cast<std::size_t>(c) * p.count_v];
    oslo_refine(order, tau, first, nullptr, along_u ? p.count_v : 1, t, classic, curve, unused_f);
    for (int i = 0; i < total; ++i) {
      refined[along_u ? static_cast<std::size_t>(i) * other + c
                      : static_cast<std::size_t>(c) * total + i] = curve[static_cast<std::size_t>(i)];
    }
  }
  auto piece = [&](int begin, int end, std::vector<double> knots) {
    RationalPatch q;
    q.order_u = p.order_u;
    q.order_v = p.order_v;
    q.count_u = along_u ? end - begin : p.count_u;
    q.count_v = along_u ? p.count_v : end - begin;
    q.knots_u = along_u ? std::move(knots) : p.knots_u;
    q.knots_v = along_u ? p.knots_v : std::move(knots);
    q.points.reserve(static_cast<std::size_t>(q.count_u) * q.count_v);
    for (int i = 0; i < q.count_u; ++i) {
      for (int j = 0; j < q.count_v; ++j) {
        q.points.push_back(along_u ? refined[static_cast<std::size_t>(begin + i) * other + j]
                                   : refined[static_cast<std::size_t>(i) * total + begin + j]);
      }
    }
    validate(q);
    return q;
  };
  RationalPatch low = piece(0, split, std::vector<double>(t.begin(), t.begin() + split + order));
  RationalPatch high = piece(split, total, std::vector<double>(t.begin() + split, t.end()));
  return {std::move(low), std::move(high)};
}

void split_into(const RationalPatch& p, const ChipLimits& limits, bool along_u,
                std::vector<RationalPatch>& out) {
  const int order = along_u ? p.order_u : p.order_v;
  const int count = along_u ? p.count_u : p.count_v;
  const double s = count > limits.max_net
                       ? cut_value(along_u ? p.knots_u : p.knots_v, order, count)
                       : std::nan("");
  if (std::isnan(s)) {
    if (along_u) {
      split_into(p, limits, false, out);
    } else {
      out.push_back(p);
    }
    return;
  }
  auto [low, high] = cut(p, along_u, s);
  split_into(low, limits, along_u, out);
  split_into(high, limits, along_u, out);
}

}  // namespace

std::vector<RationalPatch> split_to_fit(const RationalPatch& patch, const ChipLimits& limits) {
  if (patch.order_u > limits.max_order || patch.order_v > limits.max_order) {
    throw GeometryError(fmt::format("order {}x{} is above arch.max_order {} (knot insertion "
                                    "cannot lower a degree)",
                                    patch.order_u, patch.order_v, limits.max_order));
  }
  std::vector<RationalPatch> out;
  if (patch.count_u <= limits.max_net && patch.count_v <= limits.max_net) {
    out.push_back(patch);
    return out;
  }
  split_into(patch, limits, true, out);
  return out;
}

FitReport fit_scene_to_chip(Scene& scene, const ChipLimits& limits, const std::string& source) {
  // Nothing to split (every net within max_net, every order within max_order): the
  // report only; the scene, its boxes and its BVH stay (no copy of 100 000 patches).
  bool split_any = false;
  for (const RationalPatch& p : scene.patches) {
    if (p.count_u > limits.max_net || p.count_v > limits.max_net ||
        p.order_u > limits.max_order || p.order_v > limits.max_order) {
      split_any = true;
      break;
    }
  }
  if (!split_any) {
    FitReport report;
    for (const RationalPatch& p : scene.patches) {
      ++report.orders[{p.order_u, p.order_v}];
      ++report.nets[{p.count_u, p.count_v}];
      if (p.order_u <= 5 && p.order_v <= 5 && p.count_u <= 5 && p.count_v <= 5) ++report.fit_paper;
    }
    report.patches_in = report.patches_out = report.fit_as_is =
        static_cast<int>(scene.patches.size());
    return report;
  }
  FitReport report;
  std::vector<RationalPatch> pieces;
  std::vector<Box> boxes;
  std::vector<int> source_patch, patch_trim;
  std::vector<ShapeInfo> shapes = scene.shapes;
  for (ShapeInfo& shape : shapes) {
    const int first_piece = static_cast<int>(pieces.size());
    for (int k = 0; k < shape.patch_count; ++k) {
      const int index = shape.first_patch + k;
      const RationalPatch& p = scene.patches[static_cast<std::size_t>(index)];
      ++report.patches_in;
      ++report.orders[{p.order_u, p.order_v}];
      ++report.nets[{p.count_u, p.count_v}];
      if (p.order_u <= limits.max_order && p.order_v <= limits.max_order &&
          p.count_u <= limits.max_net && p.count_v <= limits.max_net) {
        ++report.fit_as_is;
      }
      if (p.order_u <= 5 && p.order_v <= 5 && p.count_u <= 5 && p.count_v <= 5) ++report.fit_paper;
      std::vector<RationalPatch> parts;
      try {
        parts = split_to_fit(p, limits);
      } catch (const GeometryError& e) {
        throw InputError::at(source, shape.line,
                             fmt::format("{}: patch {} of the shape: {}", to_string(shape.kind),
                                         k, e.what()));
      }
      const int source_index = scene.source_of(index);
      const int trim = scene.trim_of(index);
      for (RationalPatch& part : parts) {
        boxes.push_back(box_of(part));
        pieces.push_back(std::move(part));
        source_patch.push_back(source_index);
        patch_trim.push_back(trim);
      }
    }
    shape.first_patch = first_piece;
    shape.patch_count = static_cast<int>(pieces.size()) - first_piece;
  }
  report.patches_out = static_cast<int>(pieces.size());
  scene.replace_patches(std::move(pieces), std::move(boxes), std::move(shapes),
                        std::move(source_patch), std::move(patch_trim));
  return report;
}

}  // namespace rbsim
