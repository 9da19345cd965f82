// The forces of §6 against finite differences of Π, pair cancellation, translation invariance,
// and the die's azimuth term.
#include <catch2/catch.hpp>

#include <cmath>

#include "ets/geometry/cell.h"
#include "ets/mechanics/potential.h"
#include "support/approx.h"
#include "support/beds.h"
#include "support/scenes.h"

using namespace ets;

namespace {

using test::Scene;
using test::lattice_scene;
using test::die_scene;

// Central differences of Π (step 1e-6 on O(1) coordinates: truncation ~1e-12 times the third
// derivative, rounding ~1e-16·|Π|/1e-6 ~ 1e-10) compared to 1e-6 relative of the largest force.
void check_gradient(const Scene& s) {
  constexpr double kStep = 1e-6, kRelative = 1e-6;
  const PotentialResult r = evaluate_potential(s.data(), s.bed.x);
  REQUIRE(r.valid);
  REQUIRE(r.max_force > 0.0);
  double worst = 0.0, fmax = 0.0;
  for (int i = 0; i < s.bed.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      std::vector<Vec3> xp = s.bed.x, xm = s.bed.x;
      xp[i][a] += kStep;
      xm[i][a] -= kStep;
      const double fd = -(evaluate_potential(s.data(), xp).energy -
                          evaluate_potential(s.data(), xm).energy) / (2 * kStep);
      worst = std::max(worst, std::abs(fd - r.force[i][a]));
      fmax = std::max(fmax, std::abs(r.force[i][a]));
    }
  CHECK(worst <= kRelative * fmax);
}

}  // namespace

TEST_CASE("forces are the exact gradient of Π: caps, impinged and filled",
          "[mechanics][potential]") {
  for (double grow : {0.9, 1.0, 1.2, 1.8}) {  // caps only ... filled (R beyond the cell)
    INFO("grow = " << grow);
    const Scene s = lattice_scene(grow, 17);
    const PotentialResult r = evaluate_potential(s.data(), s.bed.x);
    if (grow >= 1.2) CHECK(r.impinged > 0);
    check_gradient(s);
  }
}

TEST_CASE("die forces include the azimuth term and are exact", "[mechanics][potential]") {
  for (double grow : {1.4, 1.8, 2.5}) {
    INFO("grow = " << grow);
    const Scene s = die_scene(grow);
    const PotentialResult r = evaluate_potential(s.data(), s.bed.x);
    CHECK(r.wall_force[static_cast<int>(Wall::Die)] > 0.0);
    check_gradient(s);
  }
}

TEST_CASE("a centre outside its own cell: a valid shape with exact forces", "[mechanics][potential]") {
  // With unequal weights a power cell need not hold its centre: the radical plane of i and a
  // larger j lies behind x_i (h_ij < 0) once d² < R0_j² − R0_i². Ω_i = B ∩ C_i is still the
  // shape (model.md §5); before session 12 it was rejected.
  Scene s = lattice_scene(1.8, 31);
  int i = 0, j = 1;
  for (int a = 0; a < s.bed.size(); ++a)
    for (int b = 0; b < s.bed.size(); ++b)
      if (s.bed.R0[b] - s.bed.R0[a] > s.bed.R0[j] - s.bed.R0[i] &&
          (s.bed.x[b] - s.bed.x[a]).norm() < 2.5 * s.bed.R0[a]) {
        i = a;
        j = b;
      }
  const double reach = std::sqrt(s.bed.R0[j] * s.bed.R0[j] - s.bed.R0[i] * s.bed.R0[i]);
  REQUIRE(reach > 0.0);
  s.bed.x[i] = s.bed.x[j] + 0.5 * reach * (s.bed.x[i] - s.bed.x[j]).normalized();
  REQUIRE(radical_plane(s.bed.x[i], s.bed.R0[i], s.bed.x[j], s.bed.R0[j], j).h < 0.0);
  const PotentialResult r = evaluate_potential(s.data(), s.bed.x);
  REQUIRE(r.valid);
  check_gradient(s);
}

