#pragma once
// Shared helpers of the tests: relative comparison and small random beds.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace ets::test {

inline double rel_diff(double a, double b) {
  const double scale = std::max(std::abs(a), std::abs(b));
  return scale > 0.0 ? std::abs(a - b) / scale : 0.0;
}

/// A uniform number in [lo, hi) from a seeded engine (portable across standard libraries).
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

inline Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  for (;;) {
    Eigen::Vector3d v(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    const double n = v.norm();
    if (n > 0.1 && n <= 1.0) return v / n;
  }
}

}  // namespace ets::test
