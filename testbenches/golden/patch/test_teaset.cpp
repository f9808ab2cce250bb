// Newell tea set: counts, index convention, outward orientation, the collapsed lid rows and
// parse errors that name the source and line.
#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "golden/evaluate.h"
#include "testing.h"
#include "golden/teaset.h"

namespace rbsim {
namespace {

using test::for_grid;

// Patch groups of data/teaset/teapot (0-based): rim 0-3, body 4-11, handle 12-15,
// spout 16-19, lid knob 20-23, lid 24-27, bottom 28-31.
constexpr int kBodyFirst = 4, kBodyLast = 11;
constexpr int kKnobFirst = 20, kKnobLast = 23;
constexpr int kBottomFirst = 28, kBottomLast = 31;

bool row_collapsed(const RationalPatch& p, int i) {
  for (int j = 1; j < p.count_v; ++j)
    if (p.at(i, j) != p.at(i, 0)) return false;
  return true;
}

std::string parse_error(const std::string& text) {
  return test::geometry_error_of([&] { parse_teaset(text, "tiny.txt"); });
}

// One patch whose 16 indices count 1..16, over 16 vertices (k, 10k, 100k) for vertex k.
std::string tiny_set(const std::string& indices = "1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16") {
  std::string text = "1\n" + indices + "\n16\n";
  for (int k = 1; k <= 16; ++k)
    text += std::to_string(k) + "," + std::to_string(10 * k) + "," + std::to_string(100 * k) + "\n";
  return text;
}

TEST(Teaset, Counts) {
  EXPECT_EQ(teapot().size(), 32u);
  EXPECT_EQ(teacup().size(), 26u);
  EXPECT_EQ(teaspoon().size(), 16u);
}

TEST(Teaset, BicubicBezierPolynomial) {
  for (const auto& set : {teapot(), teacup(), teaspoon()}) {
    for (const RationalPatch& p : set) {
      EXPECT_EQ(p.order_u, 4);
      EXPECT_EQ(p.order_v, 4);
      EXPECT_TRUE(p.is_bezier());
      EXPECT_TRUE(p.is_polynomial());
      EXPECT_EQ(p.points.at(0).w, 1.0);
    }
  }
}

TEST(Teaset, IndexConventionRowIsU) {
  const RationalPatch p = parse_teaset(tiny_set(), "tiny.txt").at(0);
  // Entry 4r + c (0-based) is control point (i = r, j = c).
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const double k = 4 * r + c + 1;
      EXPECT_EQ(p.cartesian(r, c), Vec3(k, 10 * k, 100 * k));
    }
  EXPECT_EQ(evaluate_point(p, 1.0, 0.0), Vec3(13, 130, 1300));  // u = 1 is the last row
}

TEST(Teaset, TeapotLidAndBottomRowsCollapse) {
  const auto pot = teapot();
  int collapsed = 0;
  for (int k = 0; k < 32; ++k) {
    const bool expected = (k >= kKnobFirst && k <= kKnobLast) ||
                          (k >= kBottomFirst && k <= kBottomLast);
    EXPECT_EQ(row_collapsed(pot[k], 0), expected) << "patch " << k;
    collapsed += row_collapsed(pot[k], 0);
  }
  EXPECT_EQ(collapsed, 8);
  EXPECT_EQ(pot[kKnobFirst].cartesian(0, 0), Vec3(0, 0, 3.15));  // the lid centre
  EXPECT_EQ(pot[kBottomFirst].cartesian(0, 0), Vec3(0, 0, 0));
}

TEST(Teaset, TeapotBodyNormalsPointOutward) {
  const auto pot = teapot();
  for (int k = kBodyFirst; k <= kBodyLast; ++k) {
    for_grid(pot[k], 16, [&](double u, double v) {
      const SurfacePoint sp = evaluate(pot[k], u, v);
      const Vec3 axis_point(0, 0, sp.position.z);
      EXPECT_GT(glm::dot(sp.normal, sp.position - axis_point), 0.0)
          << "patch " << k << " at " << u << "," << v;
    });
  }
}

TEST(Teaset, TeacupOuterWallNormalsPointOutward) {
  // The cup stands on y (its data is y-up); patches 4-7 are the outer wall, 8-11 the
  // inner wall whose normals face the axis.
  const auto cup = teacup();
  for (int k = 4; k <= 11; ++k) {
    const SurfacePoint sp = evaluate(cup[k], 0.5, 0.5);
    const double radial = glm::dot(sp.normal, sp.position - Vec3(0, sp.position.y, 0));
    if (k <= 7) {
      EXPECT_GT(radial, 0.0) << "patch " << k;
    } else {
      EXPECT_LT(radial, 0.0) << "patch " << k;
    }
  }
}

TEST(Teaset, LidCentreAndBottomNormals) {
  const auto pot = teapot();
  for (int k = kKnobFirst; k <= kKnobLast; ++k) {
    for (double v : {0.0, 0.3, 1.0}) {
      const SurfacePoint top = evaluate(pot[k], 0.0, v);
      ASSERT_TRUE(std::isfinite(top.normal.x + top.normal.y + top.normal.z));
      EXPECT_NEAR(glm::length(top.normal), 1.0, 1e-9);
      EXPECT_NEAR(glm::distance(top.normal, Vec3(0, 0, 1)), 0.0, 1e-6) << k << " v=" << v;
    }
  }
  for (int k = kBottomFirst; k <= kBottomLast; ++k) {
    const SurfacePoint bottom = evaluate(pot[k], 0.0, 0.5);
    EXPECT_NEAR(glm::distance(bottom.normal, Vec3(0, 0, -1)), 0.0, 1e-6) << k;
  }
}

TEST(TeasetParse, AcceptsBlankLinesAndCrlf) {
  std::string text = tiny_set();
  std::string crlf;
  for (char ch : text) {
    if (ch == '\n') crlf += '\r';
    crlf += ch;
  }
  EXPECT_EQ(parse_teaset("\n" + crlf + "\n\n", "crlf").size(), 1u);
}

TEST(TeasetParse, BadNumber) {
  EXPECT_EQ(parse_error("x\n"), "tiny.txt:1: bad number 'x' for patch count");
  EXPECT_EQ(parse_error(tiny_set("1,2,3,4,5,6,7,8,9,10,11,1a,13,14,15,16")),
            "tiny.txt:2: bad number '1a' for vertex index");
  std::string text = tiny_set();
  text.replace(text.find("5,50,500"), 8, "5,5e,500");
  EXPECT_EQ(parse_error(text), "tiny.txt:8: bad number '5e' for y");
}

TEST(TeasetParse, IndexOutOfRange) {
  EXPECT_EQ(parse_error(tiny_set("1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,17")),
            "tiny.txt:2: vertex index 17 out of range [1, 16]");
  EXPECT_EQ(parse_error(tiny_set("0,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16")),
            "tiny.txt:2: vertex index 0 out of range [1, 16]");
}

TEST(TeasetParse, WrongCount) {
  EXPECT_EQ(parse_error(tiny_set("1,2,3,4,5,6,7,8,9,10,11,12,13,14,15")),
            "tiny.txt:2: expected 16 vertex indices, got 15");
  std::string text = tiny_set();
  text.replace(text.find("3,30,300"), 8, "3,30");
  EXPECT_EQ(parse_error(text), "tiny.txt:6: expected 3 coordinates x,y,z, got 2");
  EXPECT_EQ(parse_error("0\n"), "tiny.txt:1: patch count 0 must be positive");
}

TEST(TeasetParse, TruncatedFile) {
  EXPECT_EQ(parse_error(""), "tiny.txt:1: truncated file: expected patch count");
  EXPECT_EQ(parse_error("2\n1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16\n"),
            "tiny.txt:2: truncated file: expected patch 2 of 2");
  std::string text = tiny_set();
  text.erase(text.find("16,160,1600"));
  EXPECT_EQ(parse_error(text), "tiny.txt:18: truncated file: expected vertex 16 of 16");
}

TEST(TeasetParse, TrailingContent) {
  EXPECT_EQ(parse_error(tiny_set() + "\n17,0,0\n"),
            "tiny.txt:21: unexpected content after the 16 vertices");
}

}  // namespace
}  // namespace rbsim
