// Adapter to NLopt's LD_LBFGS; the only file that sees nlopt.hpp.
//
// NLopt knows nothing of the residual ratio, so the objective callback does the bookkeeping:
// it stops the run (nlopt::forced_stop) at the first evaluation with residual <= tolerance,
// remembers the lowest-energy finite point in case the run ends otherwise, and hides
// non-finite evaluations from NLopt (see lbfgs.h). NLopt's C++ API reports forced stops,
// roundoff and failures by throwing; each is mapped to a Termination here, so none escapes.
// Exceptions thrown by the Objective itself are carried across NLopt's C code in an
// exception_ptr and rethrown unchanged.
#include "ets/solve/lbfgs.h"

#include <cassert>
#include <cmath>
#include <exception>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "option_check.h"

namespace ets {
namespace {

using detail::str;

void require(bool ok, const char* name, double value, const std::string& valid) {
  detail::require_option(ok, "lbfgs", name, value, valid);
}

/// State shared with the NLopt callback.
struct Run {
  Run(Objective& f, double tol, Eigen::Index n)
      : objective(f), tolerance(tol), point(n), gradient(n), finite_gradient(n) {}

  Objective& objective;
  double tolerance;
  Eigen::VectorXd point;            // x of the current evaluation
  Eigen::VectorXd gradient;         // gradient of the current evaluation
  Eigen::VectorXd finite_gradient;  // gradient of the last finite evaluation
  bool any_finite = false;
  Eigen::VectorXd best_x;           // lowest energy among finite evaluations (or converged)
  Evaluation best;
  double lowest_energy = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  int decreases = 0;
  int non_finite_since_decrease = 0;
  bool converged = false;
  bool stopping = false;  // the run is over; NLopt may still call until its line search ends
  std::exception_ptr error;
};

double callback(unsigned n, const double* x, double* grad, void* data) {
  Run& run = *static_cast<Run*>(data);
  // NLopt notices a forced stop only between line searches, so after one it may call again:
  // refuse without evaluating.
  if (run.stopping) throw nlopt::forced_stop();
  run.point = Eigen::Map<const Eigen::VectorXd>(x, n);
  Evaluation e;
  try {
    e = run.objective.evaluate(run.point, run.gradient);
  } catch (...) {
    run.error = std::current_exception();
    run.stopping = true;
    throw nlopt::forced_stop();
  }
  ++run.evaluations;

  const bool finite =
      std::isfinite(e.energy) && std::isfinite(e.residual_ratio) && run.gradient.allFinite();
  if (!finite) {
    if (!run.any_finite) {
      run.stopping = true;
      throw nlopt::forced_stop();
    }
    ++run.non_finite_since_decrease;
    if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = run.finite_gradient;
    return HUGE_VAL;
  }

  // The point to return: the lowest energy, which is where a descent method has made its
  // progress (the residual ratio is relative to the forces of each point, so a lower one is
  // not a point nearer equilibrium); a converged point replaces it below.
  if (!run.any_finite || e.energy < run.best.energy) {
    run.best_x = run.point;
    run.best = e;
  }
  if (run.any_finite && e.energy < run.lowest_energy) {
    ++run.decreases;
    run.non_finite_since_decrease = 0;
  }
  if (e.energy < run.lowest_energy) run.lowest_energy = e.energy;
  run.any_finite = true;
  run.finite_gradient = run.gradient;
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = run.gradient;
  if (e.residual_ratio <= run.tolerance) {
    run.best_x = run.point;
    run.best = e;
    run.converged = true;
    run.stopping = true;
    throw nlopt::forced_stop();
  }
  return e.energy;
}

std::string describe(nlopt::result r) {
  switch (r) {
    case nlopt::FTOL_REACHED: return "energy change at roundoff level (ftol_rel)";
    case nlopt::XTOL_REACHED: return "step at roundoff level (xtol)";
    case nlopt::SUCCESS: return "NLopt's built-in gradient test (max |g_i| <= 1e-8) ended the run";
    default: return "NLopt stopped with result " + str(static_cast<int>(r));
  }
}

}  // namespace

void LbfgsOptions::validate() const {
  require(tolerance > 0.0 && std::isfinite(tolerance), "tolerance", tolerance,
          "must be finite and > 0");
  require(max_evaluations >= 1, "max_evaluations", max_evaluations, "must be >= 1");
  require(memory >= 1, "memory", memory, "must be >= 1");
}

LbfgsMinimizer::LbfgsMinimizer(const LbfgsOptions& options) : options_(options) {
  options_.validate();
}

MinimizerSummary LbfgsMinimizer::minimize_to(Objective& objective, Eigen::VectorXd& x,
                                             double tolerance) const {
  assert(tolerance > 0.0);
  assert(x.size() == objective.size());
  const auto n = static_cast<unsigned>(x.size());
  Run run(objective, tolerance, x.size());

  Termination termination = Termination::Failed;
  std::string message;
  try {
    nlopt::opt opt(nlopt::LD_LBFGS, n);
    opt.set_min_objective(callback, &run);
    opt.set_vector_storage(static_cast<unsigned>(options_.memory));
    opt.set_maxeval(options_.max_evaluations);
    opt.set_ftol_rel(1e-15);
    opt.set_xtol_rel(0.0);
    std::vector<double> xv(x.data(), x.data() + x.size());
    double f = 0.0;
    const nlopt::result r = opt.optimize(xv, f);
    if (r == nlopt::MAXEVAL_REACHED) {
      termination = Termination::MaxIterations;
      message = "evaluation limit " + str(options_.max_evaluations) + " reached";
    } else {
      termination = Termination::Stalled;
      message = describe(r);
    }
  } catch (const nlopt::forced_stop&) {
    // Only the callback forces a stop; `run` says why (converged, non-finite start, or an
    // exception of the Objective).
  } catch (const nlopt::roundoff_limited&) {
    termination = Termination::Stalled;
    message = "NLopt: roundoff limited";
  } catch (const std::bad_alloc&) {
    termination = Termination::Failed;
    message = "NLopt: out of memory";
  } catch (const std::invalid_argument& e) {
    termination = Termination::Failed;
    message = std::string("NLopt: ") + e.what();
  } catch (const std::runtime_error& e) {
    termination = Termination::Failed;
    message = std::string("NLopt: ") + e.what() + " (for LD_LBFGS usually a failed line search)";
  }
  if (run.error) std::rethrow_exception(run.error);

  MinimizerSummary summary;
  summary.evaluations = run.evaluations;
  summary.iterations = run.decreases;
  if (!run.any_finite) {
    const bool evaluated = run.evaluations > 0;
    summary.termination = evaluated ? Termination::NonFinite : termination;
    summary.message = evaluated ? "non-finite energy or gradient at the start point" : message;
    summary.energy = std::numeric_limits<double>::quiet_NaN();
    summary.residual_ratio = std::numeric_limits<double>::quiet_NaN();
    return summary;
  }
  x = run.best_x;
  summary.energy = run.best.energy;
  summary.residual_ratio = run.best.residual_ratio;
  if (run.converged) {
    summary.termination = Termination::Converged;
    summary.message = "residual ratio " + str(run.best.residual_ratio) + " after " +
                      str(run.evaluations) + " evaluations";
  } else if (run.non_finite_since_decrease > 0 && termination != Termination::MaxIterations) {
    summary.termination = Termination::NonFinite;
    summary.message = str(run.non_finite_since_decrease) +
                      " non-finite evaluations since the last decrease (" + message +
                      "); returning the best finite point";
  } else {
    summary.termination = termination;
    summary.message = message + ", residual ratio " + str(run.best.residual_ratio);
  }
  return summary;
}

}  // namespace ets
