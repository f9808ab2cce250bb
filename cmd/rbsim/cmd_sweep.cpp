// `rbsim sweep SWEEP.yaml`: design-space exploration. Every point of the sweep file is an
// ordinary `rbsim run` in DIR/points/<id>/ (id: a hash of its resolved config, so a rerun
// resumes), run here N at a time or as one Slurm job array; then results.csv, pareto.csv,
// suite.csv and report.html. `--collect DIR` rebuilds the tables from the point folders.
#include <unistd.h>  // isatty

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "commands.h"
#include "render/frame_run.h"
#include "scene/input_error.h"
#include "sweep/executor.h"
#include "sweep/layout.h"
#include "sweep/lock.h"
#include "sweep/plan.h"
#include "sweep/provenance.h"
#include "sweep/results.h"
#include "sweep/sweep_file.h"

namespace rbsim::cmd {
namespace {

namespace fs = std::filesystem;
using namespace rbsim::sweep;

constexpr int kExitInterrupted = 130;

struct SweepOptions {
  std::string file;
  std::string out;
  std::string executor = "local";
  int jobs = 0;
  bool dry_run = false;
  std::string collect;
  double point_timeout = 0;
  int check_at = 0;
  bool submit_only = false;
  std::vector<std::string> slurm_args;
  int max_array = 0;
  bool no_progress = false;
  bool no_html = false;
  int run_task = -1;
  bool reuse_stale = false;
  bool refine_front = false;
};

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("rbsim") : p.string();
}

void write_report(const Layout& layout, bool no_html) {
  std::error_code ignored;
  fs::remove(layout.dir() / "report.html", ignored);  // an old page would describe other points
  if (no_html) return;
  const char* env = std::getenv("RBSIM_SWEEP_REPORT_SCRIPT");
  const std::string script = env != nullptr && *env != '\0' ? env : RBSIM_SWEEP_REPORT_SCRIPT_DEFAULT;
  std::string reason;
  if (!run_report_script(script, layout.dir().string(), reason)) {
    std::cerr << "rbsim: warning: report.html skipped: " << reason << "\n";
  }
}

int finish(const Layout& layout, const SweepPlan& plan, bool no_html, bool interrupted) {
  const Summary s = write_tables(layout, plan);
  // Stopped: the tables of what finished at once, no page (matplotlib takes seconds).
  write_report(layout, no_html || interrupted);
  std::string missing;
  for (const std::string& m : s.extra_missing) missing += (missing.empty() ? "" : ", ") + m;
  std::cout << fmt::format("rbsim sweep: {} points: {} ok, {} failed, {} not run{}{} -> {}/\n",
                           s.points, s.ok, s.failed, s.not_run,
                           missing.empty() ? "" : "; not finished: " + missing,
                           interrupted ? " (stopped; rerun the same command to resume)" : "",
                           layout.dir().string());
  if (interrupted) return kExitInterrupted;
  return s.ok == s.points && s.extra_missing.empty() ? kExitOk : kExitFailure;
}

SlurmRequest slurm_request(const SweepFile& sweep, const SweepOptions& o) {
  SlurmRequest request;
  request.options = sweep.slurm;
  request.extra_args = o.slurm_args;
  request.parallel = o.jobs;
  request.max_tasks = o.max_array;
  return request;
}

int local_parallel(const SweepOptions& o) {
  return o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// --refine-front: the sampled points that may be on a front run again as whole frames:
// those on the front when every sampled row's cycles is the low end of its 99 % interval
// (an estimate that might be better than the front is not ruled out by it; ties
// included). Their rows then stand in for the sampled ones in the fronts and suite.csv,
// which may bring other sampled points onto a front: rounds until no sampled point is
// (at most 8). Returns false when stopped.
bool refine_front(const SweepFile& sweep, SweepPlan& plan, const Layout& layout, const SweepOptions& o,
                  const PointRunner& runner, const HasRun& has_run, ProgressLine* progress) {
  std::set<std::string> refine;
  for (int round = 1; round <= 8; ++round) {
    std::vector<RowBands> bands;
    Table results = results_table(layout, plan, nullptr, &bands);
    const int cycles = results.column("cycles"), low = results.column("cycles_ci99_lo"),
              is_sampled = results.column("sampled");
    if (is_sampled < 0) return true;  // no sampled point planned (every one invalid)
    for (auto& row : results.rows) {
      if (row[static_cast<std::size_t>(is_sampled)] == "true" && !row[static_cast<std::size_t>(low)].empty())
        row[static_cast<std::size_t>(cycles)] = row[static_cast<std::size_t>(low)];
    }
    const Table front = pareto_table(results, plan.objectives, bands);
    const int point = front.column("point"), sampled = front.column("sampled"), tied = front.column("tied_with");
    std::set<std::string> wanted;
    for (const auto& row : front.rows) {
      if (row[static_cast<std::size_t>(sampled)] != "true") continue;
      wanted.insert(row[static_cast<std::size_t>(point)]);
      std::istringstream others(row[static_cast<std::size_t>(tied)]);
      for (std::string id; others >> id;) wanted.insert(id);
    }
    std::size_t before = refine.size();
    refine.insert(wanted.begin(), wanted.end());
    if (refine.size() == before) return true;
    plan = make_plan(sweep, o.check_at, has_run, refine);
    write_plan(layout, plan, sweep);
    std::vector<Job> todo;
    for (const auto& [p, job] : runnable(layout, plan)) {
      if (!finished(job.out)) todo.push_back(job);
    }
    std::cerr << fmt::format("rbsim sweep: --refine-front round {}: {} sampled point{} that may be on a front, "
                             "{} whole frame{} to run\n",
                             round, refine.size() - before, refine.size() - before == 1 ? "" : "s",
                             todo.size(), todo.size() == 1 ? "" : "s");
    bool completed = true;
    if (o.executor == "slurm") {
      std::string message;
      completed = run_slurm(layout, todo, runner, slurm_request(sweep, o), progress, message);
    } else {
      completed = run_local(todo, runner, local_parallel(o), progress);
    }
    if (!completed) return false;
  }
  return true;
}

int run_sweep(const SweepOptions& o) {
  PointRunner runner;
  runner.exe = self_exe();
  runner.point_timeout = o.point_timeout;
  if (o.run_task >= 0) return run_slurm_task(o.file, o.run_task, runner);

  if (!o.collect.empty()) {
    const Layout layout(fs::absolute(o.collect).lexically_normal());
    SweepPlan plan;
    try {
      plan = read_manifest(layout.manifest());
    } catch (const InputError& e) {
      std::cerr << "rbsim: error: " << e.what() << "\n";
      return kExitBadInput;
    }
    return finish(layout, plan, o.no_html, false);
  }

  if (o.file.empty()) {
    std::cerr << "rbsim: error: sweep: give a sweep file (or --collect DIR)\n";
    return kExitBadInput;
  }
  SweepFile sweep;
  SweepPlan plan;
  fs::path out;
  // Whether a point has run, each report read once while planning (nothing runs yet).
  std::map<fs::path, bool> has_run_known;
  const HasRun has_run = [&](const std::string& id, PointKind kind) {
    const fs::path folder = Layout(out).job(id, kind).out;
    const auto it = has_run_known.find(folder);
    if (it != has_run_known.end()) return it->second;
    return has_run_known[folder] = finished(folder);
  };
  try {
    sweep = parse_sweep_file(o.file);
    if (o.refine_front && sweep.sample.empty()) {
      throw InputError(o.file, "--refine-front: the sweep file has no sample: (nothing to refine)");
    }
    out = o.out.empty() ? fs::path("out") / "sweeps" / fs::path(o.file).stem() : fs::path(o.out);
    out = fs::absolute(out).lexically_normal();
    // Points finished under their id (same config, inputs and build) are not checked again.
    plan = make_plan(sweep, o.check_at, has_run);
    std::error_code ec;
    if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw InputError(out.string(), "exists and is not a folder");
    // A folder with only a lock is a sweep that has just started (its own lock says so below).
    if (fs::is_directory(out, ec) && !fs::is_empty(out, ec) && !fs::exists(out / "sweep.json", ec) &&
        !fs::exists(out / kLockFile, ec)) {
      throw InputError(out.string(), "folder exists and is not a sweep folder (no sweep.json); "
                                     "give another --out");
    }
  } catch (const InputError& e) {
    std::cerr << "rbsim: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const Layout layout(out);
  const int stale = reuse_stale_points(plan, layout, o.reuse_stale, has_run);
  const auto jobs_all = runnable(layout, plan);
  std::vector<Job> todo;
  int done = 0, invalid = 0;
  for (const auto& [p, job] : jobs_all) {
    if (has_run(p->id, p->kind)) {
      ++done;
    } else {
      todo.push_back(job);
    }
  }
  for (const PlannedPoint& p : plan.points) invalid += p.error.empty() ? 0 : 1;
  const auto pictures = static_cast<std::size_t>(std::count_if(
      plan.points.begin(), plan.points.end(), [](const PlannedPoint& p) { return p.kind == PointKind::picture; }));
  const std::size_t points = plan.points.size() - pictures;
  const std::string counts = fmt::format(
      "{} point{}{}{}{}: {} already done, {} to run, {} invalid", points, points == 1 ? "" : "s",
      pictures == 0 ? "" : fmt::format(", {} whole picture{} of sampled points", pictures, pictures == 1 ? "" : "s"),
      plan.references.empty()       ? ""
      : plan.references.size() == 1 ? " and the reference"
                                    : fmt::format(" and {} references", plan.references.size()),
      plan.duplicates > 0 ? fmt::format(" ({} duplicates dropped)", plan.duplicates) : "", done,
      todo.size(), invalid);
  const std::string stale_note =
      stale == 0 ? ""
      : o.reuse_stale
          ? fmt::format("; {} done by another build or from other inputs, reused (--reuse-stale: "
                        "results.csv marks them stale)", stale)
          : fmt::format("; {} of those to run were done by another build or from other inputs "
                        "(--reuse-stale reuses them)", stale);

  if (o.dry_run) {
    std::cout << fmt::format("rbsim sweep --dry-run: {}{} -> {}/\n", counts, stale_note, out.string());
    std::string header = "id               kind      state    workload";
    for (const std::string& a : plan.axes) header += "  " + a;
    std::cout << header << "\n";
    const auto show = [&](const PlannedPoint& p) {
      const Job job = layout.job(p.id, p.kind);
      const std::string state = !p.error.empty() ? "invalid"
                                : finished(job.out) ? (p.reused ? "stale" : "done")
                                                    : "to run";
      std::string line = fmt::format("{} {:9} {:7}  {}", p.id, to_string(p.kind), state,
                                     p.workload);
      for (const std::string& v : p.axis_values) line += "  " + v;
      if (!p.error.empty()) line += "  (" + p.error + ")";
      std::cout << line << "\n";
    };
    for (const PlannedPoint& r : plan.references) show(r);
    for (const PlannedPoint& p : plan.points) show(p);
    return kExitOk;
  }

  install_sweep_stop_handlers();
  fs::create_directories(out);
  std::optional<SweepLock> lock;
  try {
    lock.emplace(out);  // removed on every return (a stop is a return) and on an error
  } catch (const std::runtime_error& e) {
    std::cerr << "rbsim: error: " << e.what() << "\n";
    return kExitFailure;
  }
  write_plan(layout, plan, sweep);
  std::cerr << "rbsim sweep: " << counts << stale_note << " -> " << out.string() << "/\n";
  ProgressLine progress(!o.no_progress, isatty(STDERR_FILENO) != 0);
  bool completed = true;
  if (o.executor == "slurm") {
    SlurmRequest request = slurm_request(sweep, o);
    request.submit_only = o.submit_only;
    std::string message;
    try {
      completed = run_slurm(layout, todo, runner, request, &progress, message);
    } catch (const std::runtime_error& e) {
      std::cerr << "rbsim: error: " << e.what() << "\n";
      return kExitFailure;
    }
    if (o.submit_only) {
      std::cout << fmt::format("rbsim sweep: submitted; when the job has ended: rbsim sweep --collect {}\n",
                               out.string());
      return kExitOk;
    }
  } else {
    remove_dead_temporaries(layout);  // (run_slurm does it once earlier jobs have ended)
    completed = run_local(todo, runner, local_parallel(o), &progress);
  }
  if (completed && o.refine_front) {
    try {
      completed = refine_front(sweep, plan, layout, o, runner, has_run, &progress);
    } catch (const std::runtime_error& e) {
      std::cerr << "rbsim: error: " << e.what() << "\n";
      return kExitFailure;
    }
  }
  return finish(layout, plan, o.no_html, !completed);
}

}  // namespace

void add_sweep_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sub = app.add_subcommand(
      "sweep", "Run a design-space sweep: every point an rbsim run, then results.csv, pareto.csv, suite.csv, report.html");
  sub->add_option("sweep", o->file, "sweep file (YAML: run, set, grid, points, random, reference, slurm, objectives, workloads, baseline, sample)");
  sub->add_option("--out", o->out, "sweep folder (default out/sweeps/<sweep file name>/); a rerun resumes");
  sub->add_option("--executor", o->executor, "local (default) or slurm (one job array)")
      ->check(CLI::IsMember({"local", "slurm"}));
  sub->add_option("--jobs", o->jobs,
                  "local: points run at once (default: number of cores); slurm: array tasks at once (%N)")
      ->check(CLI::Range(1, 4096));
  sub->add_flag("--dry-run", o->dry_run, "list the points and what would run; run nothing, write nothing");
  sub->add_option("--collect", o->collect, "rebuild results.csv, pareto.csv, suite.csv and report.html of sweep folder DIR");
  sub->add_option("--point-timeout", o->point_timeout,
                  "seconds a point may run before it is stopped and recorded as failed (default: none)")
      ->check(CLI::Range(0.0, 1e9));
  sub->add_option("--check-at", o->check_at,
                  "rerun K lt points in at and add lt's cycle error (at_cycles, lt_cycle_error)")
      ->check(CLI::Range(0, 100000));
  sub->add_flag("--submit-only", o->submit_only, "slurm: return after submitting (then --collect DIR)");
  sub->add_option("--slurm-arg", o->slurm_args, "extra sbatch argument (repeatable), after the file's slurm: map");
  sub->add_option("--max-array", o->max_array,
                  "slurm: at most N array tasks, points dealt round robin (default: MaxArraySize)")
      ->check(CLI::Range(1, 1000000));
  sub->add_flag("--refine-front", o->refine_front,
                "with sample: in the sweep file, rerun the sampled points on a front as whole frames "
                "(results.csv: sampled true/false; the fronts use the whole frames)");
  sub->add_flag("--reuse-stale", o->reuse_stale,
                "keep the points done by another build or from other inputs instead of "
                "rerunning them (results.csv: provenance stale)");
  add_report_flags(*sub, o->no_html, o->no_progress);
  add_cache_flag(*sub);
  sub->add_option("--run-task", o->run_task, "(internal) run one Slurm array task of submission folder SWEEP")
      ->group("");
  sub->callback([o, &run] {
    run = [o] {
      if (o->submit_only && o->executor != "slurm") {
        std::cerr << "rbsim: error: --submit-only: needs --executor slurm\n";
        return kExitBadInput;
      }
      return run_sweep(*o);
    };
  });
}

}  // namespace rbsim::cmd
