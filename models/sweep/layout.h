// The sweep folder (rbsim sweep --out DIR):
//   sweep.json            the plan: axes, every point's id, kind, axis values, error
//   sweep.yaml            the sweep file as it was run (report.html shows it)
//   configs/<id>.yaml     each point's resolved run config (what `rbsim run` is given)
//   points/<id>/          each point's run folder (reference: reference/<id>/)
//   logs/<id>.log         the point's stdout and stderr
//   failed/<id>.txt       why a point failed (removed when it succeeds later)
//   results.csv pareto.csv report.html   the tables and the page
//   slurm/<n>/            one Slurm submission: job script, task list, task logs
//   sweep.lock            while a sweep runs: its owner (sweep/lock.h)
// A point is finished when its run folder has a report.json without "partial": true.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sweep/plan.h"

namespace rbsim::sweep {

namespace fs = std::filesystem;

// What the executors need of a point: where its config, folder, log and failure go.
struct Job {
  std::string id;
  fs::path config, out, log, failed;
};

class Layout {
 public:
  explicit Layout(fs::path dir) : dir_(std::move(dir)) {}
  const fs::path& dir() const { return dir_; }
  fs::path manifest() const { return dir_ / "sweep.json"; }
  Job job(const std::string& id, PointKind kind) const;

 private:
  fs::path dir_;
};

// True when `run_folder` holds a whole, finished run.
bool finished(const fs::path& run_folder);

// sweep.json: the plan without the config texts (those are configs/<id>.yaml).
nlohmann::json manifest_json(const SweepPlan& plan, const SweepFile& sweep);
// Reads sweep.json back (for --collect and the task runner); throws InputError.
SweepPlan read_manifest(const fs::path& path);

// Writes sweep.json, sweep.yaml and configs/<id>.yaml of every runnable point (files
// that already hold the same text are left alone).
void write_plan(const Layout& layout, const SweepPlan& plan, const SweepFile& sweep);

// Removes what a killed sweep left half-written in the point, reference, config and
// failure folders (`NAME.tmp-PID-*`, `NAME.old-PID-*` of the atomic outputs). Only the
// holder of the folder's lock may call it, and only while no point of its own runs: every
// temporary there is then a dead writer's (a killed sweep's points die with it), even
// while that writer is still an unreaped zombie, which the outputs' own clean-up keeps.
void remove_dead_temporaries(const Layout& layout);

// The runnable points (no error) in run order: the reference first, then the rest.
std::vector<std::pair<const PlannedPoint*, Job>> runnable(const Layout& layout, const SweepPlan& plan);

}  // namespace rbsim::sweep
