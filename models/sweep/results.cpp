#include "sweep/results.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <fmt/format.h>

#include "scene/output_file.h"
#include "sweep/columns.h"
#include "sweep/provenance.h"

namespace rbsim::sweep {
namespace {

using json = nlohmann::json;

std::string number_text(const json& v) {
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number_float()) return fmt::format("{}", v.get<double>());
  return "";
}

// The value at a dotted path of report.json ("frame.cycles"), or null.
const json* at_path(const json& j, const std::string& path) {
  const json* node = &j;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return node;
}

std::string cell(const json& report, const std::string& path) {
  const json* v = at_path(report, path);
  return v != nullptr ? number_text(*v) : "";
}

json read_report(const fs::path& run_folder) {
  std::ifstream in(run_folder / "report.json");
  return json::parse(in);
}

std::string last_error_line(const fs::path& failed) {
  std::ifstream in(failed);
  std::ostringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

struct Rgbp {
  int width = 0, height = 0;
  std::vector<float> rgb, patch;
};

Rgbp read_rgbp(const fs::path& path) {
  Imf::InputFile exr(path.string().c_str());
  const Imath::Box2i dw = exr.header().dataWindow();
  Rgbp img;
  img.width = dw.max.x - dw.min.x + 1;
  img.height = dw.max.y - dw.min.y + 1;
  const std::size_t n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
  img.rgb.assign(3 * n, 0.0f);
  img.patch.assign(n, -1.0f);
  Imf::FrameBuffer fb;
  const std::size_t row = sizeof(float) * static_cast<std::size_t>(img.width);
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    // Origin shifted so the data window's first pixel lands at element 0.
    char* base = reinterpret_cast<char*>(img.rgb.data() + static_cast<std::size_t>(c) * n);
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, base - dw.min.x * sizeof(float) - dw.min.y * row,
                                   sizeof(float), row));
  }
  char* pbase = reinterpret_cast<char*>(img.patch.data());
  fb.insert("patch", Imf::Slice(Imf::FLOAT, pbase - dw.min.x * sizeof(float) - dw.min.y * row,
                                sizeof(float), row, 1, 1, -1.0));
  exr.setFrameBuffer(fb);
  exr.readPixels(dw.min.y, dw.max.y);
  return img;
}

double value_of(const std::string& text) {
  return text.empty() ? std::numeric_limits<double>::infinity() : std::stod(text);
}

// The rows of `table` grouped by the text of column `by` (first appearance order).
std::vector<std::vector<std::size_t>> groups_of(const Table& table, int by, const std::vector<std::size_t>& rows) {
  std::vector<std::string> keys;
  std::vector<std::vector<std::size_t>> groups;
  for (const std::size_t r : rows) {
    const std::string& key = by < 0 ? std::string() : table.rows[r][static_cast<std::size_t>(by)];
    const auto it = std::find(keys.begin(), keys.end(), key);
    if (it == keys.end()) {
      keys.push_back(key);
      groups.push_back({r});
    } else {
      groups[static_cast<std::size_t>(it - keys.begin())].push_back(r);
    }
  }
  return groups;
}

}  // namespace


int Table::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

ImageError image_error(const fs::path& exr, const fs::path& reference_exr) {
  const Rgbp a = read_rgbp(exr), b = read_rgbp(reference_exr);
  if (a.width != b.width || a.height != b.height) {
    throw std::runtime_error(fmt::format("{}x{} frame against a {}x{} reference", a.width,
                                         a.height, b.width, b.height));
  }
  ImageError e;
  double sum = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = static_cast<double>(a.rgb[i]) - static_cast<double>(b.rgb[i]);
    sum += d * d;
    e.max_abs = std::max(e.max_abs, std::fabs(d));
  }
  e.rmse = a.rgb.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(a.rgb.size()));
  for (std::size_t i = 0; i < a.patch.size(); ++i) e.patch_mismatch += a.patch[i] != b.patch[i] ? 1 : 0;
  return e;
}

