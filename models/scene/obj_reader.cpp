#include "scene/obj_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "scene/input_error.h"
#include "scene/resource_limits.h"

namespace rbsim {
namespace {

struct Token {
  std::string text;
  int line = 0;
};
using Statement = std::vector<Token>;  // keyword first

// Splits the text into statements: `#` starts a comment, a trailing `\` joins the next
// line (spec "General statement" syntax). Every token keeps its own physical line.
std::vector<Statement> split_statements(const std::string& text) {
  std::vector<Statement> out;
  Statement current;
  int line = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line;
    std::string_view row(text.data() + pos, end - pos);
    const std::size_t hash = row.find('#');
    if (hash != std::string_view::npos) row = row.substr(0, hash);
    std::size_t i = 0;
    while (i < row.size()) {
      while (i < row.size() && std::isspace(static_cast<unsigned char>(row[i]))) ++i;
      std::size_t j = i;
      while (j < row.size() && !std::isspace(static_cast<unsigned char>(row[j]))) ++j;
      if (j > i) current.push_back({std::string(row.substr(i, j - i)), line});
      i = j;
    }
    const bool continued = !current.empty() && current.back().text == "\\";
    if (continued) {
      current.pop_back();
    } else if (!current.empty()) {
      out.push_back(std::move(current));
      current.clear();
    }
    pos = end + 1;
  }
  if (!current.empty()) out.push_back(std::move(current));
  return out;
}

enum class Basis { none, bezier, bspline };

struct ParmVector {
  std::vector<double> values;
  int line = 0;
};

// One `surf ... end` block with the attribute state in force at its `surf`.
// The free-form state that `cstype` and `deg` set for the surf and curv2 blocks after them.
struct FreeForm {
  Basis basis = Basis::none;
  bool rational = false;
  int deg_u = -1, deg_v = -1;
};

struct SurfBlock {
  int line = 0;
  FreeForm form;  // in force at the block
  double s0 = 0, s1 = 0, t0 = 0, t1 = 0;
  std::vector<Token> vertices;       // control vertex references as written
  std::vector<long long> indices;    // 1-based absolute (negatives already resolved)
  std::optional<ParmVector> parm_u, parm_v;
  // `trim` (outer) and `hole` loops: each a list of (u0, u1, curv2 index) segments.
  struct Segment {
    double u0 = 0, u1 = 0;
    long long curve = 0;  // 1-based index of a curv2
    int line = 0;
  };
  std::vector<std::vector<Segment>> loops;
};

// One `curv2 ... end` block: a curve in a surface's (u, v) domain over `vp` vertices.
struct Curve2Block {
  int line = 0;
  Basis basis = Basis::none;
  bool rational = false;
  int deg = -1;
  std::vector<Token> vertices;
  std::vector<long long> indices;  // 1-based into the vp list
  std::optional<ParmVector> parm;
};

// Statements a surface file may contain that carry nothing for the chip.
const std::set<std::string>& skipped_statements() {
  static const std::set<std::string> names = {
      "vt",     "vn",       "f",   "fo",         "l",         "p",      "curv",
      "g",        "o",        "s",   "mg",         "usemtl",    "mtllib", "ctech",
      "stech",  "bevel",    "c_interp", "d_interp", "lod",   "shadow_obj", "trace_obj",
      "maplib", "usemap",   "con",      "call", "csh",       "res",       "bmat",   "step"};
  return names;
}

class ObjReader {
 public:
  explicit ObjReader(std::string source) : source_(std::move(source)) {}

