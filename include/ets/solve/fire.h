#pragma once
// FIRE 2.0 (Guénolé et al., Comput. Mater. Sci. 175 (2020) 109584): damped inertial descent with
// unit masses, semi-implicit (Euler-Cromer) integration, velocity mixing towards the force, an
// adaptive time step and the "initialdelay" rule. Forces are −gradient of the Objective.
//
// Units: positions, steps and energies are those of the Objective. ETS scales its objectives so
// that x ~ O(1) (particle radius = 1), forces ~ O(1) and stiffnesses k reach ~1e3. With unit
// masses a mode of stiffness k has ω = √k; the inertial (Euler-Cromer) step is stable for
// dt < 2/√k, and the step right after a reset (v = 0, so x moves by dt²·F) for dt < √(2/k).
// For k = 1e3 these limits are 0.063 and 0.045. The defaults follow:
//  - dt_initial = 0.02: stable up to k ≈ 5e3 even from rest. It must be, because of the
//    initial delay: during the first n_delay steps an uphill step does not cut dt, so a too
//    large dt_initial would overshoot for n_delay steps before anything reacts. dt grows to the
//    stiff limit within ~15 steps after the delay, so a smaller start costs little.
//  - dt_max = 1.0: the stable step of soft configurations (k ~ 1, few contacts). On stiff ones
//    the uphill test (F·v <= 0) cuts dt long before it reaches dt_max, so the cap only matters
//    where a large step is safe.
//  - dt_min = 1e-4: only a floor for repeated cuts. It is stable up to k ≈ 2e8, five orders
//    above ETS's stiffnesses, and dt climbs back from it to dt_initial in ~75 steps.
//  - max_step = 0.1, a tenth of a particle radius: a step can never jump across a contact, and
//    an overshoot far from the minimum (where forces grow faster than linearly) stays bounded.
#include "ets/solve/minimizer.h"

namespace ets {

struct FireOptions {
  /// Stop when the Objective's residual ratio is <= tolerance. Default 1e-6; valid: > 0.
  double tolerance = 1e-6;
  /// Budget of integration steps (one evaluation each). Default 100000; valid: >= 1.
  int max_iterations = 100000;
  /// First time step. Default 0.02; valid: dt_min <= dt_initial <= dt_max.
  double dt_initial = 0.02;
  /// Largest time step. Default 1.0; valid: > 0.
  double dt_max = 1.0;
  /// Smallest time step the uphill cut may reach. Default 1e-4; valid: > 0.
  double dt_min = 1e-4;
  /// Steps with P = F·v > 0 before dt may grow and α decay; also the length of the initial
  /// delay during which P <= 0 does not cut dt or reset α. Default 20; valid: >= 0.
  int n_delay = 20;
  /// Growth factor of dt after n_delay downhill steps. Default 1.1; valid: > 1.
  double f_inc = 1.1;
  /// Cut factor of dt when P <= 0. Default 0.5; valid: 0 < f_dec < 1.
  double f_dec = 0.5;
  /// Mixing parameter α after a reset (and at the start). Default 0.25; valid: 0 < α0 < 1.
  double alpha0 = 0.25;
  /// Decay factor of α after n_delay downhill steps. Default 0.99; valid: 0 < f_alpha <= 1.
  double f_alpha = 0.99;
  /// Consecutive steps with P <= 0 (N_P<0,max) after which the run is Stalled.
  /// Default 2000; valid: >= 1.
  int max_uphill = 2000;
  /// Largest displacement of any single coordinate in one integration step (Objective units):
  /// when dt·max_i |v_i| exceeds it the velocity is scaled down so that it does not. After an
  /// uphill reset the half-step retreat (at most max_step/2) comes on top, so consecutive
  /// evaluated points differ by at most 1.5·max_step per coordinate. Default 0.1; valid: > 0.
  double max_step = 0.1;

  /// Throws InputError (file "solver", key "solver.fire.<name>") naming the first bad field
  /// and its valid range.
  void validate() const;
};

/// Returns the last point at which the objective was evaluated and finite: the converged point
/// on Converged; the current state of the dynamics on MaxIterations or Stalled (uphill limit);
/// the point before the bad one on NonFinite. iterations = integration steps; evaluations =
/// iterations + 1 (the start point). Exceptions thrown by the Objective propagate unchanged.
class FireMinimizer : public Minimizer {
 public:
  /// Validates the options (throws InputError).
  explicit FireMinimizer(const FireOptions& options = {});
  MinimizerSummary minimize_to(Objective& objective, Eigen::VectorXd& x,
                               double tolerance) const override;
  double tolerance() const override { return options_.tolerance; }
  const FireOptions& options() const { return options_; }

 private:
  FireOptions options_;
};

}  // namespace ets