Table results_table(const Layout& layout, const SweepPlan& plan, Summary* summary,
                    std::vector<RowBands>* bands) {
  if (bands != nullptr) bands->clear();
  Summary counts;
  // Reports of the finished points (and the reference), read once.
  std::map<std::string, json> reports;
  std::set<std::string> units, area_components, energy_components;
  const auto load = [&](const PlannedPoint& p) {
    const Job job = layout.job(p.id, p.kind);
    if (!p.error.empty() || !finished(job.out)) return;
    try {
      json r = read_report(job.out);
      if (const json* u = at_path(r, "units")) {
        for (auto it = u->begin(); it != u->end(); ++it) units.insert(it.key());
      }
      // report.json's area and energy sections (chip/area_energy.h), their totals aside.
      for (const auto& [group, unit, names] :
           {std::tuple<const char*, std::string, std::set<std::string>*>{"area", "_mm2", &area_components},
            {"energy", "_uj", &energy_components}}) {
        const json* section = at_path(r, group);
        if (section == nullptr || !section->is_object()) continue;
        for (auto it = section->begin(); it != section->end(); ++it) {
          const std::string c = component_of(std::string(group) + "." + it.key(), group, unit);
          if (!c.empty() && c != "total") names->insert(c);
        }
      }
      reports[p.id] = std::move(r);
    } catch (const json::exception&) {
    }
  };
  for (const PlannedPoint& p : plan.points) load(p);
  // Each workload's reference frame, where it finished: workload -> its frame.exr.
  std::map<std::string, fs::path> reference_exr;
  for (const PlannedPoint& ref : plan.references) {
    const Job job = layout.job(ref.id, PointKind::reference);
    if (finished(job.out)) {
      reference_exr[ref.workload] = job.out / "frame.exr";
    } else if (std::find(counts.extra_missing.begin(), counts.extra_missing.end(), "reference " + ref.id) ==
               counts.extra_missing.end()) {
      counts.extra_missing.push_back("reference " + ref.id);
    }
  }
  std::map<std::string, const PlannedPoint*> planned_by_id;
  for (const PlannedPoint& p : plan.points) planned_by_id.emplace(p.id, &p);
  // lt points that an at rerun checks: id -> at point id.
  std::map<std::string, std::string> checked_by;
  for (const PlannedPoint& p : plan.points) {
    if (p.kind == PointKind::check_at) checked_by[p.checks] = p.id;
  }

  Table t;
  t.header = {"point", "status", "error", "workload", "design"};
  t.header.insert(t.header.end(), plan.axes.begin(), plan.axes.end());
  for (const MetricColumn& m : kLeadMetrics) t.header.emplace_back(m.name);
  for (const std::string& u : units) t.header.push_back("utilization." + u);
  for (const MetricColumn& m : kTailMetrics) t.header.emplace_back(m.name);
  for (const std::string& c : area_components) t.header.push_back("area." + c + "_mm2");
  for (const std::string& c : energy_components) t.header.push_back("energy." + c + "_uj");
  if (!checked_by.empty()) {
    t.header.emplace_back("at_cycles");
    t.header.emplace_back("lt_cycle_error");
  }
  // Sampled points (sweep file `sample:`): their figures are estimates, cycles with its 99 %
  // interval (report.json frame.cycles_ci99).
  const bool any_sampled = std::any_of(plan.points.begin(), plan.points.end(),
                                       [](const PlannedPoint& p) { return p.sampled; });
  if (any_sampled) {
    for (const char* m : {"sampled", "cycles_ci99_lo", "cycles_ci99_hi"}) t.header.emplace_back(m);
  }
  // Provenance (sweep/provenance.h): the build and inputs hash the row's run recorded;
  // `stale` when it, or the reference or at run its numbers use, is not the planned one.
  for (const char* m : {"sim_build", "inputs_hash", "provenance"}) t.header.emplace_back(m);
  const auto fresh = [&](const PlannedPoint& planned, const fs::path& folder) {
    const auto known = reports.find(planned.id);
    if (known != reports.end()) return is_fresh(recorded_provenance(known->second), planned);
    try {
      return is_fresh(recorded_provenance(read_report(folder)), planned);
    } catch (const json::exception&) {
      return false;
    }
  };
  std::map<std::string, bool> reference_fresh;  // workload -> its finished reference is the planned one
  for (const PlannedPoint& ref : plan.references) {
    if (reference_exr.count(ref.workload) > 0) {
      reference_fresh[ref.workload] = fresh(ref, layout.job(ref.id, PointKind::reference).out);
    }
  }

  for (const PlannedPoint& p : plan.points) {
    if (p.kind == PointKind::check_at && reports.find(p.id) == reports.end()) {
      counts.extra_missing.push_back("check_at " + p.id);
    }
    if (p.kind != PointKind::point) continue;
    ++counts.points;
    std::vector<std::string> row = {p.id};
    const Job job = layout.job(p.id, p.kind);
    const auto report = reports.find(p.id);
    std::string status = "not_run", error;
    if (!p.error.empty()) {
      status = "failed";
      error = p.error;
    } else if (report != reports.end()) {
      status = "ok";
    } else if (fs::exists(job.failed)) {
      status = "failed";
      error = last_error_line(job.failed);
    }
    (status == "ok" ? counts.ok : status == "failed" ? counts.failed : counts.not_run) += 1;
    row.push_back(status);
    row.push_back(error);
    row.push_back(p.workload);
    row.push_back(p.design);
    row.insert(row.end(), p.axis_values.begin(), p.axis_values.end());
    const std::size_t metrics_start = row.size();
    row.resize(t.header.size());
    if (bands != nullptr) bands->emplace_back();
    if (report == reports.end()) {
      t.rows.push_back(std::move(row));
      continue;
    }
    const json& r = report->second;
    if (bands != nullptr) {
      // Each component's band factor from its interval: low = value / f (chip/area_energy.h).
      for (const auto& [group, unit, names] :
           {std::tuple<const char*, const char*, std::set<std::string>*>{"area", "_mm2", &area_components},
            {"energy", "_uj", &energy_components}}) {
        for (const std::string& component : *names) {
          const std::string key = fmt::format("{}.{}{}", group, component, unit);
          const json* value = at_path(r, key);
          const json* low = at_path(r, key + "_low");
          if (value != nullptr && low != nullptr && value->is_number() && low->is_number() &&
              low->get<double>() > 0)
            bands->back()[key] = value->get<double>() / low->get<double>();
        }
      }
    }
    std::size_t c = metrics_start;
    const auto put = [&](std::string v) { row[c++] = std::move(v); };
    put(cell(r, "frame.cycles"));  // elapsed: the frame's time on the chip, all units together
    put(cell(r, "frame.ray_cycles"));
    long long rays = 0;
    if (const json* k = at_path(r, "frame.rays")) {
      for (const auto& v : *k) rays += v.get<long long>();
    }
    const auto number = [&](const char* path) -> std::optional<double> {
      const json* v = at_path(r, path);
      if (v == nullptr || !v->is_number()) return std::nullopt;
      return v->get<double>();
    };
    const auto text = [](std::optional<double> v) { return v ? fmt::format("{}", *v) : std::string(); };
    const std::optional<double> ray_cycles = number("frame.ray_cycles"), cycles = number("frame.cycles"),
                                clock = number("frame.clock_hz"), area = number("area.total_mm2"),
                                energy = number("energy.total_uj");
    put(ray_cycles && rays > 0 ? text(*ray_cycles / static_cast<double>(rays)) : "");
    put(std::to_string(rays));
    // The time at arch.clock_mhz (report.json frame.clock_hz); golden is untimed.
    std::optional<double> seconds;
    if (cycles && clock && *clock > 0 && *cycles > 0) seconds = *cycles / *clock;
    put(text(seconds));
    put(seconds ? text(static_cast<double>(rays) / *seconds) : "");
    put(cell(r, "area.total_mm2"));
    put(cell(r, "energy.total_uj"));
    const std::optional<double> edp = seconds && energy ? std::optional<double>(*energy * *seconds) : std::nullopt;
    put(seconds && energy ? text(*energy / *seconds * 1e-3) : "");  // uJ / s = 1e-3 mW
    put(text(edp));                                                   // uJ s
    put(edp && area ? text(*edp * *area) : "");                       // uJ s mm2
    for (const std::string& u : units) {
      const json* unit = at_path(r, "units");
      put(unit != nullptr && unit->contains(u) ? number_text((*unit)[u].value("utilization", json())) : "");
    }
    long long stalls = 0;
    bool any_stall = false;
    for (const char* s : {"cp", "path"}) {
      put(cell(r, fmt::format("stacks.{}.offchip_write_bytes", s)));
      put(cell(r, fmt::format("stacks.{}.offchip_read_bytes", s)));
      if (const json* v = at_path(r, fmt::format("stacks.{}.stall_cycles", s))) {
        stalls += v->get<long long>();
        any_stall = true;
      }
    }
    put(any_stall ? std::to_string(stalls) : "");
    put(cell(r, "host_interface.bytes"));
    // A sampled point's picture is its picture point's whole frame (plan.h).
    const fs::path frame = p.picture.empty() ? job.out / "frame.exr"
                                             : layout.job(p.picture, PointKind::picture).out / "frame.exr";
    if (const auto ref = reference_exr.find(p.workload);
        ref != reference_exr.end() && (!p.sampled || !p.picture.empty())) {
      try {
        const ImageError e = image_error(frame, ref->second);
        put(fmt::format("{}", e.rmse));
        put(fmt::format("{}", e.max_abs));
        put(std::to_string(e.patch_mismatch));
      } catch (const std::exception&) {
        c += 3;
      }
    } else {
      c += 3;
    }
    put(cell(r, "host.wall_seconds"));
    put(cell(r, "host_interface.patch_cache_hits"));  // empty without a patch cache
    for (const std::string& component : area_components) put(cell(r, "area." + component + "_mm2"));
    for (const std::string& component : energy_components) put(cell(r, "energy." + component + "_uj"));
    const auto at = checked_by.find(p.id);
    if (!checked_by.empty() && at != checked_by.end()) {
      const auto at_report = reports.find(at->second);
      const json* lt_cycles = at_path(r, "frame.cycles");
      if (at_report != reports.end() && lt_cycles != nullptr) {
        const json* at_cycles = at_path(at_report->second, "frame.cycles");
        if (at_cycles != nullptr && at_cycles->get<double>() > 0) {
          put(number_text(*at_cycles));
          put(fmt::format("{}", lt_cycles->get<double>() / at_cycles->get<double>() - 1.0));
        }
      }
    }
    if (any_sampled) {
      const json* ci = at_path(r, "frame.cycles_ci99");
      const bool interval = p.sampled && ci != nullptr && ci->is_array() && ci->size() == 2;
      row[static_cast<std::size_t>(t.column("sampled"))] = p.sampled ? "true" : "false";
      row[static_cast<std::size_t>(t.column("cycles_ci99_lo"))] = interval ? number_text((*ci)[0]) : "";
      row[static_cast<std::size_t>(t.column("cycles_ci99_hi"))] = interval ? number_text((*ci)[1]) : "";
    }
    {
      const RecordedProvenance recorded = recorded_provenance(r);
      const auto ref = reference_fresh.find(p.workload);
      bool all_fresh = is_fresh(recorded, p) && (ref == reference_fresh.end() || ref->second);
      // The at rerun and the picture its numbers use, looked up by id (a scan of every
      // point per row was quadratic in the sweep's size).
      const std::string* at_id = at != checked_by.end() ? &at->second : nullptr;
      const std::string* picture_id = p.picture.empty() ? nullptr : &p.picture;
      for (const std::string* id : {at_id, picture_id}) {
        if (id == nullptr || reports.count(*id) == 0) continue;
        const auto other = planned_by_id.find(*id);
        if (other != planned_by_id.end()) all_fresh = all_fresh && fresh(*other->second, {});
      }
      row[static_cast<std::size_t>(t.column("sim_build"))] = recorded.sim_build;
      row[static_cast<std::size_t>(t.column("inputs_hash"))] = recorded.inputs_hash;
      row[static_cast<std::size_t>(t.column("provenance"))] = all_fresh ? "fresh" : "stale";
    }
    t.rows.push_back(std::move(row));
  }
  if (summary != nullptr) *summary = counts;
  return t;
}

