#pragma once
// `ets bench scaling [CASE.toml]` (issue 4: cost against bed size). For each N, fills the case's
// bed scaled to N granules (same material, diameters and fill; die radius ∝ N^(1/3), so the
// bed keeps the case's aspect ratio) and runs the first `increments` of the case's own load
// schedule (loading.increments steps towards loading.target_solid_fraction), i.e. a run of
// `increments` steps to the solid fraction that the case reaches after them. Prints per N and
// thread count: seconds per increment, potential evaluations per increment, seconds per
// evaluation, the tessellation's share of the compaction, peak RSS, and the OpenMP speed-up over
// the first thread count; last the least-squares exponents of seconds per increment and per
// evaluation against N (log-log), per thread count.
//
// Peak RSS is the process's high-water mark (getrusage), so the Ns run in increasing order and
// each row's figure is the peak of that N's fill and runs (earlier, smaller Ns peak lower).
#include <iosfwd>
#include <string>
#include <vector>

namespace ets {

struct ScalingOptions {
  std::string case_path = "cases/mcc_die.toml";  ///< a cylindrical-die case
  std::vector<std::string> sets;  ///< --set overrides, applied before the scaling
  std::vector<int> particles = {1000, 4000, 16000};  ///< N, run in increasing order
  int increments = 4;             ///< the first increments of the case's schedule, >= 1
  /// OpenMP thread counts each N runs with (empty: the default count, thread_count()).
  std::vector<int> threads;
  double max_seconds = 1800.0;    ///< wall-time bound of each run's compaction, s
  std::string out_dir;            ///< runs go to DIR/N<N>_t<threads>/ (a temporary folder if empty)
  /// Throws InputError naming the option, value and valid range.
  void validate() const;
};

struct ScalingRow {
  int particles = 0, threads = 0;
  std::string status;             ///< of the run ("converged": every increment done)
  int increments_done = 0, evaluations = 0;
  double fill_seconds = 0.0;      ///< the pour and settle (once per N, before its runs)
  /// Compaction wall time, s: its timed stages (tessellation + geometry + minimisation), so
  /// without reading the bed and writing results.
  double seconds = 0.0;
  double seconds_per_increment = 0.0, evaluations_per_increment = 0.0;
  /// Compaction seconds over potential evaluations: the kernels' cost, free of how many
  /// evaluations a bed's rearrangements take.
  double seconds_per_evaluation = 0.0;
  double tessellation_share = 0.0;  ///< CGAL cells over the compaction time, in [0, 1]
  /// Increments that started from a bed carrying load (the previous increment's upper punch
  /// pressure > 0; the first increment of a levelled bed too), and their mean wall time, s (0
  /// without any): past first contact, where the rearrangement near jamming no longer sets the
  /// cost.
  int loaded_increments = 0;
  double seconds_per_loaded_increment = 0.0;
  double peak_rss_mb = 0.0;       ///< process high-water mark after this run, MiB
  double speedup = 1.0;           ///< seconds of the first thread count over this one's
};

struct ScalingReport {
  std::vector<ScalingRow> rows;   ///< by N, then thread count
  /// Per thread count (in the order of ScalingOptions::threads): the fitted exponent b of
  /// seconds per increment ≈ a·N^b; NaN with fewer than two Ns that completed an increment.
  std::vector<double> exponents;
  std::vector<double> evaluation_exponents;  ///< the same for seconds per evaluation
  std::vector<double> loaded_exponents;      ///< the same for seconds per loaded increment
  std::vector<int> threads;       ///< the thread counts the exponents belong to
};

ScalingReport run_scaling(const ScalingOptions& options, std::ostream& out);

/// Least-squares slope of log y against log x over the points with x, y > 0 (NaN for fewer
/// than two distinct x).
double loglog_slope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace ets