  ObjSurfaces read(const std::string& text) {
    for (const Statement& st : split_statements(text)) statement(st);
    if (block_ != Block::none) {
      fail(block_line_, fmt::format("'{}' has no 'end'", block_ == Block::surf ? "surf" : "curv"));
    }
    ObjSurfaces out;
    bool trimmed = false;
    for (const SurfBlock& s : surfs_) {
      out.patches.push_back(build(s));
      out.lines.push_back(s.line);
      out.trims.push_back(trim_of(s, out.patches.back()));
      trimmed = trimmed || !s.loops.empty();
    }
    if (!trimmed) out.trims.clear();
    if (out.patches.empty()) fail(0, "no free-form surface (surf ... end) in the file");
    if (special_curves_ > 0 || special_points_ > 0) {
      out.warnings.push_back(fmt::format("{}: ignored {} special curves (scrv) and {} special "
                                         "points (sp)",
                                         source_, special_curves_, special_points_));
    }
    if (!skipped_.empty()) {
      int total = 0;
      std::string names;
      for (const auto& [name, count] : skipped_) {
        total += count;
        names += (names.empty() ? "" : ", ") + name;
      }
      out.warnings.push_back(fmt::format("{}: skipped {} statements of kinds {}", source_, total,
                                         names));
    }
    return out;
  }

 private:
  enum class Block { none, surf, curve, curve2 };

  [[noreturn]] void fail(int line, const std::string& problem) const {
    throw InputError::at(source_, line, problem);
  }

  double number(const Token& t, const char* what) const {
    double value = 0.0;
    if (!parse_finite_double(t.text, value)) {
      fail(t.line, fmt::format("{}: expected a finite number, got '{}'", what, t.text));
    }
    return value;
  }
  int small_int(const Token& t, const char* what) const {
    long long value = 0;
    if (!parse_integer(t.text, value) || value < 0 || value > 1000) {
      fail(t.line, fmt::format("{}: expected an integer in 0..1000, got '{}'", what, t.text));
    }
    return static_cast<int>(value);
  }

  void statement(const Statement& st) {
    const std::string& key = st[0].text;
    const int line = st[0].line;
    if (block_ != Block::none) {
      body_statement(st);
      return;
    }
    if (key == "v") {
      if (st.size() != 4 && st.size() != 5) {
        fail(line, fmt::format("v: expected x y z [w], got {} values", st.size() - 1));
      }
      glm::dvec4 v(number(st[1], "v x"), number(st[2], "v y"), number(st[3], "v z"), 1.0);
      if (st.size() == 5) v.w = number(st[4], "v w");  // spec: w defaults to 1
      vertices_.push_back(v);
    } else if (key == "vp") {
      if (st.size() != 3 && st.size() != 4) {
        fail(line, fmt::format("vp: expected u v [w], got {} values", st.size() - 1));
      }
      glm::dvec3 p(number(st[1], "vp u"), number(st[2], "vp v"), 1.0);
      if (st.size() == 4) p.z = number(st[3], "vp w");
      param_vertices_.push_back(p);
    } else if (key == "cstype") {
      std::size_t i = 1;
      const bool rational = st.size() > 1 && st[1].text == "rat";
      if (rational) ++i;
      if (st.size() != i + 1) fail(line, "cstype: expected [rat] bezier|bspline");
      const std::string& type = st[i].text;
      if (type == "bezier") {
        form_.basis = Basis::bezier;
      } else if (type == "bspline") {
        form_.basis = Basis::bspline;
      } else if (type == "bmatrix" || type == "cardinal" || type == "taylor") {
        fail(st[i].line, fmt::format("cstype {}: unsupported (only bezier and bspline convert "
                                     "to rational B-spline patches)",
                                     type));
      } else {
        fail(st[i].line, fmt::format("cstype: unknown type '{}'", type));
      }
      form_.rational = rational;
    } else if (key == "deg") {
      if (st.size() != 2 && st.size() != 3) fail(line, "deg: expected du [dv]");
      form_.deg_u = small_int(st[1], "deg");
      form_.deg_v = st.size() == 3 ? small_int(st[2], "deg") : -1;
    } else if (key == "surf") {
      surf(st);
    } else if (key == "curv2") {
      curve2(st);
    } else if (key == "curv") {
      ++skipped_[key];
      block_ = Block::curve;
      block_line_ = line;
    } else if (key == "parm" || key == "trim" || key == "hole" || key == "scrv" || key == "sp" ||
               key == "end") {
      fail(line, fmt::format("'{}' outside a surf ... end block", key));
    } else if (skipped_statements().count(key) != 0) {
      ++skipped_[key];
    } else {
      fail(line, fmt::format("unknown statement '{}'", key));
    }
  }