bool tied(double a, double b) {
  if (a == b) return true;  // also two missing values (+inf)
  if (!std::isfinite(a) || !std::isfinite(b)) return false;  // a missing value ties nothing
  return std::fabs(a - b) <= kTieTolerance * std::max(std::fabs(a), std::fabs(b));
}

std::vector<FrontEntry> pareto_entries(const std::vector<std::vector<double>>& objectives) {
  // j beats i: no worse in every objective and better, beyond a tie, in one.
  const auto beats = [&](std::size_t j, std::size_t i) {
    bool better = false;
    for (std::size_t k = 0; k < objectives[i].size(); ++k) {
      const double a = objectives[j][k], b = objectives[i][k];
      if (tied(a, b)) continue;
      if (a > b) return false;
      better = true;
    }
    return better;
  };
  std::vector<FrontEntry> entries;
  for (std::size_t i = 0; i < objectives.size(); ++i) {
    bool dominated = false;
    for (std::size_t j = 0; j < objectives.size() && !dominated; ++j) dominated = j != i && beats(j, i);
    if (dominated) continue;
    const auto same = std::find_if(entries.begin(), entries.end(), [&](const FrontEntry& e) {
      for (std::size_t k = 0; k < objectives[i].size(); ++k) {
        if (!tied(objectives[e.member][k], objectives[i][k])) return false;
      }
      return true;
    });
    if (same != entries.end()) {
      same->tied_with.push_back(i);
    } else {
      entries.push_back({i, {}});
    }
  }
  return entries;
}

