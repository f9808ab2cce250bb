// Newell tea set parser (data/teaset/, layout in PROVENANCE.md).
//
// Index convention: in each line of 16 indices, entry 4·r + c is control point (i = r,
// j = c): the row index r runs along u and the column index c along v. Each patch is a
// polynomial bicubic Bézier patch (order 4 x 4, knots 0000 1111, weights 1).
//
// Orientation: with that convention du x dv points INTO the teapot for every patch of
// data/teaset/teapot (body, lid, rim and bottom alike; measured at the patch centres), while
// the teacup and teaspoon already face outward. teapot() therefore reverses v (the columns)
// of every patch, which keeps the collapsed lid and bottom rows as rows (u = u_min).
#include "golden/teaset.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <charconv>
#include <cstdlib>
#include <sstream>
#include <string_view>
#include <utility>

namespace rbsim::teaset_data {
extern const char* const kTeapot;
extern const char* const kTeacup;
extern const char* const kTeaspoon;
}  // namespace rbsim::teaset_data

namespace rbsim {

namespace {

constexpr int kBicubicOrder = 4;
constexpr int kIndicesPerPatch = kBicubicOrder * kBicubicOrder;

std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

// Walks the text line by line, skipping blank lines, and formats errors as
// "source:line: problem" so a broken data file points at the offending line.
class LineReader {
 public:
  LineReader(const std::string& text, const std::string& source)
      : text_(text), source_(source) {}

  // Next non-blank line, or throws a truncation error describing what was `expected`.
  std::string_view next(const std::string& expected) {
    std::string_view line;
    // The error points at the last line read: the file ends there.
    if (!try_next(line)) fail(std::max(line_, 1), "truncated file: expected " + expected);
    return line;
  }

  bool try_next(std::string_view& line) {
    while (pos_ < text_.size()) {
      std::size_t end = text_.find('\n', pos_);
      if (end == std::string_view::npos) end = text_.size();
      line = trim(text_.substr(pos_, end - pos_));
      pos_ = end + 1;
      ++line_;
      if (!line.empty()) return true;
    }
    return false;
  }

  int line() const { return line_; }

  [[noreturn]] void fail(int line, const std::string& problem) const {
    throw GeometryError(source_ + ":" + std::to_string(line) + ": " + problem);
  }
  [[noreturn]] void fail(const std::string& problem) const { fail(line_, problem); }

 private:
  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> fields;
  for (;;) {
    const std::size_t comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    line.remove_prefix(comma + 1);
  }
}

long parse_int(const LineReader& in, std::string_view field, const char* what) {
  long value = 0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (field.empty() || ec != std::errc() || end != field.data() + field.size())
    in.fail("bad number '" + std::string(field) + "' for " + what);
  return value;
}

double parse_double(const LineReader& in, std::string_view field, const char* what) {
  const std::string copy(field);
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(copy.c_str(), &end);
  if (copy.empty() || end != copy.c_str() + copy.size() || errno == ERANGE ||
      !std::isfinite(value))
    in.fail("bad number '" + copy + "' for " + what);
  return value;
}

// Count line: a single positive integer.
long parse_count(LineReader& in, const char* what) {
  const std::string_view line = in.next(what);
  const long count = parse_int(in, line, what);
  if (count <= 0) in.fail(std::string(what) + " " + std::to_string(count) + " must be positive");
  return count;
}

}  // namespace

std::vector<RationalPatch> parse_teaset(const std::string& text,
                                        const std::string& source_name) {
  LineReader in(text, source_name);
  const long patch_count = parse_count(in, "patch count");

  struct IndexLine {
    int line;
    std::vector<long> indices;
  };
  std::vector<IndexLine> nets;
  for (long p = 0; p < patch_count; ++p) {
    const std::string_view line =
        in.next("patch " + std::to_string(p + 1) + " of " + std::to_string(patch_count));
    const std::vector<std::string_view> fields = split_commas(line);
    if (fields.size() != static_cast<std::size_t>(kIndicesPerPatch))
      in.fail("expected " + std::to_string(kIndicesPerPatch) + " vertex indices, got " +
              std::to_string(fields.size()));
    IndexLine net{in.line(), {}};
    for (std::string_view f : fields) net.indices.push_back(parse_int(in, f, "vertex index"));
    nets.push_back(std::move(net));
  }

  const long vertex_count = parse_count(in, "vertex count");
  std::vector<Vec3> vertices;
  for (long v = 0; v < vertex_count; ++v) {
    const std::string_view line =
        in.next("vertex " + std::to_string(v + 1) + " of " + std::to_string(vertex_count));
    const std::vector<std::string_view> fields = split_commas(line);
    if (fields.size() != 3)
      in.fail("expected 3 coordinates x,y,z, got " + std::to_string(fields.size()));
    vertices.emplace_back(parse_double(in, fields[0], "x"), parse_double(in, fields[1], "y"),
                          parse_double(in, fields[2], "z"));
  }
  std::string_view extra;
  if (in.try_next(extra))
    in.fail("unexpected content after the " + std::to_string(vertex_count) + " vertices");

  std::vector<RationalPatch> patches;
  for (const IndexLine& net : nets) {
    RationalPatch patch;
    patch.order_u = patch.order_v = kBicubicOrder;
    patch.count_u = patch.count_v = kBicubicOrder;
    patch.knots_u = patch.knots_v = bezier_knots(kBicubicOrder);
    for (long index : net.indices) {
      if (index < 1 || index > vertex_count)
        in.fail(net.line, "vertex index " + std::to_string(index) + " out of range [1, " +
                              std::to_string(vertex_count) + "]");
      patch.points.emplace_back(vertices[static_cast<std::size_t>(index - 1)], 1.0);
    }
    try {
      validate(patch);
    } catch (const GeometryError& e) {
      in.fail(net.line, e.what());
    }
    patches.push_back(std::move(patch));
  }
  return patches;
}

namespace {

// Reverses the v direction (the columns of the net), flipping du x dv. Exact for Bézier
// patches because their knot vector 0000 1111 is symmetric.
void reverse_v(RationalPatch& patch) {
  for (int i = 0; i < patch.count_u; ++i) {
    auto row = patch.points.begin() + static_cast<std::ptrdiff_t>(i) * patch.count_v;
    std::reverse(row, row + patch.count_v);
  }
}

}  // namespace

// Each set is parsed once per process and copied out: a scene of thousands of teapots
// would otherwise spend most of its load time in strtod (bench_scene, 3125 teapots).
std::vector<RationalPatch> teapot() {
  static const std::vector<RationalPatch> parsed = [] {
    std::vector<RationalPatch> patches = parse_teaset(teaset_data::kTeapot, "teapot");
    for (RationalPatch& patch : patches) reverse_v(patch);
    return patches;
  }();
  return parsed;
}

std::vector<RationalPatch> teacup() {
  static const std::vector<RationalPatch> parsed =
      parse_teaset(teaset_data::kTeacup, "teacup");
  return parsed;
}

std::vector<RationalPatch> teaspoon() {
  static const std::vector<RationalPatch> parsed =
      parse_teaset(teaset_data::kTeaspoon, "teaspoon");
  return parsed;
}

}  // namespace rbsim
