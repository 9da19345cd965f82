// The scaled objective under force control: the punch is a variable whose gradient is
// F_target − F_top, and the Hessian's punch row and column match differences of the gradient;
// the residual ratio of its start.
#include <catch2/catch.hpp>

#include <cmath>

#include "ets/mechanics/equilibrium_objective.h"
#include "support/scenes.h"

using namespace ets;

namespace {

// Central differences of the scaled gradient (step 1e-6 on O(1) variables) against the Hessian,
// and of the scaled energy against the gradient: both to 1e-5 of the largest entry.
void check_objective(EquilibriumObjective& f, const Eigen::VectorXd& u0) {
  constexpr double kStep = 1e-6, kRelative = 1e-5;
  Eigen::VectorXd g0(u0.size()), gp(u0.size()), gm(u0.size());
  const Evaluation e0 = f.evaluate(u0, g0);
  REQUIRE(std::isfinite(e0.energy));
  Eigen::SparseMatrix<double> Hs;
  REQUIRE(f.hessian(u0, Hs));
  const Eigen::MatrixXd H(Hs);
  double worst_h = 0.0, worst_g = 0.0;
  for (Eigen::Index j = 0; j < u0.size(); ++j) {
    Eigen::VectorXd up = u0, um = u0;
    up[j] += kStep;
    um[j] -= kStep;
    const double ep = f.evaluate(up, gp).energy, em = f.evaluate(um, gm).energy;
    worst_g = std::max(worst_g, std::abs((ep - em) / (2 * kStep) - g0[j]));
    worst_h = std::max(worst_h, ((gp - gm) / (2 * kStep) - H.col(j)).cwiseAbs().maxCoeff());
  }
  CHECK(worst_g <= kRelative * g0.cwiseAbs().maxCoeff());
  CHECK(worst_h <= kRelative * H.cwiseAbs().maxCoeff());
}

}  // namespace

TEST_CASE("force control: the punch variable balances F_target against the top force",
          "[mechanics][objective]") {
  const test::Scene s = test::lattice_scene(1.0, 31);  // caps, several on the top wall
  const PotentialData data = s.data();
  const PotentialResult r = evaluate_potential(data, s.bed.x);
  const double F_top = r.wall_force[static_cast<int>(Wall::Top)];
  REQUIRE(F_top > 0.0);
  const double target = 1.7 * F_top;
  EquilibriumObjective f(data, s.bed.x, 1.0, 1.0, target);
  const Eigen::VectorXd u = f.to_scaled(s.bed.x);
  REQUIRE(u.size() == 3 * s.bed.size() + 1);
  CHECK(u[u.size() - 1] == s.container.hi.z());
  Eigen::VectorXd g;
  const Evaluation e = f.evaluate(u, g);
  CHECK(g[g.size() - 1] * r.mean_force == Approx(target - F_top).epsilon(1e-12));
  CHECK(e.residual_ratio >= 0.7 * F_top / r.mean_force);  // the imbalance counts as a force
  CHECK(f.start_residual_ratio() == e.residual_ratio);    // the constructor's, at the same x
  EquilibriumObjective displacement(data, s.bed.x, 1.0, 1.0);
  CHECK(displacement.start_residual_ratio() == r.residual_ratio);
  check_objective(f, u);
  // The same measure for a state outside any objective (the load stepping's updated states).
  CHECK(force_control_residual_ratio(r, target, data.force_floor) == e.residual_ratio);
  CHECK(force_control_residual_ratio(r, 0.0, data.force_floor) == r.residual_ratio);
  // Against the floor when F̄ is below it.
  CHECK(force_control_residual_ratio(r, target, 10.0 * r.mean_force) ==
        Approx(std::max(r.residual_ratio, 0.07 * F_top / r.mean_force)).epsilon(1e-12));
}

TEST_CASE("force control: a scaled punch variable is the same punch", "[mechanics][objective]") {
  // punch_scale s: u_Z = Ztop/(s·L), so the gradient's punch entry is s times the unscaled one
  // at the same point, and energy and residual are the same; differences check the rest.
  const test::Scene s = test::lattice_scene(1.0, 31);
  const PotentialResult r = evaluate_potential(s.data(), s.bed.x);
  const double target = 1.7 * r.wall_force[static_cast<int>(Wall::Top)];
  constexpr double kScale = 0.3;
  EquilibriumObjective plain(s.data(), s.bed.x, 1.0, 1.0, target);
  EquilibriumObjective scaled(s.data(), s.bed.x, 1.0, 1.0, target, nullptr, kScale);
  Eigen::VectorXd u = scaled.to_scaled(s.bed.x), u1 = plain.to_scaled(s.bed.x);
  const Eigen::Index m = u.size() - 1;
  CHECK(u[m] == Approx(s.container.hi.z() / kScale).epsilon(1e-15));
  u[m] -= 0.01;  // the punch moved down by 0.003: both objectives at that point
  u1[m] -= 0.01 * kScale;
  CHECK(scaled.container_at(u).hi.z() == Approx(plain.container_at(u1).hi.z()).epsilon(1e-15));
  Eigen::VectorXd g, g1;
  const Evaluation e = scaled.evaluate(u, g), e1 = plain.evaluate(u1, g1);
  CHECK(e.energy == Approx(e1.energy).epsilon(1e-12));
  CHECK(e.residual_ratio == Approx(e1.residual_ratio).epsilon(1e-12));
  CHECK(g.head(m).isApprox(g1.head(m), 1e-12));
  CHECK(g[m] == Approx(kScale * g1[m]).epsilon(1e-12));
  CHECK(g[m] != Approx(g1[m]).epsilon(0.1));  // the scale shows
  check_objective(scaled, u);
}

TEST_CASE("force control: the objective is exact with impinged balls", "[mechanics][objective]") {
  const test::Scene s = test::lattice_scene(1.3, 37);
  const PotentialResult r = evaluate_potential(s.data(), s.bed.x);
  EquilibriumObjective f(s.data(), s.bed.x, 1.0, 1.0, 0.5 * r.wall_force[static_cast<int>(Wall::Top)]);
  check_objective(f, f.to_scaled(s.bed.x));
}
