#pragma once
// The quadratic-convergence check shared by the Newton tests.
#include <cstddef>
#include <vector>

namespace ets::test {

/// Ratios below this are roundoff: the forces of these beds carry ~1e-14..1e-13 relative
/// roundoff, so a squared prediction below it cannot be observed.
inline constexpr double kRatioRoundoff = 1e-12;

/// True when the last two steps of `h` that end above kRatioRoundoff square the residual up to
/// the constant C: h[m] ≤ C h[m−1]² and h[m−1] ≤ C h[m−2]², m the last index with h[m] ≥
/// kRatioRoundoff. A linear or merely superlinear rate fails this.
inline bool quadratic_tail(const std::vector<double>& h, double C) {
  std::size_t m = h.size();
  while (m > 0 && h[m - 1] < kRatioRoundoff) --m;
  if (m < 3) return false;
  const std::size_t last = m - 1;
  return h[last] <= C * h[last - 1] * h[last - 1] && h[last - 1] <= C * h[last - 2] * h[last - 2];
}

}  // namespace ets::test
