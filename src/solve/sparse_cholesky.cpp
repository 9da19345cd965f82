#include "ets/solve/sparse_cholesky.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/CholmodSupport>

namespace ets {

struct SparseCholesky::Impl {
  // Simplicial LLᵀ, chosen by measurement over the supernodal factorisation the issue names:
  // on 200 granules (600 variables, 21k entries, a new pattern at most Newton steps where
  // the punch meets the loose bed; Debian's reference BLAS), 8 increments of Newton spent 46 s
  // in supernodal factorisations, 26 s with CHOLMOD's automatic choice and 10 s simplicial
  // (docs/numerics.md). Beds of 10^4 granules and more are issue 4's to measure.
  Eigen::CholmodSimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
};

SparseCholesky::SparseCholesky(bool reuse_symbolic)
    : impl_(std::make_unique<Impl>()), reuse_symbolic_(reuse_symbolic) {
  impl_->llt.cholmod().print = 0;  // a failed try is expected (the shift loop); report, don't print
}
SparseCholesky::~SparseCholesky() = default;

bool SparseCholesky::factorize(const Eigen::SparseMatrix<double>& A, double first_shift,
                               double& shift) {
  Eigen::SparseMatrix<double> lower = A.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  const std::vector<int> outer(lower.outerIndexPtr(), lower.outerIndexPtr() + lower.outerSize() + 1);
  const std::vector<int> inner(lower.innerIndexPtr(), lower.innerIndexPtr() + lower.nonZeros());
  if (!reuse_symbolic_ || outer != outer_ || inner != inner_) {
    impl_->llt.analyzePattern(lower);
    outer_ = outer;
    inner_ = inner;
    ++analyses_;
  }
  shift = 0.0;
  for (int k = 0; k <= kMaxShifts; ++k) {
    impl_->llt.setShift(shift);
    impl_->llt.factorize(lower);
    if (impl_->llt.info() == Eigen::Success) {
      last_shift_ = shift;
      return true;
    }
    shift = shift > 0.0 ? 10.0 * shift : std::max(first_shift, 0.1 * last_shift_);
  }
  last_shift_ = 0.0;
  return false;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const { return impl_->llt.solve(b); }

Eigen::SparseMatrix<double> with_isolated_diagonal(const Eigen::SparseMatrix<double>& H) {
  Eigen::VectorXd row_norm = Eigen::VectorXd::Zero(H.rows());
  for (int k = 0; k < H.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, k); it; ++it)
      row_norm[it.row()] += std::abs(it.value());
  std::vector<Eigen::Triplet<double>> unit;
  for (Eigen::Index i = 0; i < H.rows(); ++i)
    if (row_norm[i] == 0.0) unit.emplace_back(i, i, 1.0);
  if (unit.empty()) return H;
  Eigen::SparseMatrix<double> D(H.rows(), H.cols());
  D.setFromTriplets(unit.begin(), unit.end());
  return H + D;
}

double first_shift(const Eigen::SparseMatrix<double>& H) {
  const double s = H.diagonal().cwiseAbs().sum();
  return kFirstShift * (H.rows() > 0 && s > 0.0 ? s / static_cast<double>(H.rows()) : 1.0);
}

}  // namespace ets
