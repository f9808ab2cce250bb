#include "scene/iges_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <utility>

#include <fmt/format.h>
#include <glm/mat4x4.hpp>

#include "golden/shapes.h"
#include "scene/input_error.h"
#include "scene/resource_limits.h"

namespace rbsim {
namespace {

constexpr std::size_t kColumns = 80;
constexpr std::size_t kSectionColumn = 72;  // column 73, 0-based
constexpr std::size_t kDataColumns = 64;    // P data: columns 1-64
constexpr int kTransformEntity = 124;
constexpr int kSurfaceEntity = 128;

struct Line {
  std::string text;  // padded to 80 columns
  int number = 0;    // physical line in the file
};

struct DEntry {
  int sequence = 0;  // D sequence number of the first line (odd): the DE pointer
  int line = 0;      // physical line of the first line
  int type = 0;
  int p_start = 0;   // first P line (P sequence number)
  int transform = 0; // DE pointer of a 124, 0 = none
  int p_count = 0;
};

// A free-format parameter with the physical line it starts on.
struct Param {
  std::string text;  // blanks removed (outside Hollerith strings)
  int line = 0;
};

std::string strip_blanks(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c != ' ') out += c;
  }
  return out;
}

[[noreturn]] void fail_at(const std::string& source, int line, const std::string& problem) {
  throw InputError::at(source, line, problem);
}

// Integer field `index` (1-based, 8 columns each) of a D line; blank = the default 0.
int d_field(const Line& l, int index, const char* name, const std::string& source) {
  const std::string text = strip_blanks(std::string_view(l.text).substr(8 * (index - 1), 8));
  long long value = 0;
  if (text.empty()) return 0;
  if (!parse_integer(text, value) || value < -99999999 || value > 99999999) {
    fail_at(source, l.number,
            fmt::format("D entry field {} ({}, columns {}-{}): expected an integer, got '{}'",
                        index, name, 8 * (index - 1) + 1, 8 * index, text));
  }
  return static_cast<int>(value);
}

struct IgesSections {
  std::vector<Line> start, global, directory, parameters, terminate;
};

// The file's physical lines: LF or CRLF ends, the last line with or without one, trailing
// blank lines dropped.
std::vector<Line> physical_lines(const std::string& text) {
  std::vector<Line> lines;
  std::size_t pos = 0;
  int number = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string row = text.substr(pos, end - pos);
    if (!row.empty() && row.back() == '\r') row.pop_back();
    lines.push_back({row, ++number});
    pos = end + 1;
  }
  while (!lines.empty() && strip_blanks(lines.back().text).empty()) lines.pop_back();
  return lines;
}

// Every line: at most 80 columns (padded to 80), a section letter in column 73, sections in
// the order S, G, D, P, T, sequence numbers 1, 2, 3, ... within each section.
IgesSections sort_lines(std::vector<Line> lines, const std::string& source) {
  static const std::string kOrder = "SGDPT";
  IgesSections out;
  std::vector<Line>* targets[] = {&out.start, &out.global, &out.directory, &out.parameters,
                                  &out.terminate};
  std::size_t section = 0;
  for (Line& l : lines) {
    while (l.text.size() > kColumns && l.text.back() == ' ') l.text.pop_back();
    if (l.text.size() > kColumns) fail_at(source, l.number, "line longer than 80 columns");
    if (l.text.size() <= kSectionColumn) {
      fail_at(source, l.number,
              fmt::format("line of {} columns: columns 73-80 must hold the section letter and "
                          "sequence number",
                          l.text.size()));
    }
    l.text.resize(kColumns, ' ');
    const char letter = l.text[kSectionColumn];
    if (letter == 'C' || letter == 'B' || letter == 'F') {
      fail_at(source, l.number,
              "compressed or binary IGES is not supported (ASCII fixed format only)");
    }
    const std::size_t rank = kOrder.find(letter);
    if (rank == std::string::npos) {
      fail_at(source, l.number,
              fmt::format("column 73: expected a section letter S, G, D, P or T, got '{}'",
                          letter));
    }
    if (rank < section) {
      fail_at(source, l.number,
              fmt::format("{} line after the {} section (order is S, G, D, P, T)", letter,
                          kOrder[section]));
    }
    section = rank;
    std::vector<Line>& target = *targets[rank];
    long long seq = 0;
    const std::string field = strip_blanks(std::string_view(l.text).substr(73, 7));
    if (!parse_integer(field, seq) || seq != static_cast<long long>(target.size()) + 1) {
      fail_at(source, l.number,
              fmt::format("{} section sequence number '{}', expected {}", letter, field,
                          target.size() + 1));
    }
    target.push_back(std::move(l));
  }
  return out;
}

