#pragma once
// One interface for every minimiser of the incremental potential. Variables and energy are in
// whatever (scaled) units the Objective uses; the stopping test is the residual ratio the
// Objective reports (ets-model.md §7), never a gradient norm or an energy change.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace ets {

/// What one evaluation returns besides the gradient.
struct Evaluation {
  double energy = 0.0;          ///< objective value
  double residual_ratio = 0.0;  ///< max_i |f_i| / F̄ at this point (0 when there is no force)
};

/// A smooth function to minimise. evaluate() fills `gradient` (same size as x).
class Objective {
 public:
  virtual ~Objective() = default;
  virtual Eigen::Index size() const = 0;
  virtual Evaluation evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) = 0;
  /// The Hessian at x (symmetric, same variables as evaluate). Returns false when the
  /// objective has none or it cannot be formed at x; second-order methods then fail.
  virtual bool hessian(const Eigen::VectorXd& /*x*/, Eigen::SparseMatrix<double>& /*H*/) {
    return false;
  }
};

enum class Termination {
  Converged,       ///< residual ratio <= tolerance
  MaxIterations,   ///< iteration or evaluation budget spent
  Stalled,         ///< no further progress possible (line search failed, roundoff limited)
  NonFinite,       ///< the objective returned NaN or Inf
  Failed,          ///< the underlying library reported an error
};
const char* to_string(Termination t);

struct MinimizerSummary {
  Termination termination = Termination::Failed;
  std::string message;
  int iterations = 0;
  int evaluations = 0;
  double residual_ratio = 0.0;  ///< at the returned x
  double energy = 0.0;          ///< at the returned x
  int fallbacks = 0;            ///< later minimisers a chain had to run (fallback.h)
  /// Newton: the residual ratio at the start and after every accepted step (others: empty).
  std::vector<double> residual_history;
  /// Newton: wall time in the sparse factorisations and solves, s (others: 0).
  double factorization_seconds = 0.0;
  int symbolic_analyses = 0;    ///< Newton: CHOLMOD symbolic analyses (others: 0)
  bool converged() const { return termination == Termination::Converged; }
};

class Minimizer {
 public:
  virtual ~Minimizer() = default;
  /// Minimises from x (in/out) until the residual ratio is <= `tolerance` (> 0). On return x
  /// is the best point found (the converged one when the summary says Converged) and the
  /// summary describes it.
  virtual MinimizerSummary minimize_to(Objective& objective, Eigen::VectorXd& x,
                                       double tolerance) const = 0;
  /// The tolerance of the minimiser's options.
  virtual double tolerance() const = 0;
  /// minimize_to the tolerance of the options.
  MinimizerSummary minimize(Objective& objective, Eigen::VectorXd& x) const {
    return minimize_to(objective, x, tolerance());
  }
};

}  // namespace ets
