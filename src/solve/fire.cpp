// FIRE 2.0, Algorithm 2 of Guénolé et al. (2020), with two deliberate details:
//  - on P <= 0 the half-step correction x ← x − dt/2·v uses the dt of the step just taken
//    (before the cut), so it really undoes half of that step;
//  - the displacement limit scales the velocity, not the position update, so that x_{k+1} − x_k
//    = dt·v always holds and the half-step correction stays exact.
// The forces at the corrected point are not re-evaluated: as in the paper, the next step uses
// the forces of the last evaluation, so every step costs exactly one evaluation.
#include "ets/solve/fire.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "option_check.h"

namespace ets {
namespace {

using detail::str;

void require(bool ok, const char* name, double value, const std::string& valid) {
  detail::require_option(ok, "fire", name, value, valid);
}

bool finite(const Evaluation& e, const Eigen::VectorXd& gradient) {
  return std::isfinite(e.energy) && std::isfinite(e.residual_ratio) && gradient.allFinite();
}

}  // namespace

void FireOptions::validate() const {
  require(tolerance > 0.0 && std::isfinite(tolerance), "tolerance", tolerance,
          "must be finite and > 0");
  require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
  require(dt_max > 0.0 && std::isfinite(dt_max), "dt_max", dt_max, "must be finite and > 0");
  require(dt_min > 0.0, "dt_min", dt_min, "must be > 0");
  require(dt_initial >= dt_min && dt_initial <= dt_max, "dt_initial", dt_initial,
          "must be in [dt_min, dt_max] = [" + str(dt_min) + ", " + str(dt_max) + "]");
  require(n_delay >= 0, "n_delay", n_delay, "must be >= 0");
  require(f_inc > 1.0 && std::isfinite(f_inc), "f_inc", f_inc, "must be finite and > 1");
  require(f_dec > 0.0 && f_dec < 1.0, "f_dec", f_dec, "must be in (0, 1)");
  require(alpha0 > 0.0 && alpha0 < 1.0, "alpha0", alpha0, "must be in (0, 1)");
  require(f_alpha > 0.0 && f_alpha <= 1.0, "f_alpha", f_alpha, "must be in (0, 1]");
  require(max_uphill >= 1, "max_uphill", max_uphill, "must be >= 1");
  require(max_step > 0.0 && std::isfinite(max_step), "max_step", max_step,
          "must be finite and > 0");
}

FireMinimizer::FireMinimizer(const FireOptions& options) : options_(options) {
  options_.validate();
}

MinimizerSummary FireMinimizer::minimize_to(Objective& objective, Eigen::VectorXd& x,
                                            double tolerance) const {
  assert(tolerance > 0.0);
  assert(x.size() == objective.size());
  const FireOptions& o = options_;
  const Eigen::Index n = x.size();
  MinimizerSummary summary;

  Eigen::VectorXd gradient(n);
  Evaluation current = objective.evaluate(x, gradient);
  summary.evaluations = 1;
  summary.energy = current.energy;
  summary.residual_ratio = current.residual_ratio;
  if (!finite(current, gradient)) {
    summary.termination = Termination::NonFinite;
    summary.message = "non-finite energy or gradient at the start point";
    return summary;
  }
  if (current.residual_ratio <= tolerance) {
    summary.termination = Termination::Converged;
    summary.message = "residual ratio " + str(current.residual_ratio) + " at the start point";
    return summary;
  }

  Eigen::VectorXd force = -gradient;
  Eigen::VectorXd velocity = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd trial(n);
  Eigen::VectorXd trial_gradient(n);
  double dt = o.dt_initial;
  double alpha = o.alpha0;
  int downhill = 0;
  int uphill = 0;

  for (int i = 1; i <= o.max_iterations; ++i) {
    if (force.dot(velocity) > 0.0) {
      ++downhill;
      uphill = 0;
      if (downhill > o.n_delay) {
        dt = std::min(dt * o.f_inc, o.dt_max);
        alpha *= o.f_alpha;
      }
      trial = x;
    } else {
      downhill = 0;
      ++uphill;
      if (uphill > o.max_uphill) {
        summary.termination = Termination::Stalled;
        summary.message = str(o.max_uphill) + " consecutive uphill steps (F·v <= 0), residual ratio " +
                          str(current.residual_ratio);
        return summary;
      }
      trial = x - 0.5 * dt * velocity;
      velocity.setZero();
      if (i >= o.n_delay) {
        dt = std::max(dt * o.f_dec, o.dt_min);
        alpha = o.alpha0;
      }
    }

    velocity += dt * force;
    const double force_norm = force.norm();
    if (force_norm > 0.0) {
      velocity = (1.0 - alpha) * velocity + (alpha * velocity.norm() / force_norm) * force;
    }
    const double largest_step = dt * velocity.lpNorm<Eigen::Infinity>();
    if (largest_step > o.max_step) velocity *= o.max_step / largest_step;
    trial += dt * velocity;

    const Evaluation e = objective.evaluate(trial, trial_gradient);
    ++summary.evaluations;
    summary.iterations = i;
    if (!finite(e, trial_gradient)) {
      summary.termination = Termination::NonFinite;
      summary.message = "non-finite energy or gradient at step " + str(i) +
                        "; returning the previous point";
      return summary;
    }
    x.swap(trial);
    gradient.swap(trial_gradient);
    force = -gradient;
    current = e;
    summary.energy = e.energy;
    summary.residual_ratio = e.residual_ratio;
    if (e.residual_ratio <= tolerance) {
      summary.termination = Termination::Converged;
      summary.message = "residual ratio " + str(e.residual_ratio) + " after " + str(i) + " steps";
      return summary;
    }
  }
  summary.termination = Termination::MaxIterations;
  summary.message = "iteration limit " + str(o.max_iterations) + " reached, residual ratio " +
                    str(current.residual_ratio);
  return summary;
}

}  // namespace ets
