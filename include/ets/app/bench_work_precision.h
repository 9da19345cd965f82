#pragma once
// `ets bench work-precision CASE.toml --out DIR` (issue: run time against error). Fills the
// case's bed once, computes a reference (Newton, tolerance 1e-11, converged stagger, four times
// the largest increment count), then runs the matrix method × tolerance × stagger × increments
// on the same bed and writes one row per run: wall seconds, evaluations and the curve error
// (work_precision.h) against the reference. Prints the Pareto front and, per method, the
// fastest run at each error level; draws work_precision.png.
#include <iosfwd>
#include <string>
#include <vector>

namespace ets {

struct WorkPrecisionOptions {
  std::string case_path;
  std::vector<std::string> sets;  ///< --set overrides of the case, applied to every run
  std::string out_dir;
  std::vector<std::string> methods = {"fire", "lbfgs", "newton"};
  std::vector<double> tolerances = {1e-4, 1e-6, 1e-8};
  std::vector<std::string> staggers = {"lagged", "converged"};
  std::vector<int> increments = {25, 50, 100};
  double reference_tolerance = 1e-11;
  int reference_factor = 4;       ///< reference increments = this × the largest of `increments`
  double max_seconds = 900.0;     ///< wall-time bound of each run's compaction, s
  /// Throws InputError naming the option, value and valid range.
  void validate() const;
};

struct WorkPrecisionRow {
  std::string method, stagger, status;
  double tolerance = 0.0;
  int increments = 0, increments_done = 0, evaluations = 0, hessians = 0;
  double final_solid_fraction = 0.0, seconds = 0.0, error = 0.0;
  int compared = 0;               ///< curve rows the error was taken over
};

struct WorkPrecisionReport {
  std::string reference_status;
  std::vector<WorkPrecisionRow> rows;
  std::vector<int> front;         ///< indices into rows (completed runs only)
};

WorkPrecisionReport run_work_precision(const WorkPrecisionOptions& options, std::ostream& out);

}  // namespace ets
