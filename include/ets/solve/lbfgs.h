#pragma once
// Limited-memory BFGS through NLopt's LD_LBFGS (Lukšan's PLIS), with ETS's own stopping test:
// the run ends as soon as the Objective reports residual_ratio <= tolerance.
//
// NLopt's own stopping tests are reduced to roundoff level (ftol_rel = 1e-15, xtol_rel off), so
// they end a run only when no further progress is representable; that ending is Stalled. PLIS
// also has a built-in test max_i |g_i| <= 1e-8 that cannot be switched off; with ETS's scaling
// (forces ~ O(1)) it is stricter than any useful tolerance, and if it fires first the run is
// Stalled too.
//
// Non-finite evaluations: NLopt's line search misbehaves on NaN, so a non-finite energy or
// gradient is handed to NLopt as energy +HUGE_VAL with the last finite gradient, which makes
// the line search backtrack (bisection). The run is NonFinite only when no finite progress is
// possible: the start point is non-finite, or the run stopped with non-finite evaluations
// since the last energy decrease.
#include "ets/solve/minimizer.h"

namespace ets {

struct LbfgsOptions {
  /// Stop when the Objective's residual ratio is <= tolerance. Default 1e-6; valid: > 0.
  double tolerance = 1e-6;
  /// Budget of objective evaluations (line-search trials included). Default 10000;
  /// valid: >= 1.
  int max_evaluations = 10000;
  /// Number of correction pairs kept (NLopt's vector storage). Default 10; valid: >= 1.
  int memory = 10;

  /// Throws InputError (file "solver", key "solver.lbfgs.<name>") naming the first bad field
  /// and its valid range.
  void validate() const;
};

/// Returns the converged point on Converged, otherwise the finite point with the lowest energy
/// seen (the start point if no evaluation was finite). NLopt does not expose its
/// iteration count, so summary.iterations counts the evaluations that lowered the energy below
/// every earlier finite one (accepted or improving line-search trials); evaluations counts
/// every call of the Objective. Exceptions thrown by the Objective propagate unchanged.
class LbfgsMinimizer : public Minimizer {
 public:
  /// Validates the options (throws InputError).
  explicit LbfgsMinimizer(const LbfgsOptions& options = {});
  MinimizerSummary minimize_to(Objective& objective, Eigen::VectorXd& x,
                               double tolerance) const override;
  double tolerance() const override { return options_.tolerance; }
  const LbfgsOptions& options() const { return options_; }

 private:
  LbfgsOptions options_;
};

}  // namespace ets
