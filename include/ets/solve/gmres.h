#pragma once
// GMRES (Saad & Schultz 1986) with right preconditioning, matrix-free: solves A y = b for an
// operator A that is only applied, with M⁻¹ ≈ A⁻¹ applied on the right (A M⁻¹ z = b, y = M⁻¹ z),
// so that the residual it minimises is the true one, ‖b − A y‖. No restarts: the Krylov basis
// is kept whole (ETS uses at most a few tens of vectors), and the small least-squares problem
// of the Hessenberg matrix is solved by Givens rotations as the basis grows.
#include <functional>

#include <Eigen/Core>

namespace ets {

struct GmresOptions {
  /// Krylov vectors at most (one application of A each). Default 20; valid: >= 1.
  int max_iterations = 20;
  /// Stop when ‖b − A y‖ <= tolerance·‖b‖. Default 1e-3; valid: (0, 1).
  double tolerance = 1e-3;
};

struct GmresResult {
  Eigen::VectorXd y;               ///< the approximate solution (0 when b = 0)
  int iterations = 0;              ///< applications of A
  double relative_residual = 1.0;  ///< ‖b − A y‖/‖b‖, as the recurrence gives it
  bool ok = false;                 ///< false: A could not be applied (y is the last good one)
};

/// `apply` computes A v into its second argument and returns false when it cannot (the
/// caller's operator failed); `precondition` returns M⁻¹ v.
GmresResult gmres(const std::function<bool(const Eigen::VectorXd&, Eigen::VectorXd&)>& apply,
                  const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& precondition,
                  const Eigen::VectorXd& b, const GmresOptions& options = {});

}  // namespace ets
