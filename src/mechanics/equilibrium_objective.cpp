#include "ets/mechanics/equilibrium_objective.h"

#include <cassert>
#include <chrono>
#include <limits>

#include "ets/mechanics/stiffness.h"

namespace ets {

EquilibriumObjective::EquilibriumObjective(const PotentialData& data,
                                           const std::vector<Vec3>& x0, double length,
                                           double fallback_force)
    : data_(data), n_(static_cast<int>(data.R->size())), length_(length) {
  assert(length > 0.0 && fallback_force > 0.0);
  const auto start = std::chrono::steady_clock::now();
  const PotentialResult r = evaluate_potential(data_, x0);
  force_scale_ = r.valid && r.mean_force > 0.0 ? r.mean_force : fallback_force;
  ++evaluations_;
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Eigen::VectorXd EquilibriumObjective::to_scaled(const std::vector<Vec3>& x) const {
  Eigen::VectorXd u(size());
  for (int i = 0; i < n_; ++i) u.segment<3>(3 * i) = x[i] / length_;
  return u;
}

std::vector<Vec3> EquilibriumObjective::to_positions(const Eigen::VectorXd& u) const {
  std::vector<Vec3> x(n_);
  for (int i = 0; i < n_; ++i) x[i] = u.segment<3>(3 * i) * length_;
  return x;
}

Evaluation EquilibriumObjective::evaluate(const Eigen::VectorXd& u, Eigen::VectorXd& gradient) {
  const auto start = std::chrono::steady_clock::now();
  x_.resize(n_);
  for (int i = 0; i < n_; ++i) x_[i] = u.segment<3>(3 * i) * length_;
  const PotentialResult r = evaluate_potential(data_, x_);
  gradient.resize(size());
  Evaluation e;
  if (!r.valid) {
    gradient.setZero();
    e.energy = std::numeric_limits<double>::infinity();
    e.residual_ratio = std::numeric_limits<double>::infinity();
  } else {
    for (int i = 0; i < n_; ++i) gradient.segment<3>(3 * i) = -r.force[i] / force_scale_;
    e.energy = r.energy / (force_scale_ * length_);
    e.residual_ratio = r.residual_ratio;
  }
  ++evaluations_;
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return e;
}

bool EquilibriumObjective::hessian(const Eigen::VectorXd& u, Eigen::SparseMatrix<double>& H) {
  const auto start = std::chrono::steady_clock::now();
  const StiffnessResult k = stiffness_matrix(data_, to_positions(u));
  ++hessians_;
  if (k.valid) H = k.K * (length_ / force_scale_);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return k.valid;
}

}  // namespace ets
