#include "ets/solve/sparse_cholesky.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/CholmodSupport>

namespace ets {

namespace {

// Simplicial LLᵀ below this many variables, supernodal from it, by measurement (OpenBLAS's
// single-threaded BLAS, one thread; docs/numerics.md): 200 granules (600 variables, a new
// pattern at most Newton steps) spent 17.5 s in simplicial factorisations and 26.2 s in
// supernodal ones over 8 increments of Newton; consistent Newton on loaded die beds spent
// 0.55–0.68 against 0.43–0.45 s at 1200 variables, 0.84–0.87 against 0.43–0.46 s at 1800 and
// 3.8–5.0 against 1.0–1.2 s at 3000. (With Debian's reference BLAS the crossing was near 4500.)
constexpr Eigen::Index kSupernodalVariables = 1200;

}  // namespace

struct SparseCholesky::Impl {
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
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
    impl_->llt.setMode(A.rows() >= kSupernodalVariables ? Eigen::CholmodSupernodalLLt
                                                        : Eigen::CholmodSimplicialLLt);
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
