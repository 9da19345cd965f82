// FIRE 2.0, Algorithm 2 of Guénolé et al. (2020), with two deliberate details:
//  - on P <= 0 the half-step correction x ← x − dt/2·v uses the dt of the step just taken
//    (before the cut), so it really undoes half of that step;
//  - the displacement limit scales the velocity, not the position update, so that x_{k+1} − x_k
//    = dt·v always holds and the half-step correction stays exact.
// The forces at the corrected point are not re-evaluated: as in the paper, the next step uses
// the forces of the last evaluation, so every step costs exactly one evaluation.
// A trial point where the objective is not finite (ETS: a centre beyond a wall) is not taken:
// FIRE stays at the last point, stops (v = 0, dt cut, α reset) and tries a step at most half as
// long, up to kMaxNonFiniteTrials times in a row, as a line search backs off.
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

// Consecutive non-finite trials before the run ends NonFinite: each is at most half as long as
// the one before, so the last moves 2^-30 (1e-9) of the first: the point itself is at the edge.
constexpr int kMaxNonFiniteTrials = 30;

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
  int non_finite = 0;           // consecutive non-finite trials
  double step_cap = o.max_step;  // the displacement limit of the next step

  for (int i = 1; i <= o.max_iterations; ++i) {
    if (non_finite > 0) {  // backing off: from x, at rest
      trial = x;
    } else if (force.dot(velocity) > 0.0) {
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
    if (largest_step > step_cap) velocity *= step_cap / largest_step;
    trial += dt * velocity;

    const Evaluation e = objective.evaluate(trial, trial_gradient);
    ++summary.evaluations;
    summary.iterations = i;
    if (!finite(e, trial_gradient)) {
      const double moved = (trial - x).lpNorm<Eigen::Infinity>();
      if (++non_finite >= kMaxNonFiniteTrials) {
        summary.termination = Termination::NonFinite;
        summary.message = "non-finite energy or gradient at step " + str(i) + " after " +
                          str(non_finite) + " trials in a row (the last moving " + str(moved) +
                          "); returning the last finite point";
        return summary;
      }
      step_cap = 0.5 * moved;
      velocity.setZero();
      dt = std::max(dt * o.f_dec, o.dt_min);
      alpha = o.alpha0;
      downhill = 0;
      continue;
    }
    non_finite = 0;
    step_cap = o.max_step;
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
