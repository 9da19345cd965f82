#pragma once
// The explicit-dynamics baseline of `ets bench explicit`: the same ETS potential, particles and
// punch, integrated as a conventional DEM code would — velocity Verlet with masses, viscous
// damping and a time step bound by the stiffest contact, the punch driven at constant speed and
// the model state (cell volumes → P̄ → R) updated every few steps. It exists to be measured
// against the quasi-static solver, not to be used.
#include <iosfwd>
#include <string>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"

namespace ets {

struct ExplicitOptions {
  double density = 1500.0;        ///< granule (envelope) density, kg/m³: m_i = ρ·4πR0_i³/3; > 0
  double time_step_factor = 0.2;  ///< Δt = factor·sqrt(m_min/k_max); in (0, 1]
  double damping_ratio = 0.1;     ///< viscous damping c_i = 2ζ·sqrt(k_max·m_i); >= 0
  double punch_speed = 0.02;      ///< upper punch speed, m/s; > 0
  int update_every = 1;           ///< steps between state updates (tessellations); >= 1
  double target_solid_fraction = 0.9;  ///< stop when D reaches it; in (D0, 1)
  double tolerance = 1e-6;        ///< sets the force floor of the residual ratio (potential.h)
  double max_seconds = 0.0;       ///< wall-time bound, s (0: none); >= 0
  /// Throws InputError (file "bench explicit") naming the bad field and its range.
  void validate() const;
};

struct ExplicitSummary {
  bool completed = false;          ///< reached the target solid fraction
  std::string message;             ///< why not
  long steps = 0;
  int state_updates = 0;
  double seconds = 0.0, seconds_state = 0.0;  ///< wall time: all, and in state updates
  double simulated_time = 0.0;     ///< s
  double time_step = 0.0;          ///< the last Δt, s
  double initial_solid_fraction = 0.0;  ///< D0 of the bed
  /// Residual ratio of the start state: a restart from a converged run starts in equilibrium
  /// (about that run's residual) only when it is given that run's plastic volumes.
  double initial_residual_ratio = 0.0;
  double solid_fraction = 0.0;     ///< at the end
  double upper_punch_pressure = 0.0;  ///< at the end, Pa
  double residual_ratio = 0.0;     ///< of the end state (state updated to the final positions)
  /// max KE/W over the loaded part of the run (W ≥ 1 % of its final value): the quasi-static
  /// measure, W the work of the upper punch.
  double kinetic_over_work = 0.0;
};

/// The contact stiffness bound of particle i that sets the time step: 2π·P̄_i·R_i (a cap's
/// dF/dh with P̄ frozen) plus |dP̄/dV|·(πR_i²)² (the pressure law's response to the cell volume a
/// displacement sweeps with a disc of radius R_i), N/m.
double contact_stiffness(const Material& m, double P, double R, double V, double Vs);

/// Integrates `bed` from rest in `container` until the target or the time bound, starting from
/// the plastic volumes `initial_Vpl` (m³; a restart's InitialBed::Vpl), or from V0 when it is
/// empty. Throws std::invalid_argument when it is neither empty nor one per particle. One
/// progress line per 5 % of the solid-fraction range goes to `progress` (when not null).
ExplicitSummary integrate_explicit(Bed& bed, Container& container, const Material& material,
                                   const std::vector<double>& initial_Vpl,
                                   const ExplicitOptions& options, std::ostream* progress);

}  // namespace ets
