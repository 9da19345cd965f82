#pragma once
// `ets bench skips [CASE.toml]` (issue 4: what each skip saves, and that it changes nothing).
// Fills the case's bed once, then runs the first `increments` increments of the case's own
// load schedule with the default settings, and with each skip switched alone away from its
// default (those on by default off, solver.linearised_volumes on), `repeats` times in turn (so
// that a noisy machine slows all configurations alike). Prints per configuration the median
// compaction seconds, the time ratio to the defaults, the evaluations, the skips' counters, and
// the largest relative difference of the punch and die-wall pressures from the default curve.
// A last row runs all on from the bed moved by roundoff (1e-12 R0 per coordinate): on random
// beds that alone can pick another branch of equilibria at coarse increments, and its
// difference is the floor against which the skips' differences are read.
#include <iosfwd>
#include <string>
#include <vector>

namespace ets {

struct SkipsOptions {
  std::string case_path = "cases/mcc_die.toml";  ///< displacement control, fixed increments
  std::vector<std::string> sets;  ///< --set overrides of every run
  int increments = 6;             ///< the first increments of the case's schedule, >= 1
  int repeats = 3;                ///< runs per configuration (the median is reported), >= 1
  double max_seconds = 1800.0;    ///< wall-time bound of each run's compaction, s
  /// Throws InputError naming the option, value and valid range.
  void validate() const;
};

struct SkipsRow {
  /// The solver key switched ("none": the defaults; "roundoff": the defaults, bed moved by
  /// kRoundoffShift).
  std::string skip;
  std::string setting;            ///< its --set text ("" for "none" and "roundoff")
  bool off = false;               ///< the row switches a default-on skip off (else on, or none)
  std::string status;             ///< of the first repeat
  int increments_done = 0, evaluations = 0, hessians = 0;
  int neighbor_builds = 0, symbolic_analyses = 0;
  int newton_steps = 0, newton_factorizations = 0;  ///< of consistent Newton
  int cells_skipped = 0, cells_exact = 0, tessellations = 0;  ///< the linearised-volume counters
  int local_updates = 0;  ///< state updates with local cells (solver.local_cells)
  int cells_rebuilt = 0;  ///< cells rebuilt from their topology (solver.cell_topology)
  double seconds = 0.0;           ///< median compaction time (tessellation + geometry + minimisation), s
  /// seconds over the defaults' seconds: what a default-on skip saves (> 1 when it is off)
  double ratio = 1.0;
  /// The larger, for the upper punch and the die-wall pressure, of max_k |ΔP_k| / max_k P_k over
  /// the increments both runs reached, against the defaults' run (0 for "none").
  double max_difference = 0.0;
};

/// The roundoff row's shift of every coordinate, in units of the granule's R0.
inline constexpr double kRoundoffShift = 1e-12;

struct SkipsReport {
  std::vector<SkipsRow> rows;     ///< "none" first, then one per skip, then "roundoff"
};

SkipsReport run_skips_bench(const SkipsOptions& options, std::ostream& out);

}  // namespace ets
