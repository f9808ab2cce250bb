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
};

SweepFile parse_sweep_file(const std::string& path);
// Same from text; `path` names it in errors and is the base of relative paths.
SweepFile parse_sweep_text(const std::string& text, const std::string& path);

}  // namespace rbsim::sweep