// The T line's four counts (columns 1-32: S0000001G0000003D0000034P0000052) against the
// sections' lengths.
void check_counts(const IgesSections& s, const std::string& source) {
  const Line& t = s.terminate.front();
  const std::pair<char, std::size_t> sections[] = {{'S', s.start.size()},
                                                   {'G', s.global.size()},
                                                   {'D', s.directory.size()},
                                                   {'P', s.parameters.size()}};
  for (std::size_t k = 0; k < 4; ++k) {
    const auto [letter, lines] = sections[k];
    const std::string field = t.text.substr(8 * k, 8);
    long long count = 0;
    if (field[0] != letter || !parse_integer(strip_blanks(field.substr(1)), count)) {
      fail_at(source, t.number,
              fmt::format("T section columns {}-{}: expected '{}' and the {} section's line "
                          "count, got '{}'",
                          8 * k + 1, 8 * k + 8, letter, letter, field));
    }
    if (count != static_cast<long long>(lines)) {
      fail_at(source, t.number,
              fmt::format("T section counts {} {} lines, the file has {}{}", count, letter, lines,
                          lines < static_cast<std::size_t>(count) ? " (cut short?)" : ""));
    }
  }
}

// Every D entry's parameter data inside the P section, each of its P lines pointing back at
// it (columns 66-72).
void check_pointers(const IgesSections& s, const std::string& source) {
  if (s.directory.size() % 2 != 0) {
    fail_at(source, s.directory.back().number,
            "D section ends in the middle of an entry (two lines each)");
  }
  const int n = static_cast<int>(s.parameters.size());
  for (std::size_t k = 0; k < s.directory.size(); k += 2) {
    const Line& a = s.directory[k];
    const int sequence = static_cast<int>(k) + 1;
    const int p_start = d_field(a, 2, "parameter data", source);
    const int p_count = d_field(s.directory[k + 1], 4, "parameter line count", source);
    if (p_start < 1 || p_count < 1 || p_start + p_count - 1 > n) {
      fail_at(source, a.number,
              fmt::format("D entry {}: parameter data lines {}..{} outside the P section (1..{})",
                          sequence, p_start, p_start + p_count - 1, n));
    }
    for (int p = p_start; p < p_start + p_count; ++p) {
      const Line& l = s.parameters[static_cast<std::size_t>(p - 1)];
      long long owner = 0;
      const std::string field = strip_blanks(std::string_view(l.text).substr(65, 7));
      if (!parse_integer(field, owner) || owner != sequence) {
        fail_at(source, l.number,
                fmt::format("P line belongs to D entry '{}', expected {} (columns 66-72)", field,
                            sequence));
      }
    }
  }
}

// The checks of iges_reader.h's check_iges_structure, in file order where they can be.
IgesSections iges_sections(const std::string& text, const std::string& source) {
  std::vector<Line> lines = physical_lines(text);
  if (lines.empty()) fail_at(source, 0, "empty file");
  const int last = lines.back().number;
  IgesSections s = sort_lines(std::move(lines), source);
  if (s.global.empty()) fail_at(source, 0, "no G (global) section");
  if (s.directory.empty()) fail_at(source, 0, "no D (directory entry) section");
  if (s.terminate.empty()) {
    fail_at(source, last, "the file ends without the T (terminate) section: cut short?");
  }
  if (s.terminate.size() > 1) {
    fail_at(source, s.terminate[1].number, "more than one T (terminate) line");
  }
  check_pointers(s, source);
  check_counts(s, source);
  return s;
}