std::vector<std::size_t> pareto_front(const std::vector<std::vector<double>>& objectives) {
  std::vector<std::size_t> front;
  for (const FrontEntry& e : pareto_entries(objectives)) {
    front.push_back(e.member);
    front.insert(front.end(), e.tied_with.begin(), e.tied_with.end());
  }
  std::sort(front.begin(), front.end());
  return front;
}

std::set<std::size_t> superseded_rows(const Table& results) {
  std::set<std::size_t> out;
  const int sampled = results.column("sampled");
  if (sampled < 0) return out;
  const int status = results.column("status"), design = results.column("design"),
            workload = results.column("workload");
  const auto at = [&](std::size_t r, int c) -> const std::string& { return results.rows[r][static_cast<std::size_t>(c)]; };
  std::set<std::pair<std::string, std::string>> whole;
  for (std::size_t r = 0; r < results.rows.size(); ++r) {
    if (at(r, status) == "ok" && at(r, sampled) == "false") whole.insert({at(r, design), at(r, workload)});
  }
  for (std::size_t r = 0; r < results.rows.size(); ++r) {
    if (at(r, sampled) == "true" && whole.count({at(r, design), at(r, workload)}) > 0) out.insert(r);
  }
  return out;
}

std::vector<int> present_objectives(const Table& table, const std::vector<std::string>& columns) {
  const int status = table.column("status");
  std::vector<int> present;
  for (const std::string& name : columns) {
    const int c = table.column(name);
    if (c < 0) continue;
    const bool any = std::any_of(table.rows.begin(), table.rows.end(), [&](const auto& row) {
      return (status < 0 || row[static_cast<std::size_t>(status)] == "ok") &&
             !row[static_cast<std::size_t>(c)].empty();
    });
    if (any) present.push_back(c);
  }
  return present;
}

