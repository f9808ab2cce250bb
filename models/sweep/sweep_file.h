// Sweep files of `rbsim sweep` (design-space exploration): strict YAML naming a base run
// config and the points to run from it. Top-level keys:
//   run: FILE | {run config map}       the base run config (paths relative to this file)
//   set: {KEY: VALUE, ...}             applied to every point (its own keys override these)
//   grid: {KEY: [V, ...], ...}         full factorial, keys in file order
//   points: [{KEY: VALUE, ...}, ...]   explicit points, added after the grid
//   random: {count: N, seed: S, ranges: {KEY: [LO, HI], ...}}   uniform points
//   reference: {KEY: VALUE, ...}       base + set + these: the frame image error is measured
//                                      against (absent: no image-error columns)
//   slurm: {partition, time, cpus_per_task, mem, account, args: [...]}   sbatch options
//   objectives: [COLUMN, ...]          results.csv columns the fronts are over, each
//                                      minimised (default [cycles, area_mm2, image_rmse])
//   workloads: [SCENE | {scene: F} | {run: F}, with optional name: N]   every point runs on
//                                      every workload (default: one, the base config, "base")
//   baseline: {KEY: VALUE, ...}        the design suite.csv normalises to (default: the first)
//   sample: {fraction: F, seed: S}     every point a sampled frame (render.sample); with a
//                                      reference, each distinct picture is traced once whole
//                                      (golden) for the image error: plan.h, picture points
// KEY is any `--set` key (settings registry), `arch.PATH` (an ArchParams key), `arch`
// (a built-in name or an arch file) or `scene` (a scene file replacing the base's scene).
// Errors are InputError "FILE:LINE: problem".
#pragma once

#include <string>
#include <vector>

namespace rbsim::sweep {

// One KEY: VALUE of the sweep file; value is the scalar text ("[x, y, z]" for a vec3),
// paths of `arch` and `scene` already made absolute.
struct Assignment {
  std::string key;
  std::string value;
  int line = 0;
};

struct SlurmOptions {
  std::string partition, time, mem, account;
  int cpus_per_task = 0;  // 0: sbatch's default
  std::vector<std::string> args;  // passed to sbatch as they are
};

// A workload: a scene file replacing the base config's scene (as the `scene` key does) or
// a run config replacing the base config. Its name (the file's stem unless given) is the
// results' `workload` column; names are unique within a sweep.
struct Workload {
  std::string name;
  std::string scene;      // absolute path; empty for a run config workload
  std::string run;        // absolute path of a run config; empty for a scene workload
  std::string run_text;   // that file's text
  std::vector<Assignment> set;  // the workload's own KEY: VALUE (e.g. intersect.max_depth)
  int line = 0;
};

// The front objectives when the sweep file gives none.
inline const std::vector<std::string>& default_objectives() {
  static const std::vector<std::string> columns = {"cycles", "area_mm2", "image_rmse"};
  return columns;
}

struct SweepFile {
  std::string path;         // absolute
  std::string text;         // the file as read (report.html shows it)
  std::string base_text;    // the run config's text (inline: this file's lines, padded)
  std::string base_source;  // the run config's file (inline: this file)
  std::vector<Assignment> set;
  std::vector<std::string> axes;  // grid, points and random keys in order of appearance
  std::vector<std::vector<Assignment>> points;  // grid points, then explicit, then random
  std::vector<int> point_lines;   // the line each point comes from
  bool has_reference = false;
  std::vector<Assignment> reference;
  int reference_line = 0;
  SlurmOptions slurm;
  std::vector<std::string> objectives = default_objectives();
  std::vector<Workload> workloads;     // empty: the base config alone (workload "base")
  std::vector<Assignment> baseline;    // as written; empty: the first design
  int baseline_line = 0;
  std::size_t baseline_point = 0;      // index into points of the baseline design
  std::vector<Assignment> sample;      // render.sample.fraction (and .seed); empty: whole frames
  int sample_line = 0;
};

SweepFile parse_sweep_file(const std::string& path);
// Same from text; `path` names it in errors and is the base of relative paths.
SweepFile parse_sweep_text(const std::string& text, const std::string& path);

}  // namespace rbsim::sweep
