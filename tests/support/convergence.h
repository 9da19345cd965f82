#pragma once
// The quadratic-convergence check shared by the Newton tests.
#include <cstddef>
#include <vector>

namespace ets::test {

/// Below this residual ratio Newton's rate is not quadratic any more: the Hessian blocks of
/// impinged balls are central differences with step 1e-6 R, accurate to ~1e-10 relative
/// (truncation and roundoff alike, numerics.md), so the steps carry an error of that order
/// times the residual and the tail turns linear (measured on the demo bed: 6.7e-10 → 3.3e-11
/// in one run, 6.7e-10 → 1.2e-13 in another whose contacts sat differently).
inline constexpr double kQuadraticFloor = 1e-10;

/// True when the last two steps of `h` that end at or above kQuadraticFloor square the residual
/// up to the constant C: h[m] ≤ C h[m−1]² and h[m−1] ≤ C h[m−2]², m the last index with h[m] ≥
/// kQuadraticFloor. A linear or merely superlinear rate fails this.
inline bool quadratic_tail(const std::vector<double>& h, double C) {
  std::size_t m = h.size();
  while (m > 0 && h[m - 1] < kQuadraticFloor) --m;
  if (m < 3) return false;
  const std::size_t last = m - 1;
  return h[last] <= C * h[last - 1] * h[last - 1] && h[last - 1] <= C * h[last - 2] * h[last - 2];
}

}  // namespace ets::test
