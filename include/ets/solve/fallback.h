#pragma once
// A chain of minimisers: each runs from the point the previous one returned, until one
// converges. `method = "auto"` is Newton, then L-BFGS (then the FIRE polish of a pass).
#include <memory>
#include <string>
#include <vector>

#include "ets/solve/minimizer.h"

namespace ets {

class FallbackMinimizer : public Minimizer {
 public:
  /// `names[k]` names `stages[k]` in the summary message; at least one stage.
  FallbackMinimizer(std::vector<std::unique_ptr<Minimizer>> stages, std::vector<std::string> names);
  /// The summary of the last stage run, with the counts of all stages, `fallbacks` = stages
  /// run after the first, and a message that names each stage and how it ended.
  MinimizerSummary minimize_to(Objective& objective, Eigen::VectorXd& x,
                               double tolerance) const override;
  /// The first stage's (make_minimizer gives every stage the same).
  double tolerance() const override { return stages_.front()->tolerance(); }

 private:
  std::vector<std::unique_ptr<Minimizer>> stages_;
  std::vector<std::string> names_;
};

}  // namespace ets
