#pragma once
// The symmetric part of a sparse matrix given as per-particle triplet lists, assembled in
// parallel with the bits of Eigen's serial setFromTriplets and ½(A + Aᵀ).
#include <Eigen/Sparse>
#include <vector>

namespace ets {

using Triplets = std::vector<Eigen::Triplet<double>>;

/// ½(A + Aᵀ) for the size × size matrix A that sums the triplets of `parts`, taken part by
/// part in order. Each entry of A sums its duplicates in that order (as Eigen's setFromTriplets
/// does); an entry of ½(A + Aᵀ) is ½(A_rc + A_cr), with 0 for a side A does not hold (as
/// Eigen's sparse sum does), so the result has Eigen's pattern and bits. Every phase runs over
/// rows, columns or contiguous blocks of parts in parallel, and the result does not depend on
/// the thread count. Triplet indices must lie in [0, size).
Eigen::SparseMatrix<double> symmetric_part(const std::vector<Triplets>& parts, int size);

}  // namespace ets
