#include "ets/solve/newton_krylov.h"

#include <algorithm>
#include <cassert>
#include <utility>

#include "ets/solve/gmres.h"

namespace ets {
namespace {

// Halvings of a step before the line search gives up: 2^-12 of a step that was at most
// max_step is below the differences' reach.
constexpr int kMaxHalvings = 12;
// Sufficient decrease of ‖G‖ (Armijo on the merit ‖G‖, Dennis & Schnabel §6.3).
constexpr double kArmijo = 1e-4;

}  // namespace

NewtonKrylovResult newton_krylov(const NewtonKrylovProblem& problem, Eigen::VectorXd& z,
                                 const NewtonKrylovOptions& o) {
  assert(o.max_steps >= 1 && o.krylov_vectors >= 1 && o.krylov_tolerance > 0.0 &&
         o.krylov_tolerance < 1.0 && o.max_step > 0.0 && o.difference_step > 0.0);
  NewtonKrylovResult out;
  Eigen::VectorXd G;
  ++out.evaluations;
  if (!problem.residual(z, G)) {
    out.message = "no valid point at the start";
    return out;
  }
  out.norms.push_back(G.norm());
  if (problem.check(z, G)) {
    out.converged = true;
    return out;
  }
  GmresOptions krylov;
  krylov.max_iterations = o.krylov_vectors;
  krylov.tolerance = o.krylov_tolerance;
  for (;;) {
    if (out.steps >= o.max_steps) {
      out.message = std::to_string(o.max_steps) + " Newton steps";
      return out;
    }
    if (problem.stop && problem.stop()) {
      out.message = "stopped by the caller before step " + std::to_string(out.steps + 1);
      return out;
    }
    const bool kept = o.reuse_preconditioner && out.preparations > 0;
    auto prepare = [&] {
      ++out.preparations;
      if (problem.prepare(z)) return true;
      out.message = "no preconditioner";
      return false;
    };
    if (!kept && !prepare()) return out;
    // J·v = −(G(z + εv) − G(z))/ε, ε scaled so that the largest change is difference_step.
    auto apply = [&](const Eigen::VectorXd& v, Eigen::VectorXd& Jv) {
      const double vmax = v.lpNorm<Eigen::Infinity>();
      if (!(vmax > 0.0)) {
        Jv = Eigen::VectorXd::Zero(v.size());
        return true;
      }
      const double eps = o.difference_step / vmax;
      Eigen::VectorXd Gp;
      ++out.evaluations;
      if (!problem.residual(z + eps * v, Gp)) return false;
      Jv = -(Gp - G) / eps;
      return true;
    };
    GmresResult g = gmres(apply, problem.precondition, G, krylov);
    // A kept preconditioner that no longer takes GMRES to its tolerance is rebuilt here, and
    // the step solved again, so that the step is as exact as with a fresh one.
    if (kept && g.ok && g.relative_residual > o.krylov_tolerance) {
      if (!prepare()) return out;
      g = gmres(apply, problem.precondition, G, krylov);
    }
    Eigen::VectorXd p = g.y;
    const double pmax = p.lpNorm<Eigen::Infinity>();
    if (!(pmax > 0.0)) {
      out.message = "GMRES gave no step";
      return out;
    }
    // The share of the Newton step taken at α = 1: a capped step predicts only that share of
    // the decrease, and the sufficient-decrease test must ask for no more.
    const double share = std::min(1.0, o.max_step / pmax);
    p *= share;
    const double norm = G.norm();
    bool accepted = false;
    double a = 1.0;
    for (int h = 0; h <= kMaxHalvings && !accepted; ++h, a *= 0.5) {
      const Eigen::VectorXd zt = z + a * p;
      Eigen::VectorXd Gt;
      ++out.evaluations;
      if (problem.residual(zt, Gt) && Gt.norm() <= (1.0 - kArmijo * share * a) * norm) {
        z = zt;
        G = std::move(Gt);
        accepted = true;
      }
    }
    if (!accepted) {
      out.message = "no step lowered |G| (GMRES residual " + std::to_string(g.relative_residual) +
                    " in " + std::to_string(g.iterations) + " vectors, step " +
                    std::to_string(pmax) + ")";
      return out;
    }
    ++out.steps;
    out.norms.push_back(G.norm());
    if (problem.on_step) problem.on_step(out.steps, g.iterations, g.relative_residual);
    if (problem.check(z, G)) {
      out.converged = true;
      return out;
    }
  }
}

}  // namespace ets