namespace {

// The front of `rows` of `table` over `columns`, as (entry row, tied rows) pairs.
std::vector<std::pair<std::size_t, std::vector<std::size_t>>> front_of(const Table& table,
                                                                       const std::vector<std::size_t>& rows,
                                                                       const std::vector<int>& columns) {
  std::vector<std::vector<double>> objectives;
  for (const std::size_t r : rows) {
    std::vector<double> v;
    for (const int c : columns) v.push_back(value_of(table.rows[r][static_cast<std::size_t>(c)]));
    objectives.push_back(std::move(v));
  }
  std::vector<std::pair<std::size_t, std::vector<std::size_t>>> front;
  for (const FrontEntry& e : pareto_entries(objectives)) {
    std::vector<std::size_t> tied_rows;
    for (const std::size_t t : e.tied_with) tied_rows.push_back(rows[t]);
    front.emplace_back(rows[e.member], std::move(tied_rows));
  }
  return front;
}

std::string joined(const Table& table, int column, const std::vector<std::size_t>& rows) {
  std::string text;
  for (const std::size_t r : rows) text += (text.empty() ? "" : " ") + table.rows[r][static_cast<std::size_t>(column)];
  return text;
}

}  // namespace

namespace {

// A row of a workload's group, read once for the corners of the band: its objective
// values and, per banded component, where it goes.
struct BandedComponent {
  std::size_t band_class;  // index into the group's (kind, factor) classes
  double nominal, factor;
  bool area;               // an area component, else energy
  int slot;                // its place among the objectives, or -1
};
struct PricedRow {
  std::vector<double> objectives;
  double area = 0, energy = 0;  // the totals (+inf when missing)
  std::vector<BandedComponent> components;
};
// How an objective moves with the corner's totals.
enum class Follows { nothing, area, energy, energy_and_area };

// The objective values of `rows` at one corner: bit k of `corner` puts band class k at
// value * f, else value / f; the totals move by the components' changes (a component
// without a band keeps its value) and the objectives made of them follow.
std::vector<std::vector<double>> at_corner(const std::vector<PricedRow>& rows,
                                           const std::vector<Follows>& follows, unsigned corner) {
  std::vector<std::vector<double>> objectives;
  for (const PricedRow& row : rows) {
    std::vector<double> v = row.objectives;
    double area = row.area, energy = row.energy;
    for (const BandedComponent& c : row.components) {
      const double x = c.nominal * (((corner >> c.band_class) & 1u) != 0 ? c.factor : 1.0 / c.factor);
      (c.area ? area : energy) += x - c.nominal;
      if (c.slot >= 0) v[static_cast<std::size_t>(c.slot)] = x;
    }
    const double area_ratio = std::isfinite(row.area) && row.area > 0 ? area / row.area : 1.0;
    const double energy_ratio = std::isfinite(row.energy) && row.energy > 0 ? energy / row.energy : 1.0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (follows[k] == Follows::area || follows[k] == Follows::energy_and_area) v[k] *= area_ratio;
      if (follows[k] == Follows::energy || follows[k] == Follows::energy_and_area) v[k] *= energy_ratio;
    }
    objectives.push_back(std::move(v));
  }
  return objectives;
}

