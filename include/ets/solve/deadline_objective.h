#pragma once
// A wall-time bound inside a minimisation. No minimiser has a clock of its own, and at 10^4–10^5
// granules one stagger pass or one settle can run for many minutes, so a bound that is checked
// only between passes overshoots by a whole pass. This wrapper checks the clock before each
// evaluation and Hessian and throws TimeUp once the deadline has passed; every minimiser lets
// the exception through (lbfgs.cpp carries it across NLopt), and the caller that set the
// deadline catches it. Otherwise every call is forwarded unchanged.
#include <chrono>

#include "ets/solve/minimizer.h"

namespace ets {

/// Thrown by DeadlineObjective once its deadline has passed.
struct TimeUp {};

class DeadlineObjective : public Objective {
 public:
  using Clock = std::chrono::steady_clock;
  /// `inner` must outlive this object.
  DeadlineObjective(Objective& inner, Clock::time_point deadline)
      : inner_(inner), deadline_(deadline) {}

  Eigen::Index size() const override { return inner_.size(); }
  Evaluation evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    check();
    return inner_.evaluate(x, gradient);
  }
  bool hessian(const Eigen::VectorXd& x, Eigen::SparseMatrix<double>& H) override {
    check();
    return inner_.hessian(x, H);
  }

 private:
  void check() const {
    if (Clock::now() > deadline_) throw TimeUp{};
  }
  Objective& inner_;
  Clock::time_point deadline_;
};

/// The deadline `seconds` (> 0) after `start`, or none (the far future) for seconds <= 0.
inline DeadlineObjective::Clock::time_point deadline_after(DeadlineObjective::Clock::time_point start,
                                                           double seconds) {
  using Clock = DeadlineObjective::Clock;
  if (!(seconds > 0.0)) return Clock::time_point::max();
  return start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace ets
