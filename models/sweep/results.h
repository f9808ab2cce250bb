// The tables of a sweep, built from the point folders alone (so --collect and every
// executor give the same tables): results.csv, one row per point (a design on a
// workload); pareto.csv, per workload the rows no other row of that workload beats in all
// of the sweep's objectives (default cycles, area_mm2, image_rmse); suite.csv, one row per
// design: each objective's geometric mean over the workloads of the value normalised to
// the baseline design's, and the front over those means.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sweep/columns.h"
#include "sweep/layout.h"

namespace rbsim::sweep {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const;  // -1 when absent
};

struct Summary {
  int points = 0, ok = 0, failed = 0, not_run = 0;
  // The reference and the --check-at reruns that did not finish (their columns stay empty).
  std::vector<std::string> extra_missing;
};

// results.csv's table: point, status (ok | failed | not_run), error, workload, design,
// one column per axis, then the metrics of report.json (cycles: the frame's elapsed
// cycles; ray_cycles: each ray's summed), the figures at the architecture's clock, the
// image error against the reference and the per-component area and energy. Metrics a
// point's report does not have (area and energy of golden) are left empty.
// bands: when given, one entry per row: each area.<c>_mm2 / energy.<c>_uj column of the row
// with its cost-model band factor f (report.json's interval is [value / f, value * f]).
using RowBands = std::map<std::string, double>;
Table results_table(const Layout& layout, const SweepPlan& plan, Summary* summary = nullptr,
                    std::vector<RowBands>* bands = nullptr);


// Two objective values within this relative distance are equal: a tie, not a win.
inline constexpr double kTieTolerance = 1e-9;
bool tied(double a, double b);

// One entry of a front: its first member (index) and the members tied with it (equal in
// every objective within kTieTolerance), in index order.
struct FrontEntry {
  std::size_t member = 0;
  std::vector<std::size_t> tied_with;
};
// The non-dominated rows among `objectives` (smaller is better in each; a missing value,
// +inf, is worse than any; a difference within kTieTolerance is none), ties grouped.
std::vector<FrontEntry> pareto_entries(const std::vector<std::vector<double>>& objectives);
// Every non-dominated index (the members of pareto_entries, ties included), ascending.
std::vector<std::size_t> pareto_front(const std::vector<std::vector<double>>& objectives);

// Rows of a sampled point whose design has a whole-frame ok row on the same workload
// (`rbsim sweep --refine-front` reran it in full): the fronts and suite.csv use the whole
// frame's row instead; results.csv keeps both (its `sampled` column says which).
std::set<std::size_t> superseded_rows(const Table& results);

// The objectives of `columns` that some ok row of `table` has a value in (an objective no
// row has, such as image_rmse without a reference, is left out), as column indices.
std::vector<int> present_objectives(const Table& table, const std::vector<std::string>& columns);

// pareto.csv: per workload (in order of first appearance), the front entries of the ok
// rows over `objectives`; results.csv's columns plus tied_with (the points tied with the
// entry's row, space-separated) and robustness: `robust` when the entry is on its
// workload's front at every corner of the cost model's band, else `fragile`. A corner
// prices every design alike (the model's error is the same for all): each class of
// components with one band factor f (`bands`, per row) at value * f or value / f, and the
// objectives made of area and energy (area_mm2, energy_uj, power_mw, edp, edap and the
// component columns) follow; cycles and image errors have no band. Without bands every
// entry is robust.
Table pareto_table(const Table& results, const std::vector<std::string>& objectives,
                   const std::vector<RowBands>& bands = {});

// suite.csv: one row per design (first appearance order): design, its axis values
// (`axes`), workloads (how many it has an ok row on), geomean.<objective> (geometric mean
// over the workloads of value / the baseline design's value on that workload; empty
// unless the design and the baseline are ok on every workload), suite (front | dominated
// | incomplete) and tied_with (designs tied with a front entry).
Table suite_table(const Table& results, const std::vector<std::string>& axes,
                  const std::vector<std::string>& objectives, const std::string& baseline_design);

std::string csv_text(const Table& table);  // RFC 4180 quoting where a cell needs it

// Image error of frame.exr against the reference's: RMS and max |difference| over RGB,
// and pixels whose patch id differs. Throws std::runtime_error on unreadable files or
// different sizes.
struct ImageError {
  double rmse = 0, max_abs = 0;
  long long patch_mismatch = 0;
};
ImageError image_error(const fs::path& exr, const fs::path& reference_exr);

// results.csv, pareto.csv and suite.csv written atomically into the layout's folder;
// returns counts.
Summary write_tables(const Layout& layout, const SweepPlan& plan);

}  // namespace rbsim::sweep
