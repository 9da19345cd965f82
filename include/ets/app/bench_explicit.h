#pragma once
// `ets bench explicit CASE.toml`: the quasi-static solver against a conventional explicit DEM
// integration (explicit_dynamics.h) of the same potential, bed and punch, in the same run.
#include <iosfwd>
#include <string>
#include <vector>

#include "ets/protocol/explicit_dynamics.h"

namespace ets {

struct ExplicitBenchOptions {
  std::string case_path;
  std::vector<std::string> sets;  ///< --set, as for `ets run`
  std::string out_dir;            ///< --out: the shared bed (a temporary folder if empty)
  ExplicitOptions dynamics;       ///< --speed, --update-every, --damping, --density, --max-seconds
};

struct ExplicitBenchReport {
  ExplicitSummary explicit_run;
  double quasi_static_seconds = 0.0;
  double quasi_static_residual = 0.0;   ///< the largest residual ratio of its increments
  std::string quasi_static_status;
  double wall_ratio = 0.0;              ///< explicit / quasi-static wall time (to the target)
  bool extrapolated = false;            ///< the explicit run stopped early: ratio scaled by D range
};

/// Fills the bed once, runs the case quasi-statically, then explicitly to the same target, and
/// prints both and the ratio. When the explicit run stops early (time bound), its wall time to
/// the target is extrapolated linearly in the solid-fraction range covered (the steps are
/// proportional to the punch travel; Δt only shrinks as P̄ grows, so this underestimates).
ExplicitBenchReport run_explicit_bench(const ExplicitBenchOptions& options, std::ostream& out);

}  // namespace ets
