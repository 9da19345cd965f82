#pragma once
// The potential as a minimiser's Objective, in scaled variables: u = x / L and E = Π / (F·L),
// with F the mean contact force F̄ at the start point, so that positions and forces are O(1)
// whatever the units of the case and however loaded the bed is (first contacts carry ~1e-8 of
// the forces of a dense compact; a poured bed carries only its weight).
#include <Eigen/Core>

#include "ets/mechanics/potential.h"
#include "ets/solve/minimizer.h"

namespace ets {

class EquilibriumObjective : public Objective {
 public:
  /// `length` L (m) > 0 sets the length scale. The force scale F is F̄ at `x0`, or
  /// `fallback_force` (N, > 0) when x0 carries no force; this costs one evaluation.
  EquilibriumObjective(const PotentialData& data, const std::vector<Vec3>& x0, double length,
                       double fallback_force);

  Eigen::Index size() const override { return 3 * static_cast<Eigen::Index>(n_); }
  Evaluation evaluate(const Eigen::VectorXd& u, Eigen::VectorXd& gradient) override;
  /// The scaled Hessian (L/F)·∂²Π/∂x² (stiffness.h).
  bool hessian(const Eigen::VectorXd& u, Eigen::SparseMatrix<double>& H) override;

  Eigen::VectorXd to_scaled(const std::vector<Vec3>& x) const;
  std::vector<Vec3> to_positions(const Eigen::VectorXd& u) const;

  int evaluations() const { return evaluations_; }
  int hessians() const { return hessians_; }
  double seconds() const { return seconds_; }  ///< wall time spent in evaluate() and hessian()

 private:
  PotentialData data_;
  int n_;
  double length_, force_scale_;
  int evaluations_ = 0, hessians_ = 0;
  double seconds_ = 0.0;
  std::vector<Vec3> x_;
};

}  // namespace ets