  void surf(const Statement& st) {
    const int line = st[0].line;
    if (st.size() < 5 + 4) {
      fail(line, "surf: expected s0 s1 t0 t1 and at least 4 control vertices");
    }
    SurfBlock s;
    s.line = line;
    s.form = form_;
    s.s0 = number(st[1], "surf s0");
    s.s1 = number(st[2], "surf s1");
    s.t0 = number(st[3], "surf t0");
    s.t1 = number(st[4], "surf t1");
    for (std::size_t k = 5; k < st.size(); ++k) {
      const Token& t = st[k];
      const std::string v = t.text.substr(0, t.text.find('/'));  // v/vt/vn: geometry only
      long long index = 0;
      if (!parse_integer(v, index) || index == 0) {
        fail(t.line, fmt::format("surf: expected a vertex index (1-based, or negative "
                                 "relative), got '{}'",
                                 t.text));
      }
      if (index < 0) {
        // Relative: -1 is the latest vertex read before this statement.
        index += static_cast<long long>(vertices_.size()) + 1;
        if (index < 1) {
          fail(t.line, fmt::format("surf: relative vertex index {} reaches before the first "
                                   "vertex ({} read so far)",
                                   t.text, vertices_.size()));
        }
      }
      s.vertices.push_back(t);
      s.indices.push_back(index);
    }
    if (surfs_.size() >= limit(LimitId::scene_patches)) {
      fail(line, limit_problem(LimitId::scene_patches, "surf: surfaces in this file",
                               surfs_.size() + 1));
    }
    surfs_.push_back(std::move(s));
    block_ = Block::surf;
    block_line_ = line;
  }

  void curve2(const Statement& st) {
    const int line = st[0].line;
    if (st.size() < 3) fail(line, "curv2: expected at least 2 parameter vertices");
    Curve2Block c;
    c.line = line;
    c.basis = form_.basis;
    c.rational = form_.rational;
    c.deg = form_.deg_u;
    for (std::size_t k = 1; k < st.size(); ++k) {
      long long index = 0;
      if (!parse_integer(st[k].text, index) || index == 0) {
        fail(st[k].line, fmt::format("curv2: expected a vp index, got '{}'", st[k].text));
      }
      if (index < 0) index += static_cast<long long>(param_vertices_.size()) + 1;
      if (index < 1 || index > static_cast<long long>(param_vertices_.size())) {
        fail(st[k].line, fmt::format("curv2: vp index {} out of range ({} vp read so far)",
                                     st[k].text, param_vertices_.size()));
      }
      c.vertices.push_back(st[k]);
      c.indices.push_back(index);
    }
    curves_.push_back(std::move(c));
    block_ = Block::curve2;
    block_line_ = line;
  }

  void body_statement(const Statement& st) {
    const std::string& key = st[0].text;
    const int line = st[0].line;
    if (key == "end") {
      block_ = Block::none;
      return;
    }
    if (block_ == Block::curve2) {
      if (key == "parm" && st.size() >= 3 && st[1].text == "u") {
        Curve2Block& c = curves_.back();
        if (c.parm) fail(line, "parm u: given twice for this curv2");
        ParmVector p;
        p.line = line;
        for (std::size_t k = 2; k < st.size(); ++k) p.values.push_back(number(st[k], "parm"));
        c.parm = std::move(p);
        return;
      }
      if (key == "sp") return;
      fail(line, fmt::format("'{}' inside a curv2 body (expected parm u, sp or end)", key));
    }
    if (block_ == Block::curve) {
      // A skipped curve's own body (parm, sp) goes with it.
      if (key == "parm" || key == "sp") return;
      fail(line, fmt::format("'{}' inside a curv/curv2 body (expected parm, sp or end)", key));
    }
    SurfBlock& s = surfs_.back();
    if (key == "parm") {
      if (st.size() < 3 || (st[1].text != "u" && st[1].text != "v")) {
        fail(line, "parm: expected u|v and parameter values");
      }
      std::optional<ParmVector>& target = st[1].text == "u" ? s.parm_u : s.parm_v;
      if (target) fail(line, fmt::format("parm {}: given twice for this surface", st[1].text));
      ParmVector p;
      p.line = line;
      for (std::size_t k = 2; k < st.size(); ++k) p.values.push_back(number(st[k], "parm"));
      target = std::move(p);
    } else if (key == "trim" || key == "hole" || key == "scrv") {
      // Each curve reference is a triple u0 u1 curv2d; a trim or hole is one closed loop.
      if (st.size() < 4 || (st.size() - 1) % 3 != 0) {
        fail(line, fmt::format("{}: expected triples u0 u1 curv2d", key));
      }
      if (key == "scrv") {
        special_curves_ += static_cast<int>((st.size() - 1) / 3);
        return;
      }
      std::vector<SurfBlock::Segment> loop;
      for (std::size_t k = 1; k + 2 < st.size(); k += 3) {
        SurfBlock::Segment seg;
        seg.u0 = number(st[k], "trim u0");
        seg.u1 = number(st[k + 1], "trim u1");
        long long c = 0;
        if (!parse_integer(st[k + 2].text, c) || c == 0) {
          fail(st[k + 2].line, fmt::format("{}: expected a curv2 index, got '{}'", key,
                                           st[k + 2].text));
        }
        seg.curve = c;
        seg.line = st[k + 2].line;
        loop.push_back(seg);
      }
      s.loops.push_back(std::move(loop));
    } else if (key == "sp") {
      special_points_ += static_cast<int>(st.size() - 1);
    } else {
      fail(line, fmt::format("'{}' inside a surf body (expected parm, trim, hole, scrv, sp or "
                             "end)",
                             key));
    }
  }

