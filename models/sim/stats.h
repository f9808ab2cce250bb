// Statistics in the gem5 manner: every module owns a Group named after its sc_object path
// (e.g. "top.subdivision.bisect_u"); each stat has a name, a unit and a description;
// derived values are Formulas evaluated at dump time, never numbers computed by hand at the
// end. Groups register themselves with a Registry on construction (the process-wide
// default unless one is given) so a dump sees every module without wiring.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "golden/number.h"

namespace rbsim::sim::stats {

class Group;

class Stat {
 public:
  Stat(Group& group, std::string name, std::string unit, std::string description);
  virtual ~Stat() = default;
  Stat(const Stat&) = delete;
  Stat& operator=(const Stat&) = delete;

  const std::string& name() const { return name_; }
  const std::string& unit() const { return unit_; }
  const std::string& description() const { return description_; }

  // {"value": ..., "unit": ..., "description": ...} (histograms add their buckets).
  virtual nlohmann::json to_json() const = 0;
  virtual void reset() = 0;

 private:
  std::string name_;
  std::string unit_;
  std::string description_;
};

// A counter or a running maximum. Integral: cycles, bytes, operations are all counts.
// Naming rule that merging relies on (merge_states): a running maximum's name starts with
// "max_" (sample_max); every other Scalar is a count and processes' values add.
class Scalar : public Stat {
 public:
  using Stat::Stat;
  Scalar& operator+=(std::int64_t amount) {
    value_ += amount;
    return *this;
  }
  Scalar& operator++() {
    ++value_;
    return *this;
  }
  void set(std::int64_t value) { value_ = value; }
  void sample_max(std::int64_t value) {
    if (value > value_) value_ = value;
  }
  std::int64_t value() const { return value_; }

  nlohmann::json to_json() const override;
  void reset() override { value_ = 0; }

 private:
  std::int64_t value_ = 0;
};

// What a Formula's value is made of: its group's scalars (0 for a name the group does not
// have) and the simulated cycles so far.
class FormulaInputs {
 public:
  virtual ~FormulaInputs() = default;
  virtual double scalar(const std::string& name) const = 0;
  virtual double elapsed_cycles() const = 0;
};

// A derived value declared once: the same rule computes it from live statistics
// (Formula::value) and again from the merged statistics of --jobs workers (merge_states),
// as gem5's statistics::Formula is recomputed after a merge, never summed.
struct FormulaRule {
  const char* name;  // names the rule in Registry::state()
  double (*eval)(const FormulaInputs& in);
};
// The rules there are (a new formula adds its rule to the table in stats.cpp):
const FormulaRule& utilization_rule();  // busy_cycles / simulated cycles
const FormulaRule& per_ray_rule();      // ray_cycles / rays
const FormulaRule& hit_rate_rule();     // onchip_hits / (onchip_hits + misses)
const FormulaRule& active_utilization_rule();  // busy_cycles / active_cycles
// A rule's value, 0 where it is not finite (an idle unit's 0/0: stats.json stays JSON).
double evaluate(const FormulaRule& rule, const FormulaInputs& in);

// A derived value of its group, evaluated at dump time by its rule.
class Formula : public Stat {
 public:
  Formula(Group& group, std::string name, std::string unit, std::string description,
          const FormulaRule& rule);
  double value() const;
  const FormulaRule& rule() const { return rule_; }

  nlohmann::json to_json() const override;
  void reset() override {}

 private:
  const Group& group_;
  const FormulaRule& rule_;
};

// Fixed-width buckets [0, width), [width, 2 width), ... plus an overflow bucket, with count,
// sum, min and max over all samples (e.g. cycles per ray).
class Histogram : public Stat {
 public:
  Histogram(Group& group, std::string name, std::string unit, std::string description,
            std::int64_t bucket_width, int bucket_count);
  void sample(std::int64_t value);

  std::int64_t count() const { return count_; }
  std::int64_t sum() const { return sum_; }
  std::int64_t min() const { return min_; }
  std::int64_t max() const { return max_; }
  double mean() const { return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0.0; }
  const std::vector<std::int64_t>& buckets() const { return buckets_; }  // last = overflow
  std::int64_t bucket_width() const { return bucket_width_; }

  nlohmann::json to_json() const override;
  void reset() override;

 private:
  std::int64_t bucket_width_;
  std::vector<std::int64_t> buckets_;
  std::int64_t count_ = 0, sum_ = 0, min_ = 0, max_ = 0;
};

class Registry {
 public:
  // The process-wide registry that groups join by default.
  static Registry& global();

  void add(Group& group);
  void remove(Group& group);
  const std::vector<Group*>& groups() const { return groups_; }
  const Group* find(const std::string& path) const;

  // The simulated cycles so far, the formulas' elapsed_cycles (the chip's Top sets it to
  // sc_time_stamp() / clock period); 0 until set.
  void set_clock(std::function<double()> elapsed_cycles) { clock_ = std::move(elapsed_cycles); }
  double elapsed_cycles() const { return clock_ ? clock_() : 0.0; }

