// The Hessian K = ∂²Π/∂x² against central differences of the exact forces: caps (closed
// form), impinged and filled balls (local differences), the die, and the volume feedback,
// exact and bounded on the contacts' pattern.
#include <catch2/catch.hpp>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "ets/mechanics/stiffness.h"
#include "support/scenes.h"

using namespace ets;
using test::Scene;

namespace {

// Columns of −∂f/∂x by central differences of the whole force vector (step 1e-6 on O(1)
// coordinates: error ~1e-10 of the largest entry). K must match them to 1e-5 of its largest
// entry: that bounds both the closed form and the local differences (which use a step of
// 1e-6·R and agree with these to ~1e-9).
void check_stiffness(const Scene& s, int expect_differenced_at_least) {
  constexpr double kStep = 1e-6, kRelative = 1e-5;
  const StiffnessResult k = stiffness_matrix(s.data(), s.bed.x);
  REQUIRE(k.valid);
  CHECK(k.differenced >= expect_differenced_at_least);
  const Eigen::MatrixXd K(k.K);
  const double kmax = K.cwiseAbs().maxCoeff();
  REQUIRE(kmax > 0.0);
  const int n = s.bed.size();
  double worst = 0.0;
  for (int j = 0; j < n; ++j)
    for (int a = 0; a < 3; ++a) {
      std::vector<Vec3> xp = s.bed.x, xm = s.bed.x;
      xp[j][a] += kStep;
      xm[j][a] -= kStep;
      const PotentialResult fp = evaluate_potential(s.data(), xp), fm = evaluate_potential(s.data(), xm);
      REQUIRE((fp.valid && fm.valid));
      for (int i = 0; i < n; ++i)
        for (int b = 0; b < 3; ++b) {
          const double fd = -(fp.force[i][b] - fm.force[i][b]) / (2 * kStep);
          worst = std::max(worst, std::abs(fd - K(3 * i + b, 3 * j + a)));
        }
    }
  CHECK(worst <= kRelative * kmax);
  CHECK((K - K.transpose()).cwiseAbs().maxCoeff() == 0.0);
}

}  // namespace

TEST_CASE("the Hessian of the cap path is closed form and exact", "[mechanics][stiffness]") {
  const Scene s = test::lattice_scene(0.9, 17);
  const StiffnessResult k = stiffness_matrix(s.data(), s.bed.x);
  CHECK(k.differenced == 0);
  check_stiffness(s, 0);
}

TEST_CASE("the Hessian of impinged and filled balls matches differences", "[mechanics][stiffness]") {
  for (double grow : {1.2, 1.8}) {
    INFO("grow = " << grow);
    check_stiffness(test::lattice_scene(grow, 17), 1);
  }
}

TEST_CASE("the Hessian in the die includes the turning tangent plane", "[mechanics][stiffness]") {
  for (double grow : {1.4, 2.5}) {  // caps on the die wall, then impinged
    INFO("grow = " << grow);
    check_stiffness(test::die_scene(grow), 0);
  }
}

TEST_CASE("the Hessian includes the volume feedback", "[mechanics][stiffness]") {
  for (double grow : {0.95, 1.2}) {  // closed form, then differenced
    INFO("grow = " << grow);
    Scene s = test::lattice_scene(grow, 23);
    s.feedback.assign(s.bed.size(), 8.0);
    for (int i = 0; i < s.bed.size(); ++i) s.Vt.push_back(4.0 * M_PI * std::pow(s.R[i], 3) / 3.0 * 0.8);
    check_stiffness(s, 0);
  }
}

TEST_CASE("the bounded feedback lies above the Hessian, on the pattern of the contacts",
          "[mechanics][stiffness]") {
  for (double grow : {0.95, 1.2}) {  // closed form, then differenced
    INFO("grow = " << grow);
    Scene s = test::lattice_scene(grow, 23);
    const Eigen::MatrixXd K0(stiffness_matrix(s.data(), s.bed.x).K);  // without the feedback
    s.feedback.assign(s.bed.size(), 8.0);
    for (int i = 0; i < s.bed.size(); ++i) s.Vt.push_back(4.0 * M_PI * std::pow(s.R[i], 3) / 3.0 * 0.8);
    const StiffnessResult exact = stiffness_matrix(s.data(), s.bed.x);
    const StiffnessResult bounded = stiffness_matrix(s.data(), s.bed.x, FeedbackCoupling::bounded);
    REQUIRE((exact.valid && bounded.valid));
    CHECK(bounded.differenced == exact.differenced);
    const Eigen::MatrixXd K(exact.K), M(bounded.K);
    CHECK((M - M.transpose()).cwiseAbs().maxCoeff() == 0.0);
    // The exact feedback couples partners that share no contact; the bounded one does not:
    // every nonzero 3×3 block of M is one of the Hessian without the feedback.
    CHECK(bounded.K.nonZeros() < exact.K.nonZeros());
    const int n = s.bed.size();
    int outside = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (M.block<3, 3>(3 * i, 3 * j).cwiseAbs().maxCoeff() > 0.0 &&
            K0.block<3, 3>(3 * i, 3 * j).cwiseAbs().maxCoeff() == 0.0)
          ++outside;
    CHECK(outside == 0);
    // M − K is positive semidefinite, and not zero. Tolerance: the differenced blocks of K and
    // M come from different differences (with the feedback, and at the frozen P_eff plus its
    // closed form); on the cap path M − K's least eigenvalue is −2e-17 of the largest entry,
    // with differences +1.3e-8 (its null space, rigid motions among them, to the differences'
    // error), so −1e-7 bounds that error tenfold. Its largest: 0.02 and 0.39 of that entry.
    const double kmax = K.cwiseAbs().maxCoeff();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M - K);
    CHECK(eig.eigenvalues().minCoeff() >= -1e-7 * kmax);
    CHECK(eig.eigenvalues().maxCoeff() >= 1e-3 * kmax);
  }
}
