#include "ets/solve/newton.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>

#include "ets/solve/sparse_cholesky.h"
#include "option_check.h"

namespace ets {
namespace {

using detail::str;

// Backtracking halvings before a step counts as failed: 2^-30 of a step is below roundoff.
constexpr int kMaxHalvings = 30;
// Energy changes within this fraction of |E| are roundoff: near the solution a Newton step
// lowers Π by ~|g|²/k, far below the digits of Π. There a step is accepted when it lowers the
// residual ratio instead.
constexpr double kEnergyRoundoff = 1e-12;

bool finite(const Evaluation& e, const Eigen::VectorXd& g) {
  return std::isfinite(e.energy) && std::isfinite(e.residual_ratio) && g.allFinite();
}

}  // namespace

void NewtonOptions::validate() const {
  auto require = [](bool ok, const char* name, double v, const char* valid) {
    detail::require_option(ok, "newton", name, v, valid);
  };
  require(tolerance > 0.0, "tolerance", tolerance, "must be > 0");
  require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
  require(max_step > 0.0, "max_step", max_step, "must be > 0");
  require(armijo > 0.0 && armijo < 0.5, "armijo", armijo, "must be in (0, 0.5)");
}

NewtonMinimizer::NewtonMinimizer(const NewtonOptions& options) : options_(options) {
  options_.validate();
}

MinimizerSummary NewtonMinimizer::minimize_to(Objective& objective, Eigen::VectorXd& x,
                                              double tolerance) const {
  assert(tolerance > 0.0);
  MinimizerSummary out;
  Eigen::VectorXd g(x.size()), g_trial(x.size());
  Evaluation e = objective.evaluate(x, g);
  ++out.evaluations;
  SparseCholesky cholesky(options_.reuse_symbolic);
  auto finish = [&](Termination t, std::string message) {
    out.termination = t;
    out.message = std::move(message);
    out.energy = e.energy;
    out.residual_ratio = e.residual_ratio;
    out.symbolic_analyses = cholesky.symbolic_analyses();
    return out;
  };
  if (!finite(e, g)) return finish(Termination::NonFinite, "non-finite energy or gradient at the start point");
  out.residual_history.push_back(e.residual_ratio);

  double largest_shift = 0.0;
  auto counts = [&] {
    return ", largest shift " + str(largest_shift) + ", " + str(cholesky.symbolic_analyses()) +
           " symbolic analyses";
  };
  Eigen::SparseMatrix<double> H;
  for (;;) {
    if (e.residual_ratio <= tolerance)
      return finish(Termination::Converged, "residual ratio " + str(e.residual_ratio) + counts());
    if (out.iterations >= options_.max_iterations)
      return finish(Termination::MaxIterations, "iteration limit " + str(options_.max_iterations) +
                                                    " reached, residual ratio " +
                                                    str(e.residual_ratio) + counts());
    if (!objective.hessian(x, H)) return finish(Termination::Failed, "no Hessian at the current point");
    H = with_isolated_diagonal(H);
    double shift = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    const bool factorised = cholesky.factorize(H, first_shift(H), shift);
    Eigen::VectorXd p = factorised ? Eigen::VectorXd(cholesky.solve(-g)) : Eigen::VectorXd();
    out.factorization_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!factorised)
      return finish(Termination::Failed, "the shifted Hessian did not factorise" + counts());
    largest_shift = std::max(largest_shift, shift);
    if (!p.allFinite()) return finish(Termination::Failed, "non-finite Newton step" + counts());
    const double longest = p.cwiseAbs().maxCoeff();
    if (longest > options_.max_step) p *= options_.max_step / longest;
    // Steepest descent, capped like the Newton step: the direction when the Newton step is
    // not a descent direction, and the second try when its line search fails (a point next to
    // the edge of the valid region, where the model's step leaves it at every length).
    Eigen::VectorXd steepest = -g;
    steepest *= std::min(1.0, options_.max_step / g.cwiseAbs().maxCoeff());
    if (!(g.dot(p) < 0.0)) p = steepest;

    bool accepted = false;
    for (int direction = 0; direction < 2 && !accepted; ++direction) {
      if (direction == 1) {
        if (p == steepest) break;
        p = steepest;
      }
      const double descent = g.dot(p);
      double alpha = 1.0;
      for (int k = 0; k <= kMaxHalvings; ++k, alpha *= 0.5) {
        const Eigen::VectorXd trial = x + alpha * p;
        const Evaluation et = objective.evaluate(trial, g_trial);
        ++out.evaluations;
        if (!finite(et, g_trial)) continue;  // left the valid region: backtrack
        const bool armijo = et.energy <= e.energy + options_.armijo * alpha * descent;
        const bool roundoff = et.energy - e.energy <= kEnergyRoundoff * std::abs(e.energy) &&
                              et.residual_ratio < e.residual_ratio;
        if (armijo || roundoff) {
          x = trial;
          g.swap(g_trial);
          e = et;
          out.residual_history.push_back(e.residual_ratio);
          accepted = true;
          break;
        }
      }
    }
    ++out.iterations;
    if (!accepted)
      return finish(Termination::Stalled, "line search failed after " + str(kMaxHalvings) +
                                              " halvings (Newton and steepest descent), residual ratio " + str(e.residual_ratio) +
                                              counts());
  }
}

}  // namespace ets
