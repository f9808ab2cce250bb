// Test helpers: a minimal fixed-format IGES writer (so error tests can place a defect on
// a known physical line), an InputError matcher, and data paths.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <fmt/format.h>

#include "scene/input_error.h"
#include "golden/patch.h"

namespace rbsim::testing {

inline std::string data_path(const std::string& rel) {
  return std::string(RBSIM_SOURCE_DIR) + "/data/nurbs/" + rel;
}

struct IgesEntity {
  int type = 128;
  std::vector<std::string> params;  // free-format parameters after the type number
  int transform = 0;                // DE pointer of a 124, 0 = none
};

// Writes S, G, D, P and T sections. G holds the default delimiters (empty fields 1, 2).
inline std::string write_iges(const std::vector<IgesEntity>& entities) {
  std::string out;
  auto line = [&](const std::string& data, char section, int seq) {
    out += fmt::format("{:<72}{}{:>7}\n", data, section, seq);
  };
  line("rbsim test file", 'S', 1);
  line(",,4Htest,8Htest.igs,,,32,38,6,308,15,,1.,2,2HMM,1,1.,;", 'G', 1);
  // P lines first (D entries need their start and count).
  std::vector<std::string> p_lines;
  std::vector<int> p_owner, p_start(entities.size()), p_count(entities.size());
  for (std::size_t e = 0; e < entities.size(); ++e) {
    const int de = static_cast<int>(2 * e + 1);
    std::vector<std::string> fields{std::to_string(entities[e].type)};
    fields.insert(fields.end(), entities[e].params.begin(), entities[e].params.end());
    p_start[e] = static_cast<int>(p_lines.size()) + 1;
    std::string current;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const std::string item = fields[k] + (k + 1 == fields.size() ? ";" : ",");
      if (current.size() + item.size() > 64) {
        p_lines.push_back(current);
        p_owner.push_back(de);
        current.clear();
      }
      current += item;
    }
    p_lines.push_back(current);
    p_owner.push_back(de);
    p_count[e] = static_cast<int>(p_lines.size()) + 1 - p_start[e];
  }
  for (std::size_t e = 0; e < entities.size(); ++e) {
    const int seq = static_cast<int>(2 * e + 1);
    line(fmt::format("{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}", entities[e].type,
                     p_start[e], 0, 0, 0, 0, entities[e].transform, 0, "00000000"),
         'D', seq);
    line(fmt::format("{:>8}{:>8}{:>8}{:>8}{:>8}", entities[e].type, 0, 0, p_count[e], 0), 'D',
         seq + 1);
  }
  for (std::size_t k = 0; k < p_lines.size(); ++k) {
    line(fmt::format("{:<64} {:>7}", p_lines[k], p_owner[k]), 'P', static_cast<int>(k) + 1);
  }
  line(fmt::format("S{:>7}G{:>7}D{:>7}P{:>7}", 1, 1, 2 * entities.size(), p_lines.size()), 'T',
       1);
  return out;
}

// Entity 128 parameters of a bilinear patch with corners p00, p10, p01, p11 on [0,1]^2.
inline std::vector<std::string> bilinear_128(double z = 0.0) {
  std::vector<std::string> p = {"1", "1", "1", "1", "0", "0", "1", "0", "0",
                                "0.", "0.", "1.", "1.", "0.", "0.", "1.", "1.",
                                "1.", "1.", "1.", "1."};
  const double xyz[4][3] = {{0, 0, z}, {1, 0, z}, {0, 1, z}, {1, 1, z}};
  for (const auto& c : xyz) {
    for (double v : c) p.push_back(fmt::format("{}D0", v));
  }
  for (const char* d : {"0.", "1.", "0.", "1."}) p.push_back(d);
  return p;
}

// Orders (k, l) and control net size of a patch.
inline void expect_net(const RationalPatch& p, int order_u, int order_v, int count_u,
                       int count_v) {
  EXPECT_EQ(p.order_u, order_u);
  EXPECT_EQ(p.order_v, order_v);
  EXPECT_EQ(p.count_u, count_u);
  EXPECT_EQ(p.count_v, count_v);
}

// 1-based line of the first occurrence of `needle` in `text` (0 if absent).
inline int line_containing(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  int line = 1;
  for (std::size_t k = 0; k < at; ++k) line += text[k] == '\n';
  return line;
}

// Replaces the first occurrence of `from` (which must exist) by `to`, same length so
// columns stay in place.
inline std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Expects parse(text, source) to throw InputError at source:line whose message contains
// `fragment` (line 0: "source" alone).
template <class Parse>
void expect_error(Parse parse, const std::string& text, int line, const std::string& fragment) {
  const std::string source = "f";
  try {
    parse(text, source);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), line > 0 ? source + ":" + std::to_string(line) : source) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace rbsim::testing
