// The points of a sweep resolved to run configs (rbsim sweep): every point of the sweep
// file is the base run config with `set:` and its own keys applied, checked the way
// `rbsim run` checks its config (settings, architecture, the chip can run the scene),
// written out as config.resolved.yaml text. Its id hashes that text with the content of
// the files the point reads and the build id (sweep/provenance.h), so the same settings on
// the same inputs by the same build always land in the same folder (a rerun resumes; a
// changed sweep file, an edited input file or another build adds folders).
#pragma once

#include <functional>
#include <set>
#include <string>
#include <vector>

#include "golden/enum_names.h"
#include "scene/chip_fit.h"
#include "sweep/sweep_file.h"

namespace rbsim::sweep {

// picture: a sampled point's whole frame for its image error (sweep file `sample:` with a
// reference): the point's picture keys only, traced by the golden model, once per distinct
// picture (see make_plan).
enum class PointKind { point, reference, check_at, picture };
inline constexpr EnumName<PointKind> kPointKindNames[] = {
    {"point", PointKind::point}, {"reference", PointKind::reference}, {"check_at", PointKind::check_at},
    {"picture", PointKind::picture}};
inline const char* to_string(PointKind kind) { return name_of(kPointKindNames, kind); }

struct PlannedPoint {
  std::string id;
  PointKind kind = PointKind::point;
  int line = 0;                         // where the sweep file names it
  std::vector<std::string> axis_values;  // resolved value of every axis (SweepPlan::axes)
  std::string config_text;  // the resolved run config; empty when `error` is set
  std::string error;        // an invalid combination (recorded, never run)
  int width = 0, height = 0;
  std::string checks;       // check_at: the id of the lt point it reruns in at
  bool lt = false;          // render.model is lt (a check_at candidate)
  std::vector<Assignment> assignments;  // the point's own keys, as the sweep file gives them
  std::string workload;     // the workload's name (SweepFile::workloads; "base" without)
  std::string design;       // the design (the point without its workload): design_id
  // Provenance (sweep/provenance.h) of the run the plan wants: empty when `error` is set.
  std::string config_hash, inputs_hash, sim_build;
  bool reused = false;  // --reuse-stale: `id` is an older run of the same config
  bool sampled = false;  // a sampled frame (render.sample): its figures are estimates
  std::string picture;   // a sampled point's picture point (its image error), or empty
  ChipLimits limits;     // the split's registers (arch.max_order, max_net): a picture key
};

struct SweepPlan {
  std::vector<std::string> axes;
  std::vector<PlannedPoint> points;  // the sweep's points (duplicates dropped), then check_at
  // The image error's reference frame of each workload (workloads' order); empty: none.
  std::vector<PlannedPoint> references;
  int duplicates = 0;                // points whose settings repeat an earlier point
  std::vector<std::string> workloads;   // names, in the sweep file's order
  std::vector<std::string> objectives;  // the fronts' columns, each minimised
  std::string baseline_design;          // the design suite.csv normalises to
};

// The workload name of a sweep without `workloads:` (the base run config as it is).
inline constexpr const char* kBaseWorkload = "base";

// The reference of `workload` in `plan`, or null.
const PlannedPoint* reference_of(const SweepPlan& plan, const std::string& workload);

// Resolves every point. Bad values of single keys and points whose frame size differs
// from the reference's are errors of the sweep file (InputError FILE:LINE); a combination
// the run config or the architecture rejects is recorded in the point's `error`.
// check_at > 0 adds that many at reruns of lt points, spread evenly over the sweep.
// A sweep with `sample:` samples every point's frame; with a reference each sampled point
// also gets a picture point, whose image error is the point's: its keys are the point's
// without `arch` and the arch.* keys, which change the timing but not a hit, except the
// registers' size (arch.max_order, arch.max_net: the split), with render.model golden and
// no sample. Points that differ only in timing share one picture.
// A point for which `has_run(id, kind)` is true has run already under its id (same config,
// inputs and build: it was valid), so its scene is not split and checked again (resume).
using HasRun = std::function<bool(const std::string& id, PointKind kind)>;
// `refine`: ids of sampled points that also get a whole-frame point (the same keys without
// the sweep's sample:, `rbsim sweep --refine-front`), placed after them.
SweepPlan make_plan(const SweepFile& sweep, int check_at = 0, const HasRun& has_run = {},
                    const std::set<std::string>& refine = {});

// 16 hex digits of FNV-1a 64 of `text`.
std::string point_id(const std::string& text);
// A design's id: point_id of its keys (set: and its own, "KEY=VALUE" lines as the sweep
// file gives them), the same on every workload.
std::string design_id(const SweepFile& sweep, std::size_t point);

}  // namespace rbsim::sweep