class IgesReader {
 public:
  explicit IgesReader(std::string source) : source_(std::move(source)) {}

  IgesSurfaces read(const std::string& text) {
    split_sections(text);
    read_global();
    read_directory();
    IgesSurfaces out;
    std::map<int, int> skipped;  // type -> count
    int skipped_with_transform = 0;
    for (const DEntry& d : entries_) {
      if (d.type == kSurfaceEntity) {
        out.patches.push_back(surface(d));
        out.lines.push_back(d.line);
        out.d_numbers.push_back(d.sequence);
      } else if (d.type != kTransformEntity) {
        ++skipped[d.type];
        ++out.skipped_entities;
        if (d.transform != 0) ++skipped_with_transform;
      }
    }
    if (out.patches.empty()) fail(0, "no rational B-spline surface (entity 128) in the file");
    if (out.skipped_entities > 0) {
      std::string types;
      for (const auto& kv : skipped) types += (types.empty() ? "" : ", ") + std::to_string(kv.first);
      std::string w = fmt::format("{}: skipped {} entities of types {}", source_,
                                  out.skipped_entities, types);
      if (skipped_with_transform > 0) {
        w += fmt::format(" ({} of them carry a transform, not applied to what they reference)",
                         skipped_with_transform);
      }
      out.warnings.push_back(w);
    }
    return out;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& problem) const {
    throw InputError::at(source_, line, problem);
  }

  // ---- sections -------------------------------------------------------------------------
  void split_sections(const std::string& text) {
    IgesSections sections = iges_sections(text, source_);
    global_ = std::move(sections.global);
    directory_ = std::move(sections.directory);
    parameters_ = std::move(sections.parameters);
  }

  // G fields 1 and 2: the delimiters every free-format record uses.
  void read_global() {
    std::string g;
    std::vector<int> line_of;
    for (const Line& l : global_) {
      g += l.text.substr(0, kSectionColumn);
      line_of.insert(line_of.end(), kSectionColumn, l.number);
    }
    std::size_t pos = 0;
    auto skip = [&] {
      while (pos < g.size() && g[pos] == ' ') ++pos;
    };
    // Field 1 is "1Hc" or empty (then ','); field 2 likewise with ';' as its default.
    auto delimiter = [&](const char* what, char fallback, char separator) {
      skip();
      const int line = line_of[std::min(pos, line_of.size() - 1)];
      if (pos + 2 < g.size() && g[pos] == '1' && (g[pos + 1] == 'H' || g[pos + 1] == 'h')) {
        const char c = g[pos + 2];
        pos += 3;
        skip();
        return std::pair<char, int>(c, line);
      }
      if (pos < g.size() && (g[pos] == separator || g[pos] == fallback)) {
        return std::pair<char, int>(fallback, line);
      }
      fail(line, fmt::format("global section: field {}: expected 1Hc or an empty field",
                             what));
    };
    const auto [pd, pd_line] = delimiter("1 (parameter delimiter)", ',', ',');
    if (pos >= g.size() || g[pos] != pd) {
      fail(pd_line, fmt::format("global section: expected the parameter delimiter '{}' after "
                                "field 1",
                                pd));
    }
    ++pos;
    const auto [rd, rd_line] = delimiter("2 (record delimiter)", ';', pd);
    if (pd == rd || pd == ' ' || rd == ' ') {
      fail(rd_line, fmt::format("global section: delimiters '{}' and '{}' must be distinct "
                                "non-blank characters",
                                pd, rd));
    }
    param_delim_ = pd;
    record_delim_ = rd;
  }

  // ---- directory ------------------------------------------------------------------------
  int field(const Line& l, int index, const char* name) const {
    return d_field(l, index, name, source_);
  }

