#pragma once
// Newton's method on the Objective's sparse Hessian, globalised by a backtracking (Armijo)
// line search on the energy. Each step solves (H + τI) p = −g by CHOLMOD (sparse_cholesky.h):
// τ = 0 when H is positive definite, else the smallest of τ0·10^k that factorises (rattlers,
// buckling), which turns the step towards steepest descent. Variables without any Hessian
// entry (a particle without contacts) get a unit diagonal, so their step is −g = 0 and they
// never make the system singular. The stopping test is the residual ratio, as for every
// minimiser.
#include "ets/solve/minimizer.h"

namespace ets {

struct NewtonOptions {
  /// Stop when the Objective's residual ratio is <= tolerance. Default 1e-6; valid: > 0.
  double tolerance = 1e-6;
  /// Newton steps allowed. Default 200; valid: >= 1.
  int max_iterations = 200;
  /// Largest change of one variable in a step (the Objective's units; ETS scales positions by
  /// R̄0). Default 0.2; valid: > 0.
  double max_step = 0.2;
  /// Armijo constant of the sufficient-decrease test. Default 1e-4; valid: (0, 0.5).
  double armijo = 1e-4;
  /// Keep CHOLMOD's symbolic analysis while the Hessian's pattern does not change (false:
  /// analyse every Hessian, to measure what the reuse saves). Default true.
  bool reuse_symbolic = true;

  /// Throws InputError (key "solver.newton.<name>") naming the first bad field and its range.
  void validate() const;
};

/// Returns the converged point on Converged, otherwise the last accepted point. The message
/// of the summary states the largest shift used and the number of symbolic analyses.
class NewtonMinimizer : public Minimizer {
 public:
  explicit NewtonMinimizer(const NewtonOptions& options = {});
  MinimizerSummary minimize_to(Objective& objective, Eigen::VectorXd& x,
                               double tolerance) const override;
  double tolerance() const override { return options_.tolerance; }

 private:
  NewtonOptions options_;
};

}  // namespace ets
