#include "ets/solve/sparse_cholesky.h"

#include <cmath>

#include <Eigen/CholmodSupport>

namespace ets {

struct SparseCholesky::Impl {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {
  impl_->llt.cholmod().print = 0;  // a failed try is expected (the shift loop); report, don't print
}
SparseCholesky::~SparseCholesky() = default;

bool SparseCholesky::factorize(const Eigen::SparseMatrix<double>& A, double first_shift,
                               double& shift) {
  Eigen::SparseMatrix<double> lower = A.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  const std::vector<int> outer(lower.outerIndexPtr(), lower.outerIndexPtr() + lower.outerSize() + 1);
  const std::vector<int> inner(lower.innerIndexPtr(), lower.innerIndexPtr() + lower.nonZeros());
  if (outer != outer_ || inner != inner_) {
    impl_->llt.analyzePattern(lower);
    outer_ = outer;
    inner_ = inner;
    ++analyses_;
  }
  shift = 0.0;
  for (int k = 0; k <= kMaxShifts; ++k) {
    impl_->llt.setShift(shift);
    impl_->llt.factorize(lower);
    if (impl_->llt.info() == Eigen::Success) return true;
    shift = first_shift * std::pow(10.0, k);
  }
  return false;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const { return impl_->llt.solve(b); }

}  // namespace ets
