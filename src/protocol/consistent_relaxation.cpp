#include "ets/protocol/consistent_relaxation.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <limits>

#include "ets/protocol/consistent_forces.h"
#include "ets/solve/fire.h"
#include "ets/solve/progress_objective.h"

namespace ets {
namespace {

// FIRE's settings for F in units of H̄·R̄0² per unit of z = x/R̄0, where a contact's stiffness is
// ~π P̄ R/H̄ ≈ 3 and a granule's ~40: the Euler–Cromer step is stable below 2/√40 ≈ 0.3.
constexpr double kDtMax = 0.3;
constexpr double kDtInitial = 0.03;
// A step moves no coordinate by more than this (R̄0): the length over which the linear model of
// F holds next to a filling granule (numerics.md, "Where the stagger and Newton stop").
constexpr double kMaxStep = 5e-3;

using Clock = std::chrono::steady_clock;

// Thrown by the objective once the relaxation's time is up; FIRE lets it through.
struct TimeUp {};

// F as an Objective for FIRE, which uses forces only: the gradient is −F, the energy a
// constant 0 (F has no potential; FIRE reads the energy only to test it is finite). The state
// of the last valid evaluation is kept: FIRE returns that point on every termination.
class ConsistentObjective : public Objective {
 public:
  ConsistentObjective(const Bed& bed, const Container& c, const Material& m,
                      const std::vector<double>& Vpl, const ParticleState& start,
                      double length, double floor, double max_seconds,
                      ConsistentRelaxationSummary& summary)
      : bed_(bed), container_(c), material_(m), Vpl_(Vpl), length_(length),
        scale_(m.hardness * length * length), floor_(floor), max_seconds_(max_seconds),
        state_(start), summary_(summary) {}

  Eigen::Index size() const override { return 3 * static_cast<Eigen::Index>(bed_.x.size()); }

  Evaluation evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& gradient) override {
    if (max_seconds_ > 0.0 &&
        std::chrono::duration<double>(Clock::now() - start_).count() > max_seconds_)
      throw TimeUp{};
    ParticleState trial = state_;
    const ConsistentForces c =
        consistent_forces(bed_, positions(z), container_, material_, Vpl_, floor_, trial);
    summary_.state_updates += c.updated;
    summary_.seconds_tessellation += c.seconds_tessellation;
    summary_.seconds_geometry += c.seconds_geometry;
    gradient.setZero(size());
    Evaluation e;
    if (!c.valid) {
      e.energy = e.residual_ratio = std::numeric_limits<double>::infinity();
      return e;
    }
    for (std::size_t i = 0; i < bed_.x.size(); ++i)
      gradient.segment<3>(3 * i) = -c.potential.force[i] / scale_;
    e.residual_ratio = c.potential.residual_ratio;
    if (summary_.state_updates == 1) summary_.start_residual_ratio = e.residual_ratio;
    state_ = std::move(trial);
    return e;
  }

  Eigen::VectorXd scaled(const std::vector<Vec3>& x) const {
    Eigen::VectorXd z(size());
    for (std::size_t i = 0; i < x.size(); ++i) z.segment<3>(3 * i) = x[i] / length_;
    return z;
  }
  std::vector<Vec3> positions(const Eigen::VectorXd& z) const {
    std::vector<Vec3> x(bed_.x.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = length_ * z.segment<3>(3 * i);
    return x;
  }
  const ParticleState& state() const { return state_; }

 private:
  const Bed& bed_;
  const Container& container_;
  const Material& material_;
  const std::vector<double>& Vpl_;
  double length_, scale_, floor_, max_seconds_;
  Clock::time_point start_ = Clock::now();
  ParticleState state_;
  ConsistentRelaxationSummary& summary_;
};

}  // namespace

ConsistentRelaxationSummary relax_consistent(Bed& bed, const Container& container,
                                             const Material& material,
                                             const std::vector<double>& Vpl_committed,
                                             ParticleState& state, double length,
                                             double force_floor,
                                             const ConsistentRelaxationOptions& o) {
  assert(o.target > 0.0 && o.max_steps >= 1 && length > 0.0);
  ConsistentRelaxationSummary summary;
  summary.start_residual_ratio = std::numeric_limits<double>::infinity();
  ConsistentObjective objective(bed, container, material, Vpl_committed, state, length,
                                force_floor, o.max_seconds, summary);
  FireOptions fire;
  fire.tolerance = o.target;
  fire.max_iterations = o.max_steps;
  fire.dt_initial = kDtInitial;
  fire.dt_max = kDtMax;
  fire.max_step = kMaxStep;
  const FireMinimizer minimizer(fire);
  Eigen::VectorXd z = objective.scaled(bed.x);
  MinimizerSummary s;
  try {
    s = minimize_showing_progress(
        minimizer, objective, z, o.target, o.progress,
        [&] { return "ets:   consistent relaxation of " + std::to_string(bed.size()) + " granules"; },
        o.progress_seconds);
  } catch (const TimeUp&) {
    summary.steps = std::max(0, summary.state_updates - 1);  // the first update is the start's
    summary.message = "time limit of " + std::to_string(o.max_seconds) + " s reached";
    return summary;
  }
  summary.steps = s.iterations;
  summary.residual_ratio = s.residual_ratio;
  summary.message = s.message;
  if (!s.converged()) return summary;
  bed.x = objective.positions(z);
  state = objective.state();
  summary.converged = true;
  return summary;
}

}  // namespace ets
