// symmetric_part against Eigen's serial path, setFromTriplets of the concatenated parts then
// ½(A + Aᵀ): the same pattern and the same bits (==, and the sign of every zero), on one and
// two threads. The parts repeat entries (summed in part order: a different order changes the
// last bits of most sums of three or more) and hold entries that cancel to an exact zero
// (kept in the pattern, as Eigen keeps them) and negative zeros (-0 + 0 is +0).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "ets/parallel.h"
#include "ets/solve/symmetric_assembly.h"

using namespace ets;

namespace {

Eigen::SparseMatrix<double> eigen_reference(const std::vector<Triplets>& parts, int size) {
  Triplets all;
  for (const Triplets& p : parts) all.insert(all.end(), p.begin(), p.end());
  Eigen::SparseMatrix<double> A(size, size);
  A.setFromTriplets(all.begin(), all.end());
  return 0.5 * (A + Eigen::SparseMatrix<double>(A.transpose()));
}

// Parts of a few entries each, clustered near the diagonal as a contact network's blocks are,
// with values spanning decades so that the order of a sum shows in its last bits.
std::vector<Triplets> random_parts(int count, int size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> entries(0, 40), offset(-12, 12), row(0, size - 1);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0), decade(-6.0, 6.0);
  std::vector<Triplets> parts(count);
  for (Triplets& p : parts) {
    const int m = entries(rng);
    for (int k = 0; k < m; ++k) {
      const int r = row(rng), c = std::clamp(r + offset(rng), 0, size - 1);
      p.emplace_back(r, c, mantissa(rng) * std::pow(10.0, decade(rng)));
    }
  }
  // An entry that cancels exactly, a lone negative zero, and one on each side of the diagonal
  // that only one side holds.
  parts[3].emplace_back(5, 7, 0.375);
  parts[9].emplace_back(5, 7, -0.375);
  parts[11].emplace_back(size - 1, 0, -0.0);
  parts[12].emplace_back(0, size - 2, 2.5);
  return parts;
}

void require_same(const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b) {
  REQUIRE(a.isCompressed());
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  REQUIRE(a.nonZeros() == b.nonZeros());
  int differ = 0;
  for (Eigen::Index c = 0; c <= a.outerSize(); ++c)
    differ += a.outerIndexPtr()[c] != b.outerIndexPtr()[c];
  for (Eigen::Index k = 0; k < a.nonZeros(); ++k) {
    const double u = a.valuePtr()[k], v = b.valuePtr()[k];
    differ += a.innerIndexPtr()[k] != b.innerIndexPtr()[k] || !(u == v) ||
              std::signbit(u) != std::signbit(v);
  }
  CHECK(differ == 0);
}

// Restores the thread count of the other tests.
struct ThreadCount {
  int saved = thread_count();
  ~ThreadCount() { set_thread_count(saved); }
};

void check_threads(const std::vector<Triplets>& parts, int size) {
  const ThreadCount restore;
  const Eigen::SparseMatrix<double> expected = eigen_reference(parts, size);
  for (const int threads : {1, 2}) {
    INFO("size " << size << ", " << parts.size() << " parts, threads " << threads);
    set_thread_count(threads);
    require_same(symmetric_part(parts, size), expected);
  }
}

}  // namespace

TEST_CASE("symmetric_part has the pattern and bits of Eigen's setFromTriplets and ½(A + Aᵀ)",
          "[assembly][parallel]") {
  // 400 parts: above kMinParallelParticles, so two threads take the parallel path.
  for (const int size : {14, 90, 600}) check_threads(random_parts(400, size, 7u + size), size);
  // Every entry on one element: one long sum, in part order.
  std::vector<Triplets> one = random_parts(400, 14, 5u);
  for (Triplets& p : one)
    for (Eigen::Triplet<double>& e : p) e = Eigen::Triplet<double>(3, 3, e.value());
  check_threads(one, 14);
}

TEST_CASE("symmetric_part of no triplets, and of fewer parts than the parallel threshold",
          "[assembly]") {
  check_threads(std::vector<Triplets>(5), 30);
  check_threads(random_parts(20, 30, 3u), 30);
}
