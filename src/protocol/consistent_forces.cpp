#include "ets/protocol/consistent_forces.h"

#include <chrono>

#include "ets/mechanics/potential.h"
#include "ets/protocol/state_update.h"

namespace ets {

ScaledConsistentForces::ScaledConsistentForces(const Bed& bed, const Container& container,
                                               const Material& material,
                                               const std::vector<double>& Vpl_committed,
                                               double length, double force_floor,
                                               bool local_cells, bool cell_topology)
    : bed_(bed), container_(container), material_(material), Vpl_(Vpl_committed),
      length_(length), scale_(material.hardness * length * length), floor_(force_floor),
      local_cells_(local_cells), cell_topology_(cell_topology) {}

bool ScaledConsistentForces::evaluate(const Eigen::VectorXd& z, ParticleState& state,
                                      Eigen::VectorXd& F, double& residual_ratio) {
  Bed at = bed_;
  at.x = positions(z);
  if (container_.first_outside(at.x) >= 0) return false;
  ParticleState trial = state;
  StateUpdateOptions o;
  o.local_cells = local_cells_;
  if (cell_topology_) o.topologies = &topologies_;
  std::vector<ClippedBall> shapes;
  o.shapes = &shapes;
  const StateUpdateSummary up = update_state(at, container_, material_, Vpl_, trial, o);
  ++state_updates_;
  tessellations_ += up.tessellated;
  cells_rebuilt_ += up.cells_rebuilt;
  seconds_tessellation_ += up.seconds_tessellation;
  seconds_geometry_ += up.seconds_radius;
  if (!up.ok) return false;
  const auto t0 = std::chrono::steady_clock::now();
  // The forces of the shapes the update has just made (the potential would clip the same).
  PotentialData data{&container_, &bed_.R0, &trial.R, &trial.P, nullptr, nullptr, nullptr, floor_};
  data.shapes = &shapes;
  const PotentialResult r = evaluate_potential(data, at.x);
  seconds_geometry_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.valid) return false;
  F.resize(3 * static_cast<Eigen::Index>(at.x.size()));
  for (std::size_t i = 0; i < at.x.size(); ++i) F.segment<3>(3 * i) = r.force[i] / scale_;
  residual_ratio = r.residual_ratio;
  state = std::move(trial);
  return true;
}

Eigen::VectorXd ScaledConsistentForces::scaled(const std::vector<Vec3>& x) const {
  Eigen::VectorXd z(3 * static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) z.segment<3>(3 * i) = x[i] / length_;
  return z;
}

std::vector<Vec3> ScaledConsistentForces::positions(const Eigen::VectorXd& z) const {
  std::vector<Vec3> x(bed_.x.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = length_ * z.segment<3>(3 * i);
  return x;
}

}  // namespace ets
