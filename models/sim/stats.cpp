#include "sim/stats.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "golden/number.h"

namespace rbsim::sim::stats {

namespace {

// gem5's stats.txt layout: name, value, then the description and unit as a comment.
template <typename T>
void write_line(std::ostream& os, const std::string& name, const T& value,
                const std::string& description, const std::string& unit) {
  os << std::left << std::setw(56) << name << ' ' << std::right << std::setw(16) << value
     << "  # " << description << " (" << unit << ")\n";
}

nlohmann::json stat_json(const Stat& stat) {
  return {{"unit", stat.unit()}, {"description", stat.description()}};
}

// The text of each kind of stat from its values (text_of_state).
void formula_text(std::ostream& os, const std::string& name, double v,
                  const std::string& description, const std::string& unit) {
  std::ostringstream value;
  value << std::setprecision(6) << v;
  write_line(os, name, value.str(), description, unit);
}

double histogram_mean(std::int64_t count, std::int64_t sum) {
  return count ? static_cast<double>(sum) / static_cast<double>(count) : 0.0;
}

void histogram_text(std::ostream& os, const std::string& base, const std::string& description,
                    const std::string& unit, std::int64_t count, std::int64_t sum,
                    std::int64_t min, std::int64_t max, std::int64_t bucket_width,
                    const std::vector<std::int64_t>& buckets) {
  write_line(os, base + ".count", count, description + ": samples", "count");
  write_line(os, base + ".mean", histogram_mean(count, sum), description + ": mean", unit);
  write_line(os, base + ".min", min, description + ": minimum", unit);
  write_line(os, base + ".max", max, description + ": maximum", unit);
  for (std::size_t b = 0; b < buckets.size(); ++b) {
    const std::int64_t lo = static_cast<std::int64_t>(b) * bucket_width;
    const std::string range = b + 1 == buckets.size()
                                  ? std::to_string(lo) + "+"
                                  : std::to_string(lo) + "-" + std::to_string(lo + bucket_width - 1);
    write_line(os, base + "::" + range, buckets[b], description + ": samples in bucket",
               "count");
  }
}

constexpr const char* kBegin = "---------- Begin Simulation Statistics ----------\n";
constexpr const char* kEnd = "---------- End Simulation Statistics   ----------\n";

}  // namespace

Stat::Stat(Group& group, std::string name, std::string unit, std::string description)
    : name_(std::move(name)), unit_(std::move(unit)), description_(std::move(description)) {
  group.add(*this);
}

nlohmann::json Scalar::to_json() const {
  nlohmann::json j = stat_json(*this);
  j["value"] = value_;
  return j;
}


namespace {

double eval_utilization(const FormulaInputs& in) {
  return in.scalar("busy_cycles") / in.elapsed_cycles();
}
double eval_active_utilization(const FormulaInputs& in) {
  return in.scalar("busy_cycles") / in.scalar("active_cycles");
}
double eval_per_ray(const FormulaInputs& in) { return in.scalar("ray_cycles") / in.scalar("rays"); }
double eval_hit_rate(const FormulaInputs& in) {
  const double hits = in.scalar("onchip_hits");
  return hits / (hits + in.scalar("misses"));
}

// Every formula rule, so a state's formulas can be recomputed in a process with no modules.
const FormulaRule kRules[] = {
    {"utilization", eval_utilization},
    {"per_ray", eval_per_ray},
    {"hit_rate", eval_hit_rate},
    {"active_utilization", eval_active_utilization},
};

const FormulaRule& rule_named(const std::string& name) {
  for (const FormulaRule& r : kRules)
    if (name == r.name) return r;
  throw std::logic_error("stats: no formula rule '" + name + "'");
}

// A live group's scalars as formula inputs.
class GroupInputs : public FormulaInputs {
 public:
  explicit GroupInputs(const Group& g) : g_(g) {}
  double scalar(const std::string& name) const override {
    const auto* s = dynamic_cast<const Scalar*>(g_.find(name));
    return s ? static_cast<double>(s->value()) : 0.0;
  }
  double elapsed_cycles() const override { return g_.registry().elapsed_cycles(); }

