#pragma once
// The potential as a minimiser's Objective, in scaled variables: u = x / L and E = Π / (F·L),
// with F the mean contact force F̄ at the start point, so that positions and forces are O(1)
// whatever the units of the case and however loaded the bed is (first contacts carry ~1e-8 of
// the forces of a dense compact; a poured bed carries only its weight).
//
// Force control (ets-model.md §6): the upper punch z = Ztop is one more variable, and
// F_target·Ztop is added to Π, so that ∂/∂Ztop = F_target − F_top vanishes where the punch
// force balances the target. No servo: punch and particles are minimised together.
#include <vector>

#include <Eigen/Core>

#include "ets/mechanics/potential.h"
#include "ets/solve/minimizer.h"

namespace ets {

/// §7's residual ratio of a valid `r` whose upper punch is force-controlled: |F_target − F_top|
/// counts as one more force, against max(F̄, `force_floor`). `punch_force` (N) 0 (displacement
/// control): r's own.
double force_control_residual_ratio(const PotentialResult& r, double punch_force, double force_floor);

class EquilibriumObjective : public Objective {
 public:
  /// `length` L (m) > 0 sets the length scale. The force scale F is F̄ at `x0`, or
  /// `fallback_force` (N, > 0) when x0 carries no force; this costs one evaluation.
  /// `punch_force` (N): 0 for displacement control, else the target F_target > 0 of a
  /// force-controlled upper punch, which starts at data.container->hi.z.
  /// `neighbors`: a Verlet list (the caller's, so that it outlives one objective: the passes
  /// of an increment share it) from which the contacts come, rebuilt only when the particles
  /// have moved or the cutoffs grown far enough (neighbor_list.h); null: a neighbour grid per
  /// evaluation.
  /// `punch_scale` s > 0: the punch's variable is Ztop / (s·L). A punch on m contacts is about
  /// m/6 times stiffer than a granule on its ~6; s = sqrt(6/m) gives both the same curvature,
  /// which a first-order minimiser needs (the settle's punch, fill.cpp). 1: the particles' L.
  EquilibriumObjective(const PotentialData& data, const std::vector<Vec3>& x0, double length,
                       double fallback_force, double punch_force = 0.0,
                       NeighborList* neighbors = nullptr, double punch_scale = 1.0);
  // data_ points into this object (its container): not copyable.
  EquilibriumObjective(const EquilibriumObjective&) = delete;
  EquilibriumObjective& operator=(const EquilibriumObjective&) = delete;

  /// 3n, plus 1 (the punch, last) under force control.
  Eigen::Index size() const override { return 3 * static_cast<Eigen::Index>(n_) + (punch_force_ > 0.0); }
  /// The residual ratio also counts |F_target − F_top| as a force.
  Evaluation evaluate(const Eigen::VectorXd& u, Eigen::VectorXd& gradient) override;
  /// The scaled Hessian (L/F)·∂²(Π + F_target·Ztop)/∂(x, Ztop)² (stiffness.h; the punch row
  /// and column by central differences of the forces in Ztop).
  bool hessian(const Eigen::VectorXd& u, Eigen::SparseMatrix<double>& H) override;

  /// x (and the starting punch) as scaled variables.
  Eigen::VectorXd to_scaled(const std::vector<Vec3>& x) const;
  std::vector<Vec3> to_positions(const Eigen::VectorXd& u) const;
  /// The container with the punch of u (force control) or as given.
  Container container_at(const Eigen::VectorXd& u) const;

  /// The residual ratio at x0 (as evaluate() reports it), from the constructor's evaluation;
  /// infinite when x0 is invalid.
  double start_residual_ratio() const { return start_residual_ratio_; }
  int evaluations() const { return evaluations_; }
  int hessians() const { return hessians_; }
  /// Builds of the Verlet list by this objective (0 without one).
  int neighbor_builds() const { return list_ ? list_->builds() - builds_before_ : 0; }
  double seconds() const { return seconds_; }  ///< wall time spent in evaluate() and hessian()

 private:
  PotentialResult evaluate_at(const Eigen::VectorXd& u);
  /// evaluate()'s residual ratio of a valid result at the current punch.
  double residual_ratio(const PotentialResult& r) const;
  /// x_ from u, and the Verlet list made valid for it.
  void set_positions(const Eigen::VectorXd& u);

  PotentialData data_;
  Container container_;  // data_.container points here; its top moves with u under force control
  int n_;
  double length_, punch_length_, force_scale_, punch_force_, z_start_, start_residual_ratio_;
  int evaluations_ = 0, hessians_ = 0;
  double seconds_ = 0.0;
  std::vector<Vec3> x_;
  NeighborList* list_;
  int builds_before_ = 0;       // list_'s builds before this objective
  std::vector<double> cutoff_;  // the interaction cutoffs of the frozen radii (list_ only)
};

}  // namespace ets
