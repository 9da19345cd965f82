#pragma once
// The one place that maps a Method to its algorithm.
#include <memory>

#include "ets/io/case_spec.h"
#include "ets/solve/minimizer.h"

namespace ets {

/// A minimiser of `method` stopping at residual ratio `tolerance`, with an iteration budget of
/// `max_iterations` (FIRE steps, or L-BFGS evaluations).
std::unique_ptr<Minimizer> make_minimizer(Method method, double tolerance, int max_iterations);

}  // namespace ets
