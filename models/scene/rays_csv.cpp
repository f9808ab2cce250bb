#include "scene/rays_csv.h"

#include <cmath>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "scene/input_error.h"

namespace rbsim {

// The hit's columns, then the kInCsv counters in table order (intersect.h).
const char* const kRaysOutputHeader = [] {
  static const std::string header = [] {
    std::string h = "hit,t,u,v,patch,px,py,pz,nx,ny,nz";
    for (const RayCounterField& f : kRayCounterFields)
      if (f.in(kInCsv)) h += std::string(",") + f.name;
    return h;
  }();
  return header.c_str();
}();

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

}  // namespace

std::vector<Ray> parse_rays_csv(const std::string& text, const std::string& source_name) {
  static const char* const kNames[] = {"ox", "oy", "oz", "dx", "dy", "dz"};
  std::vector<std::string_view> lines;
  std::string_view rest(text);
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF files
    lines.push_back(line);
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
  // Trailing blank lines are the end of the file; blank lines before data are errors.
  while (!lines.empty() && trim(lines.back()).empty()) lines.pop_back();
  if (lines.empty()) throw InputError::at(source_name, 1, "empty file (expected header " +
                                                              std::string(kRaysInputHeader) + ")");
  const auto header = split_fields(lines[0]);
  bool header_ok = header.size() == 6;
  for (std::size_t c = 0; header_ok && c < 6; ++c) header_ok = header[c] == kNames[c];
  if (!header_ok) {
    throw InputError::at(source_name, 1, fmt::format("header must be {}, got '{}'",
                                                     kRaysInputHeader, lines[0]));
  }
  std::vector<Ray> rays;
  rays.reserve(lines.size() - 1);
  for (std::size_t n = 1; n < lines.size(); ++n) {
    const int line_no = static_cast<int>(n) + 1;
    const auto fields = split_fields(lines[n]);
    if (fields.size() != 6) {
      throw InputError::at(source_name, line_no,
                           fmt::format("expected 6 columns, got {}", fields.size()));
    }
    double v[6];
    for (std::size_t c = 0; c < 6; ++c) {
      if (!parse_finite_double(fields[c], v[c])) {
        throw InputError::at(source_name, line_no,
                             fmt::format("column {}: expected a finite number, got '{}'",
                                         kNames[c], fields[c]));
      }
    }
    Ray ray;
    ray.origin = Vec3(v[0], v[1], v[2]);
    ray.direction = Vec3(v[3], v[4], v[5]);
    if (v[3] == 0.0 && v[4] == 0.0 && v[5] == 0.0) {
      throw InputError::at(source_name, line_no, "zero direction");
    }
    rays.push_back(ray);
  }
  return rays;
}

std::vector<Ray> load_rays_csv(const std::string& path) {
  return parse_rays_csv(read_text_file(path), path);
}

void append_ray_row(std::string& out, const SceneHit& h, const RayCounters& c) {
  fmt::format_to(std::back_inserter(out),
                 "{:d},{:.17g},{:.17g},{:.17g},{:d},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
                 "{:.17g}",
                 h.hit ? 1 : 0, h.t, h.u, h.v, h.patch, h.point.x, h.point.y, h.point.z,
                 h.normal.x, h.normal.y, h.normal.z);
  for (const RayCounterField& f : kRayCounterFields) {
    if (!f.in(kInCsv)) continue;
    out += ',';
    out += fmt::format_int(c.*f.member).c_str();
  }
  out += '\n';
}

}  // namespace rbsim