 private:
  const Group& g_;
};

}  // namespace

const FormulaRule& utilization_rule() { return kRules[0]; }
const FormulaRule& per_ray_rule() { return kRules[1]; }
const FormulaRule& hit_rate_rule() { return kRules[2]; }
const FormulaRule& active_utilization_rule() { return kRules[3]; }

double evaluate(const FormulaRule& rule, const FormulaInputs& in) {
  const double v = rule.eval(in);
  return std::isfinite(v) ? v : 0.0;
}

double StateInputs::scalar(const std::string& name) const {
  for (const nlohmann::json& s : group_)
    if (s["name"] == name && s["kind"] == "scalar") return s["value"].get<double>();
  return 0.0;
}

Formula::Formula(Group& group, std::string name, std::string unit, std::string description,
                 const FormulaRule& rule)
    : Stat(group, std::move(name), std::move(unit), std::move(description)),
      group_(group),
      rule_(rule) {}

double Formula::value() const { return evaluate(rule_, GroupInputs(group_)); }

nlohmann::json Formula::to_json() const {
  nlohmann::json j = stat_json(*this);
  j["value"] = value();
  return j;
}


Histogram::Histogram(Group& group, std::string name, std::string unit,
                     std::string description, std::int64_t bucket_width, int bucket_count)
    : Stat(group, std::move(name), std::move(unit), std::move(description)),
      bucket_width_(bucket_width),
      buckets_(static_cast<std::size_t>(bucket_count) + 1, 0) {
  if (bucket_width <= 0 || bucket_count <= 0)
    throw std::invalid_argument("histogram " + this->name() + ": width and count must be > 0");
}

void Histogram::sample(std::int64_t value) {
  const std::int64_t last = static_cast<std::int64_t>(buckets_.size()) - 1;
  const std::int64_t index = value < 0 ? 0 : std::min(value / bucket_width_, last);
  ++buckets_[static_cast<std::size_t>(index)];
  min_ = count_ == 0 ? value : std::min(min_, value);
  max_ = count_ == 0 ? value : std::max(max_, value);
  sum_ += value;
  ++count_;
}

nlohmann::json Histogram::to_json() const {
  nlohmann::json j = stat_json(*this);
  j["count"] = count_;
  j["sum"] = sum_;
  j["min"] = min_;
  j["max"] = max_;
  j["mean"] = mean();
  j["bucket_width"] = bucket_width_;
  j["buckets"] = buckets_;
  return j;
}


void Histogram::reset() {
  std::fill(buckets_.begin(), buckets_.end(), 0);
  count_ = sum_ = min_ = max_ = 0;
}

Registry& Registry::global() {
  static Registry registry;
  return registry;
}

void Registry::add(Group& group) {
  if (find(group.path()))
    throw std::logic_error("stats group registered twice: " + group.path());
  groups_.push_back(&group);
}

void Registry::remove(Group& group) {
  groups_.erase(std::remove(groups_.begin(), groups_.end(), &group), groups_.end());
}

const Group* Registry::find(const std::string& path) const {
  for (const Group* g : groups_)
    if (g->path() == path) return g;
  return nullptr;
}

nlohmann::json Registry::to_json() const {
  // ordered_json would keep the order, but plain json sorts keys, which makes runs diffable.
  nlohmann::json j = nlohmann::json::object();
  for (const Group* g : groups_) j[g->path()] = g->to_json();
  return j;
}

void Registry::write_text(std::ostream& os) const { os << text_of_state(state()); }

void Registry::dump(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  const std::filesystem::path base(dir);
  std::ofstream json_out(base / "stats.json");
  std::ofstream text_out(base / "stats.txt");
  if (!json_out || !text_out) throw std::runtime_error("cannot write statistics to " + dir);
  json_out << to_json().dump(2) << "\n";
  write_text(text_out);
  if (!json_out || !text_out) throw std::runtime_error("error writing statistics to " + dir);
}

nlohmann::json Registry::state() const {
  nlohmann::json groups = nlohmann::json::array();
  for (const Group* g : groups_) {
    nlohmann::json stats = nlohmann::json::array();
    for (const Stat* s : g->stats()) {
      nlohmann::json j = s->to_json();
      j["name"] = s->name();
      if (dynamic_cast<const Scalar*>(s)) j["kind"] = "scalar";
      else if (const auto* f = dynamic_cast<const Formula*>(s)) {
        j["kind"] = "formula";
        j["rule"] = f->rule().name;
      }
      else if (dynamic_cast<const Histogram*>(s)) j["kind"] = "histogram";
      else throw std::logic_error("stats: unknown kind of stat " + g->path() + "." + s->name());
      stats.push_back(std::move(j));
    }
    groups.push_back({{"path", g->path()}, {"role", g->role()}, {"stats", std::move(stats)}});
  }
  return groups;
}

nlohmann::json merge_states(const std::vector<nlohmann::json>& states,
                            const std::vector<std::uint64_t>& elapsed_cycles) {
  if (states.empty()) throw std::logic_error("stats: nothing to merge");
  if (elapsed_cycles.size() != states.size())
    throw std::logic_error("stats: one elapsed figure per state expected");
  double elapsed = 0.0;
  for (const std::uint64_t e : elapsed_cycles) elapsed += static_cast<double>(e);
  nlohmann::json merged = states.front();
  for (std::size_t g = 0; g < merged.size(); ++g) {
    const std::string path = merged[g]["path"].get<std::string>();
    nlohmann::json& stats = merged[g]["stats"];
    for (std::size_t p = 1; p < states.size(); ++p) {
      const nlohmann::json& other = states[p];
      if (other.size() != merged.size() || other[g]["path"] != path ||
          other[g]["stats"].size() != stats.size())
        throw std::logic_error("stats: states of different elaborations (" + path + ")");
      for (std::size_t i = 0; i < stats.size(); ++i) {
        nlohmann::json& m = stats[i];
        const nlohmann::json& o = other[g]["stats"][i];
        if (o["name"] != m["name"] || o["kind"] != m["kind"])
          throw std::logic_error("stats: states of different elaborations (" + path + ")");
        const std::string name = m["name"].get<std::string>();
        if (m["kind"] == "scalar") {
          const auto a = m["value"].get<std::int64_t>(), b = o["value"].get<std::int64_t>();
          m["value"] = name.rfind("max_", 0) == 0 ? std::max(a, b) : a + b;
        } else if (m["kind"] == "histogram") {
          const auto mc = m["count"].get<std::int64_t>(), oc = o["count"].get<std::int64_t>();
          if (oc > 0) {
            m["min"] = mc > 0 ? std::min(m["min"].get<std::int64_t>(), o["min"].get<std::int64_t>())
                              : o["min"].get<std::int64_t>();
            m["max"] = mc > 0 ? std::max(m["max"].get<std::int64_t>(), o["max"].get<std::int64_t>())
                              : o["max"].get<std::int64_t>();
          }
          m["count"] = mc + oc;
          m["sum"] = m["sum"].get<std::int64_t>() + o["sum"].get<std::int64_t>();
          if (o["bucket_width"] != m["bucket_width"] || o["buckets"].size() != m["buckets"].size())
            throw std::logic_error("stats: histograms of different shapes (" + path + ")");
          for (std::size_t b = 0; b < m["buckets"].size(); ++b)
            m["buckets"][b] = m["buckets"][b].get<std::int64_t>() + o["buckets"][b].get<std::int64_t>();
        }
      }
    }
    // Formulas last, from the merged scalars: a ratio of sums, not a sum of ratios.
    for (nlohmann::json& m : stats) {
      if (m["kind"] != "formula") continue;
      m["value"] = evaluate(rule_named(m["rule"].get<std::string>()), StateInputs(stats, elapsed));
    }
  }
  return merged;
}

std::string text_of_state(const nlohmann::json& state) {
  std::ostringstream os;
  os << kBegin;
  for (const nlohmann::json& group : state) {
    const std::string prefix = group["path"].get<std::string>() + ".";
    for (const nlohmann::json& m : group["stats"]) {
      const std::string name = prefix + m["name"].get<std::string>();
      const std::string description = m["description"].get<std::string>();
      const std::string unit = m["unit"].get<std::string>();
      if (m["kind"] == "scalar") {
        write_line(os, name, m["value"].get<std::int64_t>(), description, unit);
      } else if (m["kind"] == "formula") {
        formula_text(os, name, m["value"].get<double>(), description, unit);
      } else {
        histogram_text(os, name, description, unit, m["count"].get<std::int64_t>(),
                       m["sum"].get<std::int64_t>(), m["min"].get<std::int64_t>(),
                       m["max"].get<std::int64_t>(), m["bucket_width"].get<std::int64_t>(),
                       m["buckets"].get<std::vector<std::int64_t>>());
      }
    }
  }
  os << kEnd;
  return os.str();
}

void Registry::reset() {
  for (Group* g : groups_) g->reset();
}

Group::Group(std::string path, Registry& registry, std::string role)
    : path_(std::move(path)), registry_(registry), role_(std::move(role)) {
  registry_.add(*this);
}

Group::~Group() { registry_.remove(*this); }

void Group::add(Stat& stat) {
  if (find(stat.name()))
    throw std::logic_error("stat " + stat.name() + " defined twice in group " + path_);
  stats_.push_back(&stat);
}

const Stat* Group::find(const std::string& name) const {
  for (const Stat* s : stats_)
    if (s->name() == name) return s;
  return nullptr;
}

std::int64_t Group::scalar(const std::string& name) const {
  const auto* s = dynamic_cast<const Scalar*>(find(name));
  if (!s) throw std::logic_error("no scalar " + name + " in stats group " + path_);
  return s->value();
}

nlohmann::json Group::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const Stat* s : stats_) j[s->name()] = s->to_json();
  return j;
}


void Group::reset() {
  for (Stat* s : stats_) s->reset();
}

TransferCounts::TransferCounts(Group& group, const TransferText& text)
    : reads_(group, "reads", "count", text.reads),
      writes_(group, "writes", "count", text.writes),
      bytes_read_(group, "bytes_read", "byte", text.bytes_read),
      bytes_written_(group, "bytes_written", "byte", text.bytes_written),
      busy_cycles_(group, "busy_cycles", "cycle", text.busy_cycles) {}

ArithCounts::ArithCounts(Group& group)
    : overflows_(group, "arith_overflows", "count",
                 "number-format overflows (fp32 inf, fixed saturation) in this unit's kernels"),
      underflows_(group, "arith_underflows", "count",
                  "number-format underflows (non-zero result became 0) in this unit's kernels"),
      invalid_(group, "arith_invalid", "count",
               "divisions by zero or NaN in this unit's kernels") {}


}  // namespace rbsim::sim::stats
