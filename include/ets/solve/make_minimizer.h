#pragma once
// The one place that maps a Method to its algorithm.
#include <memory>

#include "ets/io/case_spec.h"
#include "ets/solve/minimizer.h"

namespace ets {

/// Newton steps are capped at this many whatever `max_iterations` says: a Newton pass that has
/// not converged in 200 steps will not.
inline constexpr int kMaxNewtonSteps = 200;

/// A minimiser of `method` stopping at residual ratio `tolerance`, with an iteration budget of
/// `max_iterations` (FIRE steps, L-BFGS evaluations, or Newton steps up to kMaxNewtonSteps).
/// `Auto` is Newton, then L-BFGS from where Newton stopped (fallback.h).
std::unique_ptr<Minimizer> make_minimizer(Method method, double tolerance, int max_iterations);

}  // namespace ets
