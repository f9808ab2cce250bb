// The tables of a sweep, built from the point folders alone (so --collect and every
// executor give the same tables): results.csv, one row per point; pareto.csv, the rows no
// other row beats in all of cycles, area_mm2 and image_rmse.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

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

// results.csv's table: point, status (ok | failed | not_run), error, one column per axis,
// then the metrics of report.json and the image error against the reference. Metrics a
// point's report does not have (area and energy before a model exists) are left empty.
Table results_table(const Layout& layout, const SweepPlan& plan, Summary* summary = nullptr);

// Indices of the non-dominated rows among `objectives` (smaller is better in each; a
// missing value is worse than any). Ties (equal vectors) are all kept.
std::vector<std::size_t> pareto_front(const std::vector<std::vector<double>>& objectives);
// The rows of results.csv on the front of cycles, area_mm2 and image_rmse (status ok;
// an objective no row has is left out).
Table pareto_table(const Table& results);

std::string csv_text(const Table& table);  // RFC 4180 quoting where a cell needs it

// Image error of frame.exr against the reference's: RMS and max |difference| over RGB,
// and pixels whose patch id differs. Throws std::runtime_error on unreadable files or
// different sizes.
struct ImageError {
  double rmse = 0, max_abs = 0;
  long long patch_mismatch = 0;
};
ImageError image_error(const fs::path& exr, const fs::path& reference_exr);

// results.csv and pareto.csv written atomically into the layout's folder; returns counts.
Summary write_tables(const Layout& layout, const SweepPlan& plan);

}  // namespace rbsim::sweep