  void read_directory() {
    for (std::size_t k = 0; k < directory_.size(); k += 2) {
      const Line& a = directory_[k];
      const Line& b = directory_[k + 1];
      DEntry d;
      d.sequence = static_cast<int>(k) + 1;
      d.line = a.number;
      d.type = field(a, 1, "entity type");
      d.p_start = field(a, 2, "parameter data");
      d.transform = field(a, 7, "transformation matrix");
      d.p_count = field(b, 4, "parameter line count");
      const int type2 = field(b, 1, "entity type");
      if (type2 != d.type) {
        fail(b.number, fmt::format("D entry: entity type {} on its second line, {} on its first",
                                   type2, d.type));
      }
      entries_.push_back(d);
    }
  }

  const DEntry& entry(int pointer, int line, const char* what) const {
    if (pointer < 1 || pointer % 2 == 0 || pointer > static_cast<int>(directory_.size())) {
      fail(line, fmt::format("{} {}: not a D entry (odd D sequence number 1..{})", what, pointer,
                             directory_.size() - 1));
    }
    return entries_[static_cast<std::size_t>(pointer - 1) / 2];
  }

  // ---- parameter data -------------------------------------------------------------------
  // The free-format parameters of one entity; the first is its type number.
  std::vector<Param> params(const DEntry& d) const {
    // iges_sections checked the range and every line's owner.
    std::string text;
    std::vector<int> line_of;
    for (int k = d.p_start; k < d.p_start + d.p_count; ++k) {
      const Line& l = parameters_[static_cast<std::size_t>(k - 1)];
      text += l.text.substr(0, kDataColumns);
      line_of.insert(line_of.end(), kDataColumns, l.number);
    }
    std::vector<Param> out;
    std::size_t pos = 0;
    while (true) {
      while (pos < text.size() && text[pos] == ' ') ++pos;
      if (pos >= text.size()) {
        fail(line_of.back(), fmt::format("entity {} (D {}): parameter data ends without the "
                                         "record delimiter '{}'",
                                         d.type, d.sequence, record_delim_));
      }
      Param p;
      p.line = line_of[pos];
      std::size_t digits = pos;
      while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) {
        ++digits;
      }
      if (digits > pos && digits < text.size() && (text[digits] == 'H' || text[digits] == 'h')) {
        // Hollerith string nnH...: nn characters taken verbatim, delimiters included.
        long long length = 0;
        if (!parse_integer(text.substr(pos, digits - pos), length) ||
            static_cast<std::size_t>(length) > text.size() - digits - 1) {
          fail(p.line, "Hollerith string runs past the entity's parameter data");
        }
        p.text = text.substr(digits + 1, static_cast<std::size_t>(length));
        pos = digits + 1 + static_cast<std::size_t>(length);
        while (pos < text.size() && text[pos] == ' ') ++pos;
      } else {
        const std::size_t end = text.find_first_of(std::string{param_delim_, record_delim_}, pos);
        p.text = strip_blanks(std::string_view(text).substr(
            pos, (end == std::string::npos ? text.size() : end) - pos));
        pos = end == std::string::npos ? text.size() : end;
      }
      if (pos >= text.size()) continue;  // reported as a missing record delimiter above
      const char delim = text[pos++];
      if (delim != param_delim_ && delim != record_delim_) {
        fail(line_of[pos - 1], fmt::format("expected '{}' or '{}' after a parameter, got '{}'",
                                           param_delim_, record_delim_, delim));
      }
      out.push_back(std::move(p));
      if (delim == record_delim_) break;
    }
    long long type = 0;
    if (!parse_integer(out.front().text, type) || type != d.type) {
      fail(out.front().line, fmt::format("parameter data starts with '{}', expected the entity "
                                         "type {} of D entry {}",
                                         out.front().text, d.type, d.sequence));
    }
    return out;
  }

  // Typed reads of parameter `index` (1-based after the type number).
  class Params {
   public:
    Params(const IgesReader& reader, const DEntry& d)
        : reader_(reader), d_(d), p_(reader.params(d)) {}

    std::size_t size() const { return p_.size() - 1; }
    const Param& at(std::size_t index, const std::string& name) const {
      if (index >= p_.size()) {
        reader_.fail(p_.back().line,
                     fmt::format("entity {} (D {}): parameter {} ({}) missing: the record has {}",
                                 d_.type, d_.sequence, index, name, size()));
      }
      return p_[index];
    }
    double real(std::size_t index, const std::string& name) const {
      const Param& p = at(index, name);
      std::string t = p.text;
      if (!t.empty() && t[0] == '+') t.erase(0, 1);
      std::replace(t.begin(), t.end(), 'D', 'E');  // FORTRAN double exponent: 1.0D0
      std::replace(t.begin(), t.end(), 'd', 'e');
      double value = 0.0;
      if (!parse_finite_double(t, value)) {
        reader_.fail(p.line, fmt::format("entity {} (D {}) parameter {} ({}): expected a real "
                                         "number, got {}",
                                         d_.type, d_.sequence, index, name, shown(p)));
      }
      return value;
    }
    int integer(std::size_t index, const std::string& name, int lo, int hi) const {
      const Param& p = at(index, name);
      long long value = 0;
      const std::string t = !p.text.empty() && p.text[0] == '+' ? p.text.substr(1) : p.text;
      if (!parse_integer(t, value) || value < lo || value > hi) {
        reader_.fail(p.line, fmt::format("entity {} (D {}) parameter {} ({}): expected an "
                                         "integer in {}..{}, got {}",
                                         d_.type, d_.sequence, index, name, lo, hi, shown(p)));
      }
      return static_cast<int>(value);
    }

   private:
    // A defaulted (empty) field has no value for the parameters an entity 128 requires.
    static std::string shown(const Param& p) {
      return p.text.empty() ? "an empty (defaulted) field" : "'" + p.text + "'";
    }
    const IgesReader& reader_;
    const DEntry& d_;
    std::vector<Param> p_;
  };

  // ---- entities -------------------------------------------------------------------------
  // Entity 124: x' = R·x + T, parameters R11 R12 R13 T1 R21 R22 R23 T2 R31 R32 R33 T3.
  glm::dmat4 matrix(const DEntry& d) const {
    const Params p(*this, d);
    glm::dmat4 m(1.0);
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 4; ++col) {
        const std::size_t index = static_cast<std::size_t>(row * 4 + col + 1);
        const std::string name = col < 3 ? fmt::format("R{}{}", row + 1, col + 1)
                                         : fmt::format("T{}", row + 1);
        m[col][row] = p.real(index, name);  // glm is column-major
      }
    }
    return m;
  }

  // The composite transform of an entity: its 124, then that 124's own 124, and so on.
  std::optional<glm::dmat4> transform_chain(const DEntry& d) const {
    std::optional<glm::dmat4> total;
    const DEntry* current = &d;
    std::set<int> seen;
    while (current->transform != 0) {
      const DEntry& t = entry(current->transform, current->line, "transformation pointer");
      if (t.type != kTransformEntity) {
        fail(current->line, fmt::format("transformation pointer {} names entity {}, not 124",
                                        current->transform, t.type));
      }
      if (!seen.insert(t.sequence).second) {
        fail(t.line, fmt::format("transformation chain through D {} loops", t.sequence));
      }
      const glm::dmat4 m = matrix(t);
      total = total ? m * *total : m;
      current = &t;
    }
    return total;
  }

  RationalPatch surface(const DEntry& d) const {
    const Params p(*this, d);
    constexpr int kMaxIndex = 100000;
    const int k1 = p.integer(1, "K1", 0, kMaxIndex);
    const int k2 = p.integer(2, "K2", 0, kMaxIndex);
    const int m1 = p.integer(3, "M1", 0, kMaxOrder * 4);
    const int m2 = p.integer(4, "M2", 0, kMaxOrder * 4);
    for (std::size_t prop = 5; prop <= 9; ++prop) {
      p.integer(prop, fmt::format("PROP{}", prop - 4), 0, 1);
    }
    const std::size_t count_u = static_cast<std::size_t>(k1) + 1;
    const std::size_t count_v = static_cast<std::size_t>(k2) + 1;
    const std::size_t n_s = count_u + static_cast<std::size_t>(m1) + 1;
    const std::size_t n_t = count_v + static_cast<std::size_t>(m2) + 1;
    const std::size_t n_w = count_u * count_v;
    if (n_w > limit(LimitId::patch_points)) {
      fail(d.line, limit_problem(LimitId::patch_points,
                                 fmt::format("entity 128: a {} x {} net", count_u, count_v), n_w));
    }
    const std::size_t needed = 9 + n_s + n_t + 4 * n_w + 4;
    if (p.size() < needed) {
      p.at(needed, "U0..V1");  // throws naming the record's last line
    }
    std::size_t index = 10;
    auto reals = [&](std::size_t n, const char* name) {
      std::vector<double> out;
      out.reserve(n);
      for (std::size_t k = 0; k < n; ++k) out.push_back(p.real(index++, name));
      return out;
    };
    std::vector<double> knots_s = reals(n_s, "knot S");
    std::vector<double> knots_t = reals(n_t, "knot T");
    const std::vector<double> weights = reals(n_w, "weight");
    std::vector<std::vector<glm::dvec4>> net(count_u, std::vector<glm::dvec4>(count_v));
    for (std::size_t k = 0; k < n_w; ++k) {
      const double x = p.real(index++, "X");
      const double y = p.real(index++, "Y");
      const double z = p.real(index++, "Z");
      net[k % count_u][k / count_u] = glm::dvec4(x, y, z, weights[k]);  // i varies fastest
    }
    const std::size_t domain_index = index;
    const double u0 = p.real(index++, "U0");
    const double u1 = p.real(index++, "U1");
    const double v0 = p.real(index++, "V0");
    const double v1 = p.real(index++, "V1");
    if (k1 >= m1 && k2 >= m2) {  // otherwise make_patch reports the short net
      check_domain(p.at(domain_index, "U0").line, d, 'U', u0, u1, knots_s[m1], knots_s[k1 + 1]);
      check_domain(p.at(domain_index, "U0").line, d, 'V', v0, v1, knots_t[m2], knots_t[k2 + 1]);
    }
    try {
      RationalPatch patch = make_patch(m1 + 1, m2 + 1, std::move(knots_s), std::move(knots_t), net);
      if (const auto m = transform_chain(d)) {
        transform_patch(patch, *m);
        validate(patch);  // a transform can overflow coordinates
      }
      return patch;
    } catch (const GeometryError& e) {
      fail(d.line, fmt::format("entity 128 (D {}): {}", d.sequence, e.what()));
    }
  }

  void check_domain(int line, const DEntry& d, char dir, double a, double b, double lo,
                    double hi) const {
    const double tol = 1e-9 * std::max(1.0, std::abs(hi - lo));
    if (std::abs(a - lo) > tol || std::abs(b - hi) > tol) {
      fail(line, fmt::format("entity 128 (D {}): {}0..{}1 = [{}, {}] differs from the knot "
                             "domain [{}, {}] (a sub-range is not supported)",
                             d.sequence, dir, dir, a, b, lo, hi));
    }
  }

  std::string source_;
  std::vector<Line> global_, directory_, parameters_;
  std::vector<DEntry> entries_;
  char param_delim_ = ',';
  char record_delim_ = ';';
};

}  // namespace

IgesSurfaces parse_iges(const std::string& text, const std::string& source_name) {
  return IgesReader(source_name).read(text);
}

void check_iges_structure(const std::string& text, const std::string& source_name) {
  iges_sections(text, source_name);
}

IgesSurfaces load_iges(const std::string& path) {
  return parse_iges(read_text_file(path), path);
}

}  // namespace rbsim
