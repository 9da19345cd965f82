// GMRES against a dense LU solve: convergence, right preconditioning, the residual it reports,
// and an operator that fails part-way.
#include <catch2/catch.hpp>

#include <random>

#include <Eigen/Dense>

#include "ets/solve/gmres.h"

namespace {

// A nonsymmetric, well-conditioned matrix: diagonal 4..6 plus a random part of norm ~1.
Eigen::MatrixXd nonsymmetric(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = u(rng) / std::sqrt(static_cast<double>(n));
  for (int i = 0; i < n; ++i) A(i, i) += 5.0 + u(rng);
  return A;
}

Eigen::VectorXd random_vector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

}  // namespace

TEST_CASE("GMRES solves a nonsymmetric system and reports its true residual", "[solve][gmres]") {
  const int n = 30;
  const Eigen::MatrixXd A = nonsymmetric(n, 1);
  const Eigen::VectorXd b = random_vector(n, 2);
  const Eigen::VectorXd exact = A.partialPivLu().solve(b);
  int applications = 0;
  auto apply = [&](const Eigen::VectorXd& v, Eigen::VectorXd& w) {
    ++applications;
    w = A * v;
    return true;
  };
  auto identity = [](const Eigen::VectorXd& v) { return v; };

  ets::GmresOptions o;
  o.max_iterations = n;
  o.tolerance = 1e-12;
  const ets::GmresResult r = ets::gmres(apply, identity, b, o);
  REQUIRE(r.ok);
  CHECK(r.iterations == applications);
  CHECK(r.iterations < n);  // the spectrum clusters near 5: far fewer than n vectors
  CHECK(r.relative_residual <= 1e-12);
  // The Givens recurrence is the true residual up to roundoff (κ(A) ~ 2, n = 30).
  const double actual = (b - A * r.y).norm() / b.norm();
  CHECK(actual <= 1e-11);
  CHECK((r.y - exact).norm() <= 1e-10 * exact.norm());

  SECTION("a looser tolerance stops earlier, still with its true residual") {
    o.tolerance = 1e-3;
    const ets::GmresResult loose = ets::gmres(apply, identity, b, o);
    CHECK(loose.iterations < r.iterations);
    CHECK(loose.relative_residual <= 1e-3);
    CHECK((b - A * loose.y).norm() / b.norm() == Approx(loose.relative_residual).epsilon(1e-6));
  }
}

TEST_CASE("GMRES with the exact inverse as preconditioner needs one vector", "[solve][gmres]") {
  const int n = 20;
  const Eigen::MatrixXd A = nonsymmetric(n, 3);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
  const Eigen::VectorXd b = random_vector(n, 4);
  auto apply = [&](const Eigen::VectorXd& v, Eigen::VectorXd& w) {
    w = A * v;
    return true;
  };
  auto inverse = [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(lu.solve(v)); };
  const ets::GmresResult r = ets::gmres(apply, inverse, b, {});
  REQUIRE(r.ok);
  CHECK(r.iterations == 1);
  CHECK((b - A * r.y).norm() <= 1e-12 * b.norm());
}

TEST_CASE("GMRES keeps the last good solution when the operator fails", "[solve][gmres]") {
  const int n = 25;
  const Eigen::MatrixXd A = nonsymmetric(n, 5);
  const Eigen::VectorXd b = random_vector(n, 6);
  int applications = 0;
  auto failing = [&](const Eigen::VectorXd& v, Eigen::VectorXd& w) {
    if (++applications == 4) return false;
    w = A * v;
    return true;
  };
  auto identity = [](const Eigen::VectorXd& v) { return v; };
  ets::GmresOptions o;
  o.tolerance = 1e-14;
  const ets::GmresResult r = ets::gmres(failing, identity, b, o);
  CHECK_FALSE(r.ok);
  CHECK(r.iterations == 3);
  // y is the minimiser over the three good vectors, and its residual is the one reported.
  CHECK(r.relative_residual < 1.0);
  CHECK((b - A * r.y).norm() / b.norm() == Approx(r.relative_residual).epsilon(1e-6));

  SECTION("a zero right-hand side gives zero at once") {
    const ets::GmresResult z = ets::gmres(failing, identity, Eigen::VectorXd::Zero(n), o);
    CHECK(z.ok);
    CHECK(z.iterations == 0);
    CHECK(z.y.norm() == 0.0);
  }
}