  // Knot vector of one direction of a surf or curv2 block (errors without a parm line name
  // `block_line`); sets `count` (control points along it).
  std::vector<double> knots(Basis basis, int block_line, const std::optional<ParmVector>& parm,
                            int deg, char dir, int& count) const {
    const int order = deg + 1;
    if (basis == Basis::bspline) {
      if (!parm) fail(block_line, fmt::format("surf: bspline needs 'parm {}' (the knot vector)", dir));
      count = static_cast<int>(parm->values.size()) - order;
      if (count < order) {
        fail(parm->line, fmt::format("parm {}: {} knots, a degree {} B-spline needs at least {}",
                                     dir, parm->values.size(), deg, 2 * order));
      }
      return parm->values;
    }
    // Bézier: breakpoints t_1 < ... < t_p of p-1 segments sharing end points.
    const std::vector<double> breaks = parm ? parm->values : std::vector<double>{0.0, 1.0};
    const int line = parm ? parm->line : block_line;
    if (breaks.size() < 2) {
      fail(line, fmt::format("parm {}: a Bezier surface needs at least 2 values", dir));
    }
    for (std::size_t k = 1; k < breaks.size(); ++k) {
      if (!(breaks[k] > breaks[k - 1])) {
        fail(line, fmt::format("parm {}: Bezier breakpoints must increase ({} after {})", dir,
                               breaks[k], breaks[k - 1]));
      }
    }
    // Checked before the knot vector is built: deg x breakpoints can be billions.
    const std::uint64_t points = static_cast<std::uint64_t>(breaks.size() - 1) * deg + 1;
    if (points > limit(LimitId::patch_points)) {
      fail(line, limit_problem(LimitId::patch_points,
                               fmt::format("parm {}: control points along {}", dir, dir), points));
    }
    count = static_cast<int>(points);
    std::vector<double> out;
    for (std::size_t k = 0; k < breaks.size(); ++k) {
      const bool end = k == 0 || k + 1 == breaks.size();
      out.insert(out.end(), static_cast<std::size_t>(end ? order : deg), breaks[k]);
    }
    return out;
  }

  // The surf range must be the knot domain (see the header: no trimming to a sub-range).
  void check_range(const SurfBlock& s, char dir, double a, double b, double lo, double hi) const {
    const double tol = 1e-9 * std::max(1.0, std::abs(hi - lo));
    if (std::abs(a - lo) > tol || std::abs(b - hi) > tol) {
      fail(s.line, fmt::format("surf: {} range [{}, {}] differs from the knot domain [{}, {}] "
                               "(evaluating a sub-range is not supported)",
                               dir == 'u' ? "s0 s1" : "t0 t1", a, b, lo, hi));
    }
  }

