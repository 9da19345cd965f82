#include "ets/protocol/consistent_relaxation.h"

#include <algorithm>
#include <cassert>
#include <limits>

#include "ets/protocol/consistent_forces.h"
#include "ets/solve/deadline_objective.h"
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

// F as an Objective for FIRE, which uses forces only: the gradient is −F, the energy a
// constant 0 (F has no potential; FIRE reads the energy only to test it is finite). The state
// of the last valid evaluation is kept: FIRE returns that point on every termination.
class ConsistentObjective : public Objective {
 public:
  ConsistentObjective(ScaledConsistentForces& forces, const ParticleState& start,
                      ConsistentRelaxationSummary& summary)
      : forces_(forces), state_(start), summary_(summary) {}

  Eigen::Index size() const override { return 3 * static_cast<Eigen::Index>(forces_.bed().size()); }

  Evaluation evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& gradient) override {
    Evaluation e;
    Eigen::VectorXd F;
    if (!forces_.evaluate(z, state_, F, e.residual_ratio)) {
      gradient.setZero(size());
      e.energy = e.residual_ratio = std::numeric_limits<double>::infinity();
      return e;
    }
    gradient = -F;
    if (!any_valid_) summary_.start_residual_ratio = e.residual_ratio;
    any_valid_ = true;
    return e;
  }

  const ParticleState& state() const { return state_; }

 private:
  ScaledConsistentForces& forces_;
  ParticleState state_;
  bool any_valid_ = false;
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
  ScaledConsistentForces forces(bed, container, material, Vpl_committed, length, force_floor,
                                o.local_cells, o.cell_topology);
  ConsistentObjective objective(forces, state, summary);
  DeadlineObjective bounded(objective,
                            deadline_after(DeadlineObjective::Clock::now(), o.max_seconds));
  // The counts of the state updates, however FIRE ends.
  auto count = [&] {
    summary.state_updates = forces.state_updates();
    summary.tessellations = forces.tessellations();
    summary.cells_rebuilt = forces.cells_rebuilt();
    summary.seconds_tessellation = forces.seconds_tessellation();
    summary.seconds_geometry = forces.seconds_geometry();
  };
  FireOptions fire;
  fire.tolerance = o.target;
  fire.max_iterations = o.max_steps;
  fire.dt_initial = kDtInitial;
  fire.dt_max = kDtMax;
  fire.max_step = kMaxStep;
  const FireMinimizer minimizer(fire);
  Eigen::VectorXd z = forces.scaled(bed.x);
  MinimizerSummary s;
  try {
    s = minimize_showing_progress(
        minimizer, bounded, z, o.target, o.progress,
        [&] { return "ets:   consistent relaxation of " + std::to_string(bed.size()) + " granules"; },
        o.progress_seconds);
  } catch (const TimeUp&) {
    count();
    summary.steps = std::max(0, summary.state_updates - 1);  // the first update is the start's
    summary.message = "time limit of " + std::to_string(o.max_seconds) + " s reached";
    return summary;
  }
  count();
  summary.steps = s.iterations;
  summary.residual_ratio = s.residual_ratio;
  summary.message = s.message;
  if (!s.converged()) return summary;
  bed.x = forces.positions(z);
  state = objective.state();
  summary.converged = true;
  return summary;
}

}  // namespace ets
