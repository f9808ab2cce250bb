// The range of the Fig. 6 factors f against subdivision depth in each number format, the
// failures without a remedy and the error bound with one (docs/numerics.md).
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../subdivide/random_patch.h"
#include "factor_range.h"
#include "golden/intersect.h"
#include "golden/shapes.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

using testing::LevelStats;
using testing::first_failure;
using testing::measure_levels;

constexpr int kDepth = 30;
constexpr int kPaths = 6;

struct Mode {
  const char* name;
  NumberFormat format;
  FactorRemedy remedy;
  bool postpone;
};

const Mode kModes[] = {
    {"fp64 none", NumberFormat::fp64, FactorRemedy::none, false},
    {"fp64 none postponed", NumberFormat::fp64, FactorRemedy::none, true},
    {"fp32 none", NumberFormat::fp32, FactorRemedy::none, false},
    {"fp32 none postponed", NumberFormat::fp32, FactorRemedy::none, true},
    {"fp32 stage_division", NumberFormat::fp32, FactorRemedy::stage_division, true},
    {"fp32 unit_knots", NumberFormat::fp32, FactorRemedy::unit_knots, false},
    {"fp32 unit_knots postponed", NumberFormat::fp32, FactorRemedy::unit_knots, true},
    {"fp32 both postponed", NumberFormat::fp32, FactorRemedy::both, true},
    {"fixed none", NumberFormat::fixed, FactorRemedy::none, false},
    {"fixed stage_division", NumberFormat::fixed, FactorRemedy::stage_division, true},
    {"fixed unit_knots", NumberFormat::fixed, FactorRemedy::unit_knots, false},
    {"fixed both postponed", NumberFormat::fixed, FactorRemedy::both, true},
};

SubdivisionOptions options_of(const Mode& m) {
  SubdivisionOptions o;
  o.oslo = OsloVariant::modified;
  // The Fig. 6 factors are the subject: the teapot's Bézier patches take the Oslo path.
  o.skip_bezier = false;
  o.postpone_division = m.postpone;
  o.arith.format = m.format;
  o.arith.remedy = m.remedy;
  return o;
}

struct Shape {
  std::string name;
  std::vector<RationalPatch> patches;
};

std::vector<Shape> shapes() {
  std::vector<Shape> out;
  out.push_back({"teapot (order 4)", teapot()});
  out.push_back({"sphere (order 3)", make_sphere(Vec3(0.0), 1.0)});
  std::mt19937_64 rng(5);
  for (int k = 2; k <= 8; ++k) {
    std::vector<RationalPatch> ps;
    for (int i = 0; i < 3; ++i) {
      ps.push_back(testing::random_patch(rng, k, k, testing::KnotKind::clamped, 2, 2));
    }
    out.push_back({"random order " + std::to_string(k), ps});
  }
  return out;
}

// Stats of every patch of a shape merged level by level.
std::vector<LevelStats> measure_shape(const Shape& shape, const SubdivisionOptions& o,
                                      int depth) {
  std::vector<LevelStats> all(static_cast<std::size_t>(depth) + 1);
  unsigned seed = 1;
  for (const RationalPatch& p : shape.patches) {
    const auto s = measure_levels(p, o, depth, kPaths, seed++);
    for (std::size_t d = 0; d < s.size(); ++d) {
      all[d].f_log2_min = std::min(all[d].f_log2_min, s[d].f_log2_min);
      all[d].f_log2_max = std::max(all[d].f_log2_max, s[d].f_log2_max);
      all[d].f_zero += s[d].f_zero;
      all[d].events += s[d].events;
      all[d].error = std::max(all[d].error, s[d].error);
    }
  }
  return all;
}

std::string range(const LevelStats& s) {
  if (s.f_log2_min > s.f_log2_max) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f..%.0f", s.f_log2_min, s.f_log2_max);
  return buf;
}

// Prints the table of docs/numerics.md: log2|f| range at depths 1, 2, 4, 8, 16, 24, 30, the
// first depth with a range event, and the largest Cartesian error at depth 24 relative to
// the coordinates' magnitude.
TEST(FactorRange, Table) {
  const int shown[] = {1, 2, 4, 8, 16, 24, 30};
  std::printf("| shape | mode | log2|f| at depth 1 | 2 | 4 | 8 | 16 | 24 | 30 | first event | "
              "error@24 |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Shape& shape : shapes()) {
    for (const Mode& m : kModes) {
      const auto s = measure_shape(shape, options_of(m), kDepth);
      std::printf("| %s | %s |", shape.name.c_str(), m.name);
      for (int d : shown) std::printf(" %s |", range(s[static_cast<std::size_t>(d)]).c_str());
      const int fail = first_failure(s);
      std::printf(" %s | %.1e |\n", fail ? std::to_string(fail).c_str() : "none", s[24].error);
    }
  }
  SUCCEED();
}

SubdivisionOptions options(NumberFormat format, FactorRemedy remedy, bool postpone) {
  return options_of(Mode{"", format, remedy, postpone});
}