// The rows of `group` that are non-dominated at every corner of the band.
std::set<std::size_t> robust_rows(const Table& table, const std::vector<std::size_t>& group,
                                  const std::vector<int>& columns, const std::vector<RowBands>& bands) {
  std::set<std::size_t> robust(group.begin(), group.end());
  if (bands.size() != table.rows.size()) return robust;  // no bands: nothing is uncertain
  std::vector<Follows> follows;
  for (const int c : columns) {
    const std::string& name = table.header[static_cast<std::size_t>(c)];
    follows.push_back(name == "area_mm2"                                          ? Follows::area
                      : name == "energy_uj" || name == "power_mw" || name == "edp" ? Follows::energy
                      : name == "edap"                                            ? Follows::energy_and_area
                                                                                  : Follows::nothing);
  }
  const auto value_at = [&](std::size_t r, int c) {
    return c < 0 ? std::numeric_limits<double>::infinity() : value_of(table.rows[r][static_cast<std::size_t>(c)]);
  };
  std::vector<std::pair<std::string, double>> classes;
  std::vector<PricedRow> rows;
  for (const std::size_t r : group) {
    PricedRow row;
    for (const int c : columns) row.objectives.push_back(value_at(r, c));
    row.area = value_at(r, table.column("area_mm2"));
    row.energy = value_at(r, table.column("energy_uj"));
    for (const auto& [column, factor] : bands[r]) {
      const std::pair<std::string, double> kind_factor{column.substr(0, column.find('.')), factor};
      auto at = std::find(classes.begin(), classes.end(), kind_factor);
      if (at == classes.end()) at = classes.insert(classes.end(), kind_factor);
      const int c = table.column(column);
      const auto slot = std::find(columns.begin(), columns.end(), c);
      row.components.push_back({static_cast<std::size_t>(at - classes.begin()), value_at(r, c), factor,
                                kind_factor.first == "area",
                                slot == columns.end() ? -1 : static_cast<int>(slot - columns.begin())});
    }
    rows.push_back(std::move(row));
  }
  // 2^classes corners (a tech file has a handful of classes: logic, SRAM, off-chip).
  if (classes.size() > 16) throw std::runtime_error("more than 16 band classes in one workload's designs");
  for (unsigned corner = 0; corner < (1u << classes.size()); ++corner) {
    const std::vector<std::size_t> front = pareto_front(at_corner(rows, follows, corner));
    std::set<std::size_t> on;
    for (const std::size_t i : front) on.insert(group[i]);
    for (auto it = robust.begin(); it != robust.end();) it = on.count(*it) != 0 ? std::next(it) : robust.erase(it);
  }
  return robust;
}

}  // namespace