  RationalPatch build(const SurfBlock& s) const {
    const FreeForm& form = s.form;
    if (form.basis == Basis::none) fail(s.line, "surf: missing cstype (bezier or bspline) before it");
    if (form.deg_u < 0 || form.deg_v < 0) fail(s.line, "surf: missing 'deg du dv' before it");
    if (form.deg_u < 1 || form.deg_v < 1) fail(s.line, "surf: degree 0 is not supported (min 1)");
    if (form.deg_u >= kMaxOrder || form.deg_v >= kMaxOrder) {
      fail(s.line, fmt::format("surf: degree {} x {} above the maximum {} (order {})", form.deg_u,
                               form.deg_v, kMaxOrder - 1, kMaxOrder));
    }
    int count_u = 0, count_v = 0;
    std::vector<double> ku = knots(form.basis, s.line, s.parm_u, form.deg_u, 'u', count_u);
    std::vector<double> kv = knots(form.basis, s.line, s.parm_v, form.deg_v, 'v', count_v);
    const std::size_t needed = static_cast<std::size_t>(count_u) * count_v;
    if (needed > limit(LimitId::patch_points)) {
      fail(s.line, limit_problem(LimitId::patch_points,
                                 fmt::format("surf: a {} x {} net", count_u, count_v), needed));
    }
    if (s.indices.size() != needed) {
      fail(s.line, fmt::format("surf: {} control vertices, degrees {}x{} and the parm vectors "
                               "need {} x {} = {}",
                               s.indices.size(), form.deg_u, form.deg_v, count_u, count_v, needed));
    }
    for (std::size_t k = 0; k < s.indices.size(); ++k) {
      if (s.indices[k] > static_cast<long long>(vertices_.size())) {
        fail(s.vertices[k].line, fmt::format("surf: vertex index {} out of range (the file has "
                                             "{} vertices)",
                                             s.vertices[k].text, vertices_.size()));
      }
    }
    std::vector<std::vector<glm::dvec4>> net(static_cast<std::size_t>(count_u),
                                             std::vector<glm::dvec4>(count_v));
    for (int j = 0; j < count_v; ++j) {
      for (int i = 0; i < count_u; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * count_u + i;  // u fastest
        glm::dvec4 p = vertices_[static_cast<std::size_t>(s.indices[k] - 1)];
        if (!form.rational) p.w = 1.0;  // spec: w is used by rational types only
        net[i][j] = p;
      }
    }
    const int order_u = form.deg_u + 1, order_v = form.deg_v + 1;
    // Domain check before make_patch: knot vectors are long enough here.
    if (ku.size() == static_cast<std::size_t>(count_u + order_u) &&
        kv.size() == static_cast<std::size_t>(count_v + order_v)) {
      check_range(s, 'u', s.s0, s.s1, ku[form.deg_u], ku[count_u]);
      check_range(s, 'v', s.t0, s.t1, kv[form.deg_v], kv[count_v]);
    }
    try {
      return make_patch(order_u, order_v, std::move(ku), std::move(kv), net);
    } catch (const GeometryError& e) {
      fail(s.line, fmt::format("surf: {}", e.what()));
    }
  }

  // A curv2 at parameter t: de Boor on the homogeneous (u w, v w, w) points.
  static glm::dvec2 curve_point(int order, const std::vector<double>& knots,
                                const std::vector<glm::dvec3>& points, double t) {
    const int n = static_cast<int>(points.size());
    int span = order - 1;
    while (span < n - 1 && t >= knots[static_cast<std::size_t>(span + 1)]) ++span;
    std::vector<glm::dvec3> d(static_cast<std::size_t>(order));
    for (int j = 0; j < order; ++j) {
      const glm::dvec3& p = points[static_cast<std::size_t>(span - order + 1 + j)];
      d[static_cast<std::size_t>(j)] = glm::dvec3(p.x * p.z, p.y * p.z, p.z);
    }
    for (int r = 1; r < order; ++r) {
      for (int j = order - 1; j >= r; --j) {
        const int i = span - order + 1 + j;
        const double a = knots[static_cast<std::size_t>(i)];
        const double b = knots[static_cast<std::size_t>(i + order - r)];
        const double alpha = b > a ? (t - a) / (b - a) : 0.0;
        d[static_cast<std::size_t>(j)] =
            (1.0 - alpha) * d[static_cast<std::size_t>(j - 1)] + alpha * d[static_cast<std::size_t>(j)];
      }
    }
    const glm::dvec3& h = d[static_cast<std::size_t>(order - 1)];
    return glm::dvec2(h.x / h.z, h.y / h.z);
  }

