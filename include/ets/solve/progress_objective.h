#pragma once
// A progress line for long minimisations, between the lines of their caller: the settle of a
// fill (minutes at 10^4 granules) and a long stagger pass (the first contact of a large bed).
// Forwards every call unchanged to the Objective it wraps.
#include <chrono>
#include <ostream>
#include <string>

#include "ets/solve/minimizer.h"

namespace ets {

class ProgressObjective : public Objective {
 public:
  /// Writes "<label>: N evaluations, residual ratio r, t s" (r of that evaluation) to `out`
  /// after an evaluation once `interval` seconds (>= 0) have passed since the start or the last
  /// line. `inner` and `out` must outlive this object.
  ProgressObjective(Objective& inner, std::ostream& out, std::string label, double interval);

  Eigen::Index size() const override { return inner_.size(); }
  Evaluation evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override;
  bool hessian(const Eigen::VectorXd& x, Eigen::SparseMatrix<double>& H) override {
    return inner_.hessian(x, H);
  }

  int lines() const { return lines_; }

 private:
  using Clock = std::chrono::steady_clock;
  Objective& inner_;
  std::ostream& out_;
  std::string label_;
  double interval_;
  Clock::time_point start_, last_;
  int evaluations_ = 0, lines_ = 0;
};

/// minimizer.minimize_to(objective, x, tolerance), through a ProgressObjective on `progress`
/// when that is not null (the label built only then).
template <class Label>
MinimizerSummary minimize_showing_progress(const Minimizer& minimizer, Objective& objective,
                                           Eigen::VectorXd& x, double tolerance,
                                           std::ostream* progress, Label label, double interval) {
  if (!progress) return minimizer.minimize_to(objective, x, tolerance);
  ProgressObjective shown(objective, *progress, label(), interval);
  return minimizer.minimize_to(shown, x, tolerance);
}

}  // namespace ets