Table pareto_table(const Table& results, const std::vector<std::string>& objectives,
                   const std::vector<RowBands>& bands) {
  Table front;
  front.header = results.header;
  front.header.emplace_back("tied_with");
  front.header.emplace_back("robustness");
  const int status = results.column("status"), point = results.column("point");
  const std::vector<int> columns = present_objectives(results, objectives);
  const std::set<std::size_t> superseded = superseded_rows(results);
  std::vector<std::size_t> ok;
  for (std::size_t r = 0; r < results.rows.size(); ++r) {
    if (results.rows[r][static_cast<std::size_t>(status)] == "ok" && superseded.count(r) == 0) ok.push_back(r);
  }
  // A design is compared only with the other designs on its own workload.
  for (const auto& group : groups_of(results, results.column("workload"), ok)) {
    const std::set<std::size_t> robust = robust_rows(results, group, columns, bands);
    for (const auto& [entry, tied_rows] : front_of(results, group, columns)) {
      std::vector<std::string> row = results.rows[entry];
      row.push_back(joined(results, point, tied_rows));
      row.push_back(robust.count(entry) != 0 ? "robust" : "fragile");
      front.rows.push_back(std::move(row));
    }
  }
  return front;
}

Table suite_table(const Table& results, const std::vector<std::string>& axes,
                  const std::vector<std::string>& objectives, const std::string& baseline_design) {
  const int status = results.column("status"), design_column = results.column("design"),
            workload_column = results.column("workload");
  const std::vector<int> columns = present_objectives(results, objectives);
  Table suite;
  suite.header = {"design"};
  suite.header.insert(suite.header.end(), axes.begin(), axes.end());
  suite.header.emplace_back("workloads");
  for (const int c : columns) suite.header.push_back("geomean." + results.header[static_cast<std::size_t>(c)]);
  suite.header.emplace_back("suite");
  suite.header.emplace_back("tied_with");

  std::vector<std::string> workloads;
  std::vector<std::size_t> all(results.rows.size());
  for (std::size_t r = 0; r < all.size(); ++r) all[r] = r;
  for (const auto& group : groups_of(results, workload_column, all)) {
    workloads.push_back(results.rows[group.front()][static_cast<std::size_t>(workload_column)]);
  }
  // (design, workload) -> the ok row.
  std::map<std::pair<std::string, std::string>, std::size_t> ok_row;
  const std::set<std::size_t> superseded = superseded_rows(results);
  for (std::size_t r = 0; r < results.rows.size(); ++r) {
    const auto& row = results.rows[r];
    if (row[static_cast<std::size_t>(status)] != "ok" || superseded.count(r) > 0) continue;
    ok_row.emplace(std::make_pair(row[static_cast<std::size_t>(design_column)],
                                  row[static_cast<std::size_t>(workload_column)]),
                   r);
  }
  const auto cell_of = [&](std::size_t r, int c) { return value_of(results.rows[r][static_cast<std::size_t>(c)]); };

  std::vector<std::size_t> complete;
  for (const auto& group : groups_of(results, design_column, all)) {
    const std::string design = results.rows[group.front()][static_cast<std::size_t>(design_column)];
    std::vector<std::string> row = {design};
    for (const std::string& a : axes) {
      const int c = results.column(a);
      row.push_back(c < 0 ? "" : results.rows[group.front()][static_cast<std::size_t>(c)]);
    }
    int on = 0;
    bool whole = true;
    for (const std::string& w : workloads) {
      const bool has = ok_row.count({design, w}) > 0;
      on += has ? 1 : 0;
      whole = whole && has && ok_row.count({baseline_design, w}) > 0;
    }
    row.push_back(std::to_string(on));
    for (const int c : columns) {
      if (!whole) {
        row.emplace_back();
        continue;
      }
      // exp(mean log(value / baseline)): equal values are 1 (also two zeros).
      double log_sum = 0;
      for (const std::string& w : workloads) {
        const double v = cell_of(ok_row.at({design, w}), c), b = cell_of(ok_row.at({baseline_design, w}), c);
        log_sum += tied(v, b) ? 0.0 : std::log(v / b);
      }
      row.push_back(fmt::format("{}", std::exp(log_sum / static_cast<double>(workloads.size()))));
    }
    row.push_back(whole ? "dominated" : "incomplete");
    row.emplace_back();
    if (whole) complete.push_back(suite.rows.size());
    suite.rows.push_back(std::move(row));
  }
  std::vector<int> mean_columns;
  for (std::size_t k = 0; k < columns.size(); ++k) mean_columns.push_back(static_cast<int>(axes.size() + 2 + k));
  const std::size_t suite_column = suite.header.size() - 2;
  for (const auto& [entry, tied_rows] : front_of(suite, complete, mean_columns)) {
    suite.rows[entry][suite_column] = "front";
    suite.rows[entry][suite_column + 1] = joined(suite, 0, tied_rows);
    for (const std::size_t t : tied_rows) {
      suite.rows[t][suite_column] = "front";  // one entry with the design it ties with
      suite.rows[t][suite_column + 1] = suite.rows[entry][0];
    }
  }
  return suite;
}

std::string csv_text(const Table& table) {
  const auto quote = [](const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  std::string out;
  const auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + quote(cells[i]);
    out += "\n";
  };
  line(table.header);
  for (const auto& row : table.rows) line(row);
  return out;
}

Summary write_tables(const Layout& layout, const SweepPlan& plan) {
  Summary summary;
  std::vector<RowBands> bands;
  const Table results = results_table(layout, plan, &summary, &bands);
  for (const auto& [name, table] :
       {std::pair<const char*, Table>{"results.csv", results},
        std::pair<const char*, Table>{"pareto.csv", pareto_table(results, plan.objectives, bands)},
        std::pair<const char*, Table>{"suite.csv",
                                      suite_table(results, plan.axes, plan.objectives, plan.baseline_design)}}) {
    AtomicOutputFile out((layout.dir() / name).string());
    out.write(csv_text(table));
    out.commit();
  }
  return summary;
}

}  // namespace rbsim::sweep