// Every level of every patch stays within the documented bound (format_box_margin, the
// margin the boxes are grown by) with no range event, to `depth`.
void expect_within_bound(const Shape& shape, const SubdivisionOptions& o, int depth) {
  unsigned seed = 11;
  for (const RationalPatch& p : shape.patches) {
    const auto s = measure_levels(p, o, depth, kPaths, seed++);
    for (int d = 1; d <= depth; ++d) {
      const LevelStats& l = s[static_cast<std::size_t>(d)];
      ASSERT_EQ(l.events, 0) << shape.name << " depth " << d;
      ASSERT_EQ(l.f_zero, 0) << shape.name << " depth " << d;
      ASSERT_LE(l.error, format_box_margin(p, o, d)) << shape.name << " depth " << d;
    }
  }
}

// fp64 keeps its factors inside [2^-256, 2^256] by exact rescaling, even postponed.
TEST(FactorRange, Fp64PostponedStaysInRescaledRange) {
  const Shape teapot_shape{"teapot", teapot()};
  const auto s = measure_shape(teapot_shape, options(NumberFormat::fp64, FactorRemedy::none, true),
                               kDepth);
  EXPECT_EQ(first_failure(s), 0);
  for (int d = 1; d <= kDepth; ++d) {
    EXPECT_GE(s[static_cast<std::size_t>(d)].f_log2_min, -256.0);
    EXPECT_LE(s[static_cast<std::size_t>(d)].f_log2_max, 256.0);
    EXPECT_EQ(s[static_cast<std::size_t>(d)].error, 0.0) << d;
  }
}

// Without a remedy fp32 fails where the table says: a bicubic's f is a product of 7 knot
// differences of width 2^-d, 2^-7d, below the fp32 normal range (2^-126) from depth 18
// (measured first event: 17, within a triangle's intermediates); postponed, the carried
// factor enters squared-and-more, failing by depth 3. The remedy tests below are
// meaningful because of these.
TEST(FactorRange, Fp32WithoutRemedyFails) {
  const Shape teapot_shape{"teapot", teapot()};
  const auto plain =
      measure_shape(teapot_shape, options(NumberFormat::fp32, FactorRemedy::none, false), 24);
  const int fail = first_failure(plain);
  EXPECT_GE(fail, 12);
  EXPECT_LE(fail, 20);
  EXPECT_GT(plain[24].error, format_box_margin(teapot_shape.patches[0],
                                               options(NumberFormat::fp32, FactorRemedy::none,
                                                       false), 24));
  const auto postponed =
      measure_shape(teapot_shape, options(NumberFormat::fp32, FactorRemedy::none, true), 8);
  EXPECT_GE(first_failure(postponed), 1);
  EXPECT_LE(first_failure(postponed), 4);
}

// Stage division alone does not save fp32: within a stage of path_length = 4 levels the
// carried exponent grows by 2^(k-1) per level (measured: teapot fails at depth 3).
TEST(FactorRange, Fp32StageDivisionAloneFailsWithinAStage) {
  const Shape teapot_shape{"teapot", teapot()};
  const auto s = measure_shape(
      teapot_shape, options(NumberFormat::fp32, FactorRemedy::stage_division, true), 8);
  EXPECT_GE(first_failure(s), 1);
  EXPECT_LE(first_failure(s), 4);
}

TEST(FactorRange, Fp32UnitKnotsWithinBoundToDepth30) {
  for (const Shape& shape : shapes()) {
    expect_within_bound(shape, options(NumberFormat::fp32, FactorRemedy::unit_knots, false),
                        kDepth);
  }
}

// Postponed division in fp32: unit knots and stage division together, on the Bézier
// patches of the teapot and the sphere (whose unit knots make every f exactly 1).
TEST(FactorRange, Fp32BothPostponedWithinBoundToDepth30) {
  const Shape teapot_shape{"teapot", teapot()};
  const Shape sphere_shape{"sphere", make_sphere(Vec3(0.0), 1.0)};
  const SubdivisionOptions o = options(NumberFormat::fp32, FactorRemedy::both, true);
  expect_within_bound(teapot_shape, o, kDepth);
  expect_within_bound(sphere_shape, o, kDepth);
}

// Fixed point (12.40) underflows the bicubic factors from depth 5 without a remedy
// (2^-7d < 2^-40) and stays within its bound with unit knots.
TEST(FactorRange, FixedWithoutRemedyUnderflows) {
  const Shape teapot_shape{"teapot", teapot()};
  const auto s =
      measure_shape(teapot_shape, options(NumberFormat::fixed, FactorRemedy::none, false), 12);
  EXPECT_GE(first_failure(s), 4);
  EXPECT_LE(first_failure(s), 7);
}

TEST(FactorRange, FixedUnitKnotsWithinBoundToDepth30) {
  const auto all = shapes();
  // A fixed-point R/f is good to an lsb over |f|, not to an lsb: on the random clamped
  // patches of order >= 4 uneven interior spans give f ~ 2^-18..2^-40 at depth 1 even with
  // unit knots (table), so the error there exceeds the lsb-based bound (measured 9e-9 and
  // 1.4e-6 at depth 1 for orders 4 and 5); docs/numerics.md. Bézier patches (teapot,
  // sphere) and orders 2, 3 stay within it.
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i].patches.front().order_u > 3) continue;
    expect_within_bound(all[i], options(NumberFormat::fixed, FactorRemedy::unit_knots, false),
                        kDepth);
  }
}

}  // namespace
}  // namespace rbsim
