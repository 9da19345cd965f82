#pragma once
// Derivative-free minimisation of a scalar function in a box: NLopt's LN_BOBYQA (Powell's
// quadratic models). For fits whose every evaluation is a simulation: it needs no gradient
// and spends few evaluations (2n + 1 to build its first model).
#include <functional>
#include <string>
#include <vector>

namespace ets {

struct BoundedSearchOptions {
  /// Stop when a step changes every coordinate by less than this (in the coordinates' own
  /// units: scale them so that a unit means the same in each). Default 1e-3; valid: > 0.
  double xtol = 1e-3;
  /// The first steps of the search (BOBYQA's initial trust radius), clipped to half the box.
  /// Default 0.2; valid: > xtol.
  double initial_step = 0.2;
  /// Budget of function evaluations. Default 40; valid: >= 2n + 2 for n coordinates.
  int max_evaluations = 40;
  /// Throws InputError (file "fit") naming the bad field and its valid range.
  void validate(int n) const;
};

struct BoundedSearchSummary {
  std::vector<double> x;       ///< the best point found
  double value = 0.0;          ///< f(x)
  int evaluations = 0;
  std::string termination;     ///< "converged" (xtol), "max_evaluations", "roundoff" or "failure: …"
};

/// Minimises f over lo <= x <= hi from x0 (clamped into the box). f may return +inf (an
/// invalid point); exceptions thrown by f are rethrown.
BoundedSearchSummary minimize_bounded(const std::function<double(const std::vector<double>&)>& f,
                                      std::vector<double> x0, const std::vector<double>& lo,
                                      const std::vector<double>& hi, const BoundedSearchOptions& options);

}  // namespace ets
