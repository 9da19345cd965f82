#include "ets/protocol/consistent_forces.h"

#include <chrono>

namespace ets {

ConsistentForces consistent_forces(const Bed& bed, const std::vector<Vec3>& x,
                                   const Container& container, const Material& material,
                                   const std::vector<double>& Vpl_committed, double force_floor,
                                   ParticleState& state) {
  ConsistentForces out;
  if (container.first_outside(x) >= 0) return out;
  Bed at = bed;
  at.x = x;
  ParticleState trial = state;
  const StateUpdateSummary up = update_state(at, container, material, Vpl_committed, trial, nullptr);
  out.updated = true;
  out.seconds_tessellation = up.seconds_tessellation;
  out.seconds_geometry = up.seconds_radius;
  if (!up.ok) return out;
  const auto t0 = std::chrono::steady_clock::now();
  PotentialData data{&container, &bed.R0, &trial.R, &trial.P, nullptr, nullptr, nullptr, force_floor};
  out.potential = evaluate_potential(data, x);
  out.seconds_geometry +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!out.potential.valid) return out;
  out.valid = true;
  state = std::move(trial);
  return out;
}

}  // namespace ets
