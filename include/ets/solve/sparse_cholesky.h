#pragma once
// Adapter to CHOLMOD (Cholesky through Eigen's CholmodSupport: simplicial for small systems,
// supernodal for large ones, by the measurement in the .cpp); the only file that sees
// cholmod.h. Factorises A + τI for a symmetric A, with the first shift τ of a growing
// sequence that makes the factorisation succeed, and keeps the symbolic analysis while the
// sparsity pattern of A does not change.
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace ets {

class SparseCholesky {
 public:
  /// `reuse_symbolic` false: a symbolic analysis for every factorize() call.
  explicit SparseCholesky(bool reuse_symbolic = true);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Factorises A, or else A + τI with τ = τ_s·10^k, k = 0, 1, ... (up to kMaxShifts tries):
  /// τ_s = `first_shift` (> 0, the caller's scale of A), or a tenth of the last call's shift
  /// when that was larger, so that a run of indefinite matrices (Newton steps in a buckling
  /// bed) costs about three tries each instead of climbing from `first_shift` every time.
  /// Returns false when even the largest shift fails; `shift` holds the τ used.
  bool factorize(const Eigen::SparseMatrix<double>& A, double first_shift, double& shift);
  /// Solves (A + τI) y = b with the last successful factorisation.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  int symbolic_analyses() const { return analyses_; }  ///< patterns analysed so far
  static constexpr int kMaxShifts = 16;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<int> outer_, inner_;  // the pattern of the last analysis
  int analyses_ = 0;
  bool reuse_symbolic_;
  double last_shift_ = 0.0;
};

/// H with a unit diagonal on the variables that have no entry at all (a particle without
/// contacts), so that they never make a factorisation singular: their step is −g = 0.
Eigen::SparseMatrix<double> with_isolated_diagonal(const Eigen::SparseMatrix<double>& H);

/// The `first_shift` for factorize(): kFirstShift times the mean |H_ii| (times 1 for an empty
/// or zero diagonal), a shift far below any stiffness of H.
double first_shift(const Eigen::SparseMatrix<double>& H);
inline constexpr double kFirstShift = 1e-8;

}  // namespace ets
