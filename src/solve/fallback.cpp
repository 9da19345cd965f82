#include "ets/solve/fallback.h"

#include <cassert>
#include <cmath>

namespace ets {

FallbackMinimizer::FallbackMinimizer(std::vector<std::unique_ptr<Minimizer>> stages,
                                     std::vector<std::string> names)
    : stages_(std::move(stages)), names_(std::move(names)) {
  assert(!stages_.empty() && stages_.size() == names_.size());
}

MinimizerSummary FallbackMinimizer::minimize_to(Objective& objective, Eigen::VectorXd& x,
                                                double tolerance) const {
  MinimizerSummary total;
  std::string message;
  for (std::size_t k = 0; k < stages_.size(); ++k) {
    const Eigen::VectorXd start = x;
    const MinimizerSummary s = stages_[k]->minimize_to(objective, x, tolerance);
    if (!x.allFinite()) x = start;
    message += (k ? "; " : "") + names_[k] + ": " + to_string(s.termination) + " (" + s.message + ")";
    const int iterations = total.iterations + s.iterations, evaluations = total.evaluations + s.evaluations;
    const int fallbacks = static_cast<int>(k);
    const double factorization = total.factorization_seconds + s.factorization_seconds;
    const int analyses = total.symbolic_analyses + s.symbolic_analyses;
    total = s;
    total.iterations = iterations;
    total.evaluations = evaluations;
    total.fallbacks = fallbacks;
    total.factorization_seconds = factorization;
    total.symbolic_analyses = analyses;
    if (s.converged()) break;
  }
  total.message = message;
  return total;
}

}  // namespace ets
