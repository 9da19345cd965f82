#pragma once
// The check shared by the tests of Objective wrappers (ProgressObjective, DeadlineObjective):
// an evaluation through the wrapper is its inner objective's, bit for bit.
#include <catch2/catch.hpp>

#include <Eigen/Core>

#include "ets/solve/minimizer.h"

namespace ets::test {

/// Evaluates `plain` and `wrapped` (which wraps an objective equal to `plain`) at x, checks that
/// size, energy, residual ratio and gradient agree exactly, and returns the gradient.
inline Eigen::VectorXd check_forwarded(Objective& plain, Objective& wrapped, const Eigen::VectorXd& x) {
  CHECK(wrapped.size() == plain.size());
  Eigen::VectorXd g_plain, g_wrapped;
  const Evaluation a = plain.evaluate(x, g_plain);
  const Evaluation b = wrapped.evaluate(x, g_wrapped);
  CHECK(a.energy == b.energy);
  CHECK(a.residual_ratio == b.residual_ratio);
  CHECK(g_plain == g_wrapped);
  return g_plain;
}

}  // namespace ets::test