TEST_CASE("pair forces cancel: the net force is the wall force", "[mechanics][potential]") {
  const Scene s = lattice_scene(1.2, 5);
  const PotentialResult r = evaluate_potential(s.data(), s.bed.x);
  Vec3 net = Vec3::Zero();
  for (const Vec3& f : r.force) net += f;
  // Σ_i f_i = Σ wall terms = −Σ_w F_w n_w for the plane walls of the box.
  const auto& w = r.wall_force;
  const Vec3 walls(w[int(Wall::XLow)] - w[int(Wall::XHigh)], w[int(Wall::YLow)] - w[int(Wall::YHigh)],
                   w[int(Wall::Bottom)] - w[int(Wall::Top)]);
  CHECK((net - walls).norm() <= 1e-12 * r.max_force * s.bed.size());
}

TEST_CASE("translating the whole bed changes nothing", "[mechanics][potential]") {
  Scene s = lattice_scene(1.15, 9);
  const PotentialResult a = evaluate_potential(s.data(), s.bed.x);
  const Vec3 shift(0.37, -0.21, 0.44);
  for (Vec3& x : s.bed.x) x += shift;
  s.container.lo += shift;
  s.container.hi += shift;
  const PotentialResult b = evaluate_potential(s.data(), s.bed.x);
  // Shifted coordinates round differently: 1e-12 relative.
  CHECK(b.energy == Approx(a.energy).epsilon(1e-12));
  for (int i = 0; i < s.bed.size(); ++i) CHECK((a.force[i] - b.force[i]).norm() <= 1e-12 * a.max_force);
}

TEST_CASE("a symmetric lattice is in equilibrium with equal punch forces", "[mechanics][potential]") {
  Scene s;
  s.bed = test::jittered_lattice(3, 1.0, 0.0, 1.0, 1.0, 1, s.container);
  s.R.assign(s.bed.size(), 0.58);
  s.P.assign(s.bed.size(), 2.0);
  const PotentialResult r = evaluate_potential(s.data(), s.bed.x);
  CHECK(r.residual_ratio < 1e-12);
  // Nine particles touch each punch with a cap of h = 0.5: F = 9 P π (R² − h²).
  const double expected = 9 * 2.0 * M_PI * (0.58 * 0.58 - 0.25);
  CHECK(r.wall_force[int(Wall::Top)] == Approx(expected).epsilon(1e-12));
  CHECK(r.wall_force[int(Wall::Bottom)] == Approx(expected).epsilon(1e-12));
}

TEST_CASE("the volume feedback is exact and vanishes where vol = Vt", "[mechanics][potential]") {
  Scene s = lattice_scene(1.2, 21);
  const PotentialResult plain = evaluate_potential(s.data(), s.bed.x);
  // Π is linear in each P̄_i with slope 4πR_i³/3 − vol Ω_i, so a difference in P̄_i gives each
  // particle's current volume exactly (up to rounding); targets equal to them are consistent.
  s.feedback.assign(s.bed.size(), 8.0);
  s.Vt.assign(s.bed.size(), 0.0);
  Scene probe = s;
  probe.feedback.clear();
  for (int i = 0; i < s.bed.size(); ++i) {
    const double dP = 1e-3;
    probe.P[i] += dP;
    const double removed = (evaluate_potential(probe.data(), probe.bed.x).energy - plain.energy) / dP;
    probe.P[i] -= dP;
    s.Vt[i] = 4.0 * M_PI * std::pow(s.R[i], 3) / 3.0 - removed;
  }
  // Consistent targets: the feedback adds nothing (rounding of the volumes: 1e-6 of the force).
  const PotentialResult consistent = evaluate_potential(s.data(), s.bed.x);
  for (int i = 0; i < s.bed.size(); ++i)
    CHECK((consistent.force[i] - plain.force[i]).norm() <= 1e-6 * plain.max_force);
  // Targets 3 % above: the feedback pushes, and its forces are still the exact gradient.
  for (double& v : s.Vt) v *= 1.03;
  const PotentialResult pushed = evaluate_potential(s.data(), s.bed.x);
  double moved = 0.0;
  for (int i = 0; i < s.bed.size(); ++i) moved = std::max(moved, (pushed.force[i] - plain.force[i]).norm());
  CHECK(moved > 1e-3 * plain.max_force);
  check_gradient(s);
}
