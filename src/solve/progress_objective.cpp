#include "ets/solve/progress_objective.h"

#include <cassert>
#include <iomanip>
#include <utility>

namespace ets {

ProgressObjective::ProgressObjective(Objective& inner, std::ostream& out, std::string label,
                                     double interval)
    : inner_(inner), out_(out), label_(std::move(label)), interval_(interval),
      start_(Clock::now()), last_(start_) {
  assert(interval >= 0.0);
}

Evaluation ProgressObjective::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) {
  const Evaluation e = inner_.evaluate(x, gradient);
  ++evaluations_;
  const Clock::time_point now = Clock::now();
  if (std::chrono::duration<double>(now - last_).count() >= interval_) {
    last_ = now;
    ++lines_;
    out_ << label_ << ": " << evaluations_ << " evaluations, residual ratio " << std::setprecision(2)
         << std::scientific << e.residual_ratio << ", " << std::fixed
         << std::setprecision(0) << std::chrono::duration<double>(now - start_).count() << " s"
         << std::defaultfloat << std::setprecision(6) << std::endl;
  }
  return e;
}

}  // namespace ets
