#pragma once
// Inexact Newton–Krylov for a nonlinear system G(z) = 0 that is only evaluated (Knoll & Keyes
// 2004): each step solves J p = G, J = −∂G/∂z, by GMRES (gmres.h) with J·v applied by a forward
// difference of G and a caller's preconditioner M ≈ J on the right; the step is capped and then
// globalised by a backtracking line search on ‖G‖ (Armijo, Dennis & Schnabel §6.3).
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ets {

struct NewtonKrylovOptions {
  int max_steps = 8;               ///< accepted Newton steps at most, >= 1
  int krylov_vectors = 20;         ///< GMRES vectors per step (evaluations of G), >= 1
  double krylov_tolerance = 1e-3;  ///< GMRES's relative residual, in (0, 1)
  /// Largest change of a component of z in one step: how far the linear model is trusted. > 0.
  double max_step = 0.05;
  /// Forward-difference step of J·v: the largest change of a component of z. > 0.
  double difference_step = 1e-7;
  /// Keep the preconditioner of an earlier step: `prepare` runs at the first step, and again
  /// only at a step whose GMRES does not reach krylov_tolerance with the kept one (that
  /// step's GMRES then runs again with the new one). false: `prepare` at every step.
  bool reuse_preconditioner = false;
};

/// The system. `residual` evaluates G (false where it cannot: the point is rejected).
/// `check` is called at the start and after each accepted step, right after the evaluation of
/// that point (so a system may keep what it computed there): true ends the solve as converged.
/// Then `prepare` builds the preconditioner at that point (false: the solve stops), again
/// before any other evaluation, and `precondition` applies M⁻¹ during the step. With
/// NewtonKrylovOptions::reuse_preconditioner, `prepare` is skipped while the kept M serves, and
/// may run after the evaluations of a GMRES that it did not serve (still at the accepted z).
struct NewtonKrylovProblem {
  std::function<bool(const Eigen::VectorXd& z, Eigen::VectorXd& G)> residual;
  std::function<bool(const Eigen::VectorXd& z)> prepare;
  std::function<Eigen::VectorXd(const Eigen::VectorXd& v)> precondition;
  std::function<bool(const Eigen::VectorXd& z, const Eigen::VectorXd& G)> check;
  /// Optional: called after each accepted step (step number, GMRES vectors, its residual).
  std::function<void(int step, int vectors, double krylov_residual)> on_step;
  /// Optional: asked before each step (before its `prepare`); true ends the solve there, not
  /// converged, at the last accepted point (a caller's time bound: a step once begun runs on).
  std::function<bool()> stop;
};

struct NewtonKrylovResult {
  bool converged = false;
  std::string message;          ///< why not converged
  int steps = 0;                ///< accepted steps
  int evaluations = 0;          ///< evaluations of G (line search and J·v)
  int preparations = 0;         ///< calls of `prepare` (preconditioners built)
  std::vector<double> norms;    ///< ‖G‖ at the start and after every accepted step
};

/// From z (updated in place to the last accepted point), until `check` says converged, no step
/// lowers ‖G‖, or max_steps.
NewtonKrylovResult newton_krylov(const NewtonKrylovProblem& problem, Eigen::VectorXd& z,
                                 const NewtonKrylovOptions& options);

}  // namespace ets
