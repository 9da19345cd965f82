#include "ets/mechanics/equilibrium_objective.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>

#include "ets/mechanics/contact_planes.h"
#include "ets/mechanics/stiffness.h"

namespace ets {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The punch step of the Hessian's central differences, relative to L: error ~1e-10 as for
// the particle blocks (stiffness.h).
constexpr double kPunchStep = 1e-6;

}  // namespace

EquilibriumObjective::EquilibriumObjective(const PotentialData& data,
                                           const std::vector<Vec3>& x0, double length,
                                           double fallback_force, double punch_force,
                                           NeighborList* neighbors, double punch_scale)
    : data_(data), container_(*data.container), n_(static_cast<int>(data.R->size())),
      length_(length), punch_length_(length * punch_scale), punch_force_(punch_force),
      z_start_(data.container->hi.z()), list_(neighbors) {
  assert(length > 0.0 && fallback_force > 0.0 && punch_force >= 0.0 && punch_scale > 0.0);
  data_.container = &container_;
  const auto start = std::chrono::steady_clock::now();
  if (list_) {
    builds_before_ = list_->builds();
    cutoff_ = interaction_cutoffs(*data.R0, *data.R);
    list_->update(x0, cutoff_);
    data_.neighbors = list_;
  }
  const PotentialResult r = evaluate_potential(data_, x0);
  force_scale_ = r.valid && r.mean_force > 0.0 ? r.mean_force : fallback_force;
  start_residual_ratio_ = r.valid ? residual_ratio(r) : std::numeric_limits<double>::infinity();
  ++evaluations_;
  seconds_ += since(start);
}

Eigen::VectorXd EquilibriumObjective::to_scaled(const std::vector<Vec3>& x) const {
  Eigen::VectorXd u(size());
  for (int i = 0; i < n_; ++i) u.segment<3>(3 * i) = x[i] / length_;
  if (punch_force_ > 0.0) u[3 * n_] = z_start_ / punch_length_;
  return u;
}

std::vector<Vec3> EquilibriumObjective::to_positions(const Eigen::VectorXd& u) const {
  std::vector<Vec3> x(n_);
  for (int i = 0; i < n_; ++i) x[i] = u.segment<3>(3 * i) * length_;
  return x;
}

Container EquilibriumObjective::container_at(const Eigen::VectorXd& u) const {
  Container c = container_;
  if (punch_force_ > 0.0) c.hi.z() = u[3 * n_] * punch_length_;
  return c;
}

void EquilibriumObjective::set_positions(const Eigen::VectorXd& u) {
  x_.resize(n_);
  for (int i = 0; i < n_; ++i) x_[i] = u.segment<3>(3 * i) * length_;
  if (list_) list_->update(x_, cutoff_);
}

double force_control_residual_ratio(const PotentialResult& r, double punch_force, double force_floor) {
  if (!(punch_force > 0.0)) return r.residual_ratio;
  const double imbalance = punch_force - r.wall_force[static_cast<int>(Wall::Top)];
  const double reference = std::max(r.mean_force, force_floor);
  return reference > 0.0 ? std::max(r.residual_ratio, std::abs(imbalance) / reference) : r.residual_ratio;
}

double EquilibriumObjective::residual_ratio(const PotentialResult& r) const {
  return force_control_residual_ratio(r, punch_force_, data_.force_floor);
}

PotentialResult EquilibriumObjective::evaluate_at(const Eigen::VectorXd& u) {
  set_positions(u);
  if (punch_force_ > 0.0) container_.hi.z() = u[3 * n_] * punch_length_;
  return evaluate_potential(data_, x_);
}

Evaluation EquilibriumObjective::evaluate(const Eigen::VectorXd& u, Eigen::VectorXd& gradient) {
  const auto start = std::chrono::steady_clock::now();
  const PotentialResult r = evaluate_at(u);
  gradient.resize(size());
  Evaluation e;
  if (!r.valid) {
    gradient.setZero();
    e.energy = std::numeric_limits<double>::infinity();
    e.residual_ratio = std::numeric_limits<double>::infinity();
  } else {
    for (int i = 0; i < n_; ++i) gradient.segment<3>(3 * i) = -r.force[i] / force_scale_;
    e.energy = r.energy / (force_scale_ * length_);
    e.residual_ratio = residual_ratio(r);
    if (punch_force_ > 0.0) {
      // The constant −F·z_start keeps the added term as small as the punch's travel.
      const double z = container_.hi.z();
      gradient[3 * n_] = (punch_force_ - r.wall_force[static_cast<int>(Wall::Top)]) *
                         (punch_length_ / length_) / force_scale_;
      e.energy += punch_force_ * (z - z_start_) / (force_scale_ * length_);
    }
  }
  ++evaluations_;
  seconds_ += since(start);
  return e;
}

bool EquilibriumObjective::hessian(const Eigen::VectorXd& u, Eigen::SparseMatrix<double>& H) {
  const auto start = std::chrono::steady_clock::now();
  if (punch_force_ > 0.0) container_.hi.z() = u[3 * n_] * punch_length_;
  set_positions(u);
  const StiffnessResult k = stiffness_matrix(data_, x_);
  ++hessians_;
  bool ok = k.valid;
  if (ok && punch_force_ > 0.0) {
    // Row and column of the punch: ∂g_x/∂Z = −∂f/∂Z and ∂g_Z/∂Z = −∂F_top/∂Z.
    const int m = 3 * n_;
    Eigen::VectorXd up = u, down = u;
    up[m] += kPunchStep;
    down[m] -= kPunchStep;
    const PotentialResult a = evaluate_at(up), b = evaluate_at(down);
    container_.hi.z() = u[m] * punch_length_;
    ok = a.valid && b.valid;
    if (ok) {
      const double dz = 2.0 * kPunchStep * punch_length_;
      const double s = punch_length_ / length_;  // ∂Z/∂u_Z over ∂x/∂u_x
      std::vector<Eigen::Triplet<double>> t;
      t.reserve(k.K.nonZeros() + 2 * m + 1);
      for (int c = 0; c < k.K.outerSize(); ++c)
        for (Eigen::SparseMatrix<double>::InnerIterator it(k.K, c); it; ++it)
          t.emplace_back(it.row(), it.col(), it.value());
      for (int i = 0; i < n_; ++i)
        for (int d = 0; d < 3; ++d) {
          const double v = -s * (a.force[i][d] - b.force[i][d]) / dz;
          if (v != 0.0) {
            t.emplace_back(3 * i + d, m, v);
            t.emplace_back(m, 3 * i + d, v);
          }
        }
      const int top = static_cast<int>(Wall::Top);
      t.emplace_back(m, m, -s * s * (a.wall_force[top] - b.wall_force[top]) / dz);
      Eigen::SparseMatrix<double> K(m + 1, m + 1);
      K.setFromTriplets(t.begin(), t.end());
      H = K * (length_ / force_scale_);
    }
  } else if (ok) {
    H = k.K * (length_ / force_scale_);
  }
  seconds_ += since(start);
  return ok;
}

}  // namespace ets
