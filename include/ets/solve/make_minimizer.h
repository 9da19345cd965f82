#pragma once
// The one place that maps a Method to its algorithm.
#include <memory>

#include "ets/io/case_spec.h"
#include "ets/solve/minimizer.h"

namespace ets {

/// Newton steps are capped at this many whatever `max_iterations` says. On a loaded bed a pass
/// converges in 5–20 steps; where the punch first meets a loose bed, contacts form and break
/// at every step and Newton needs a few hundred (measured: up to ~600 on 200 granules).
inline constexpr int kMaxNewtonSteps = 2000;
/// The Newton stage of `auto` stops sooner and hands over to L-BFGS, which crosses such
/// rearrangements with cheaper steps.
inline constexpr int kMaxAutoNewtonSteps = 200;

/// A minimiser of `method` stopping at residual ratio `tolerance`, with an iteration budget of
/// `max_iterations` (FIRE steps, L-BFGS evaluations, or Newton steps up to kMaxNewtonSteps).
/// `Auto` is Newton, then L-BFGS from where Newton stopped (fallback.h). `reuse_symbolic`:
/// NewtonOptions::reuse_symbolic.
std::unique_ptr<Minimizer> make_minimizer(Method method, double tolerance, int max_iterations,
                                          bool reuse_symbolic = true);

}  // namespace ets