  // The surface's trim: every loop's segments sampled at kSamples points per knot span
  // they cross; Trim::tolerance is the largest distance found between a chord's
  // midpoint and the curve's point at the mid parameter (a measured bound of the
  // polylines' error, not a guaranteed one).
  Trim trim_of(const SurfBlock& s, const RationalPatch& patch) const {
    Trim trim;
    constexpr int kSamples = 32;
    for (const auto& loop : s.loops) {
      std::vector<glm::dvec2> points;
      for (const SurfBlock::Segment& seg : loop) {
        if (seg.curve < 0 || seg.curve > static_cast<long long>(curves_.size())) {
          fail(seg.line, fmt::format("trim: curv2 {} is not defined ({} curv2 in the file)",
                                     seg.curve, curves_.size()));
        }
        const Curve2Block& c = curves_[static_cast<std::size_t>(seg.curve - 1)];
        if (c.basis == Basis::none || c.deg < 1) {
          fail(c.line, "curv2: needs cstype and deg (degree >= 1) before it");
        }
        int count = 0;
        const std::vector<double> knots = this->knots(c.basis, c.line, c.parm, c.deg, 'u', count);
        if (static_cast<int>(c.indices.size()) != count) {
          fail(c.line, fmt::format("curv2: {} vertices, degree {} and its parm need {}",
                                   c.indices.size(), c.deg, count));
        }
        std::vector<glm::dvec3> pts;
        for (long long i : c.indices) {
          glm::dvec3 p = param_vertices_[static_cast<std::size_t>(i - 1)];
          if (!c.rational) p.z = 1.0;
          pts.push_back(p);
        }
        const int order = c.deg + 1;
        const double lo = knots[static_cast<std::size_t>(order - 1)];
        const double hi = knots[static_cast<std::size_t>(count)];
        if (std::min(seg.u0, seg.u1) < lo || std::max(seg.u0, seg.u1) > hi) {
          fail(seg.line, fmt::format("trim: range [{}, {}] outside the curv2's domain [{}, {}]",
                                     seg.u0, seg.u1, lo, hi));
        }
        const int steps = kSamples * std::max(1, count - order + 1);
        for (int k = 0; k <= steps; ++k) {
          const double t = seg.u0 + (seg.u1 - seg.u0) * k / steps;
          points.push_back(curve_point(order, knots, pts, t));
          if (k > 0) {
            const double tm = seg.u0 + (seg.u1 - seg.u0) * (k - 0.5) / steps;
            const glm::dvec2 mid = 0.5 * (points[points.size() - 2] + points.back());
            const glm::dvec2 d = curve_point(order, knots, pts, tm) - mid;
            trim.tolerance = std::max(trim.tolerance, std::sqrt(d.x * d.x + d.y * d.y));
          }
        }
      }
      trim.add_loop(std::move(points));
    }
    (void)patch;
    trim.finish();
    return trim;
  }

  std::string source_;
  std::vector<glm::dvec4> vertices_;  // x, y, z, w as written
  FreeForm form_;
  Block block_ = Block::none;
  int block_line_ = 0;
  std::vector<SurfBlock> surfs_;
  std::vector<glm::dvec3> param_vertices_;  // vp u v w
  std::vector<Curve2Block> curves_;
  int special_curves_ = 0;
  int special_points_ = 0;
  std::map<std::string, int> skipped_;
};

}  // namespace

ObjSurfaces parse_obj(const std::string& text, const std::string& source_name) {
  return ObjReader(source_name).read(text);
}

ObjSurfaces load_obj(const std::string& path) { return parse_obj(read_text_file(path), path); }

}  // namespace rbsim
