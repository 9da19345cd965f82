#pragma once
// `ets bench stability`: a seeded random sweep of materials, beds, increments, targets and
// methods (issue: stability stress test). Every run must either converge (residual ratio at or
// below tolerance, stagger change at or below stagger_tol, finite outputs) or stop with a clear
// status and every converged increment on disk; anything else is a failure.
#include <cstdint>
#include <iosfwd>
#include <string>

namespace ets {

struct StabilityOptions {
  int runs = 40;
  std::uint64_t seed = 1;
  int particles = 30;          ///< granules per bed (die of radius 2·d_max)
  int max_increments = 200;    ///< increments are drawn from [10, max_increments]
  double max_seconds = 120.0;  ///< wall-time bound of each run's compaction, s
  std::string out_dir;         ///< where each run writes run_NNN/ (a temporary folder if empty)
};

struct StabilityReport {
  int runs = 0, converged = 0, reported = 0, failures = 0;
};

/// Runs the sweep, printing one line per run and the counts per parameter region to `out`,
/// and last `stability: N runs, C converged, R reported non-convergence, F failures`.
StabilityReport run_stability(const StabilityOptions& options, std::ostream& out);

}  // namespace ets