  // {"<group path>": {"<stat>": {...}}} in registration order of groups and stats.
  nlohmann::json to_json() const;
  void write_text(std::ostream& os) const;  // text_of_state(state())
  // Writes DIR/stats.json and DIR/stats.txt (creating DIR). Throws std::runtime_error.
  void dump(const std::string& dir) const;
  void reset();

  // The registry as data a process that did not elaborate can merge and print (--jobs
  // workers send it to the parent): [{"path", "role", "stats": [{"name", "unit",
  // "description", "kind", ...}]}] in registration order; kind "scalar" {value}, "formula"
  // {value, rule}, "histogram" {count, sum, min, max, bucket_width, buckets}.
  nlohmann::json state() const;

 private:
  std::vector<Group*> groups_;
  std::function<double()> clock_;
};

// The state of one process that ran, one after another, the rays that the processes of
// `states` (Registry::state of each, same elaboration) ran apart: counts and histogram
// buckets add, "max_" scalars and histogram maxima take the maximum (minima the minimum
// over processes with samples), and every formula is recomputed by its rule from the
// merged values, its simulated cycles the sum of `elapsed_cycles` (one per state). Throws
// std::logic_error for states of different elaborations.
nlohmann::json merge_states(const std::vector<nlohmann::json>& states,
                            const std::vector<std::uint64_t>& elapsed_cycles);
// stats.txt's text of a state (gem5's layout, between its begin and end lines).
std::string text_of_state(const nlohmann::json& state);
// A formula's inputs from one group of a state (a "stats" array) and the simulated cycles.
class StateInputs : public FormulaInputs {
 public:
  StateInputs(const nlohmann::json& group, double elapsed_cycles)
      : group_(group), elapsed_(elapsed_cycles) {}
  double scalar(const std::string& name) const override;
  double elapsed_cycles() const override { return elapsed_; }

 private:
  const nlohmann::json& group_;
  double elapsed_;
};

class Group {
 public:
  // `role` says what the module is to readers of a state that have no objects (the engine
  // report finds the stacks and the host interface by it): "" for most.
  explicit Group(std::string path, Registry& registry = Registry::global(), std::string role = "");
  Group(std::string path, std::string role)
      : Group(std::move(path), Registry::global(), std::move(role)) {}
  ~Group();
  Group(const Group&) = delete;
  Group& operator=(const Group&) = delete;

  const std::string& path() const { return path_; }
  const std::string& role() const { return role_; }
  const Registry& registry() const { return registry_; }
  const std::vector<Stat*>& stats() const { return stats_; }
  const Stat* find(const std::string& name) const;
  // Throws std::logic_error when `name` is not a Scalar of this group (tests use this).
  std::int64_t scalar(const std::string& name) const;

  nlohmann::json to_json() const;
  void reset();

 private:
  friend class Stat;
  void add(Stat& stat);

  std::string path_;
  Registry& registry_;
  std::string role_;
  std::vector<Stat*> stats_;
};

// The number format's range events (number.h ArithEvents: zero in fp64) that a unit's
// kernel calls raise, as three counts of the unit's group. A kernel call never yields, so
// the thread's events read around it are that call's alone.
class ArithCounts {
 public:
  explicit ArithCounts(Group& group);
  // Whether the kernels can record events at all: fp64 records none (number.h), so its
  // operations skip the two reads.
  void watch(const ArithFormat& format) { on_ = format.format != NumberFormat::fp64; }
  // Reads the thread's events; call before the kernel, then add() after it (inline: one
  // pair per unit operation).
  void begin() {
    if (!on_) return;
    const ArithEvents& e = arith_events();
    o_ = e.overflows;
    u_ = e.underflows;
    i_ = e.invalid;
  }
  void add() {
    if (!on_) return;
    const ArithEvents& e = arith_events();
    if (e.overflows == o_ && e.underflows == u_ && e.invalid == i_) return;
    overflows_ += e.overflows - o_;
    underflows_ += e.underflows - u_;
    invalid_ += e.invalid - i_;
  }

 private:
  Scalar overflows_;
  Scalar underflows_;
  Scalar invalid_;
  std::int64_t o_ = 0, u_ = 0, i_ = 0;
  bool on_ = true;
};

// The transfers of a bus or memory port as five counts of its group (reads, writes,
// bytes_read, bytes_written, busy_cycles, in that order), each with its description.
struct TransferText {
  const char* reads;
  const char* writes;
  const char* bytes_read;
  const char* bytes_written;
  const char* busy_cycles;
};
class TransferCounts {
 public:
  TransferCounts(Group& group, const TransferText& text);
  void read(std::int64_t bytes) {
    ++reads_;
    bytes_read_ += bytes;
  }
  void write(std::int64_t bytes) {
    ++writes_;
    bytes_written_ += bytes;
  }
  void busy(std::int64_t cycles) { busy_cycles_ += cycles; }

 private:
  Scalar reads_;
  Scalar writes_;
  Scalar bytes_read_;
  Scalar bytes_written_;
  Scalar busy_cycles_;
};

}  // namespace rbsim::sim::stats
