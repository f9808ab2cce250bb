// sc_spawn (one SC_METHOD per track) needs the dynamic-process API.
#define SC_INCLUDE_DYNAMIC_PROCESSES

#include "sim/busy_trace.h"

#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace rbsim::sim {

BusyTrace::BusyTrace(sc_core::sc_module_name name, const TraceOptions& options)
    : sc_core::sc_module(name), options_(options) {}

BusyTrace::~BusyTrace() {
  if (vcd_) sc_core::sc_close_vcd_trace_file(vcd_);
}

int BusyTrace::add_track(const std::string& path, int pid) {
  auto t = std::make_unique<Track>();
  t->path = path;
  t->pid = pid;
  const int id = static_cast<int>(tracks_.size());
  if (!options_.vcd_path.empty()) {
    // VCD names may not contain dots (the hierarchy separator of the viewer).
    std::string signal = path;
    for (char& c : signal)
      if (c == '.') c = '_';
    t->signal = std::make_unique<sc_core::sc_signal<bool>>(
        sc_core::sc_gen_unique_name((signal + "_busy").c_str()));
    t->wake = std::make_unique<sc_core::sc_event_queue>(
        sc_core::sc_gen_unique_name((signal + "_wake").c_str()));
    Track* raw = t.get();
    sc_core::sc_spawn_options opts;
    opts.spawn_method();
    opts.dont_initialize();
    opts.set_sensitivity(&raw->wake->default_event());
    sc_core::sc_spawn([this, raw] { apply(*raw); },
                      sc_core::sc_gen_unique_name((signal + "_apply").c_str()), &opts);
  }
  tracks_.push_back(std::move(t));
  return id;
}

void BusyTrace::start_of_simulation() {
  if (options_.vcd_path.empty()) return;
  std::string base = options_.vcd_path;
  if (base.size() > 4 && base.compare(base.size() - 4, 4, ".vcd") == 0)
    base.resize(base.size() - 4);
  vcd_ = sc_core::sc_create_vcd_trace_file(base.c_str());
  if (!vcd_) throw std::runtime_error("cannot create " + options_.vcd_path);
  // The simulation's resolution, said explicitly and quietly: SystemC otherwise prints an
  // I702 note (default unit) or an I703 note (unit set) on stdout during a run.
  const sc_core::sc_actions info =
      sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  vcd_->set_time_unit(1, sc_core::SC_PS);
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, info);
  for (const auto& t : tracks_) sc_core::sc_trace(vcd_, *t->signal, t->path);
}

void BusyTrace::busy(int track, const sc_core::sc_time& start, const sc_core::sc_time& end) {
  if (!(start < end)) return;
  Track& t = *tracks_[static_cast<std::size_t>(track)];
  const double us_start = start.to_seconds() * 1e6, us_end = end.to_seconds() * 1e6;
  // Back-to-back operations (rows of one bisection) make one interval.
  if (!t.intervals.empty() && t.intervals.back().end_us == us_start)
    t.intervals.back().end_us = us_end;
  else
    t.intervals.push_back({us_start, us_end});
  if (!t.signal) return;
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  t.changes.emplace(start, true);
  t.changes.emplace(end, false);
  t.wake->notify(start > now ? start - now : sc_core::SC_ZERO_TIME);
  t.wake->notify(end - now);
}

void BusyTrace::apply(Track& t) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  bool changed = false, value = false;
  // Equal times keep insertion order: an interval ending where the next begins stays busy.
  while (!t.changes.empty() && t.changes.begin()->first <= now) {
    value = t.changes.begin()->second;
    changed = true;
    t.changes.erase(t.changes.begin());
  }
  if (changed) t.signal->write(value);
}

void BusyTrace::finish() {
  if (finished_) return;
  finished_ = true;
  if (vcd_) {
    sc_core::sc_close_vcd_trace_file(vcd_);
    vcd_ = nullptr;
  }
  if (options_.json_path.empty()) return;
  nlohmann::json events = nlohmann::json::array();
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = *tracks_[i];
    events.push_back({{"name", "thread_name"}, {"ph", "M"}, {"pid", t.pid},
                      {"tid", static_cast<int>(i)}, {"args", {{"name", t.path}}}});
    for (const Interval& iv : t.intervals)
      events.push_back({{"name", t.path}, {"ph", "X"}, {"ts", iv.start_us},
                        {"dur", iv.end_us - iv.start_us}, {"pid", t.pid},
                        {"tid", static_cast<int>(i)}});
  }
  std::ofstream out(options_.json_path);
  out << nlohmann::json{{"traceEvents", events}, {"displayTimeUnit", "ns"}}.dump() << "\n";
  if (!out) throw std::runtime_error("cannot write " + options_.json_path);
}

}  // namespace rbsim::sim
