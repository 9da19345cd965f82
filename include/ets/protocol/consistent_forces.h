#pragma once
// The consistent forces of one increment: F(x) = f(x; S(x)), the forces of ets-model.md §6 with
// the state S(x) (cells → P̄ → Vpl → Vt → R, §7 step 3) updated at x. F(x) = 0 is the fixed
// point the stagger iterates towards (x is then the frozen-state equilibrium of its own state).
// F is no gradient: the R rule couples every particle's shape to its cell, so F has no
// potential, and only methods that use forces alone (Newton–Krylov, FIRE) can solve F = 0.
#include <vector>

#include <Eigen/Core>

#include "ets/geometry/cell_topology.h"
#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"

namespace ets {

/// F in the variables of a solver on it: z = x / length (length = R̄0) and F / (H̄·length²) per
/// component, so that positions and forces are O(1). Exact cells at every update (no
/// VolumeCache): F must be a function of x alone. Local cells (update_state) are exact too. The references must outlive this object.
class ScaledConsistentForces {
 public:
  /// `Vpl_committed`: the last converged increment's Vpl (§3); `force_floor`:
  /// PotentialData::force_floor (N); `local_cells`: update_state's; `cell_topology`: keep the
  /// cells' topologies from one evaluation to the next (StateUpdateOptions::topologies).
  ScaledConsistentForces(const Bed& bed, const Container& container, const Material& material,
                         const std::vector<double>& Vpl_committed, double length,
                         double force_floor, bool local_cells, bool cell_topology);

  /// F at z, and its residual ratio. `state` holds the R guesses of the update on entry and
  /// S(x) on a true return (unchanged otherwise). false: a centre outside the container, an
  /// empty cell, or two coinciding centres.
  bool evaluate(const Eigen::VectorXd& z, ParticleState& state, Eigen::VectorXd& F,
                double& residual_ratio);

  Eigen::VectorXd scaled(const std::vector<Vec3>& x) const;
  std::vector<Vec3> positions(const Eigen::VectorXd& z) const;

  const Bed& bed() const { return bed_; }
  const Container& container() const { return container_; }
  double length() const { return length_; }
  double force_scale() const { return scale_; }  ///< H̄·length², N
  double force_floor() const { return floor_; }

  int state_updates() const { return state_updates_; }  ///< state updates so far
  int tessellations() const { return tessellations_; }  ///< of them, CGAL tessellations
  int cells_rebuilt() const { return cells_rebuilt_; }  ///< cells rebuilt from a topology
  double seconds_tessellation() const { return seconds_tessellation_; }
  double seconds_geometry() const { return seconds_geometry_; }  ///< R solves and forces

 private:
  const Bed& bed_;
  const Container& container_;
  const Material& material_;
  const std::vector<double>& Vpl_;
  double length_, scale_, floor_;
  bool local_cells_, cell_topology_;
  std::vector<CellTopology> topologies_;  // the last update's, a hint for the next
  int state_updates_ = 0, tessellations_ = 0, cells_rebuilt_ = 0;
  double seconds_tessellation_ = 0.0, seconds_geometry_ = 0.0;
};

}  // namespace ets
