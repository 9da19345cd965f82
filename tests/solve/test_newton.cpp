// Newton with CHOLMOD: quadratic convergence, the shift on indefinite Hessians, variables
// without Hessian entries, symbolic reuse, and option checks.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "ets/error.h"
#include "ets/mechanics/equilibrium_objective.h"
#include "ets/solve/make_minimizer.h"
#include "ets/solve/newton.h"
#include "ets/solve/sparse_cholesky.h"
#include "../support/test_objectives.h"
#include "../support/convergence.h"
#include "../support/scenes.h"

namespace {

using ets::NewtonMinimizer;
using ets::NewtonOptions;
using ets::Termination;

Eigen::SparseMatrix<double> sparse(const Eigen::MatrixXd& d) { return d.sparseView(); }

/// E = Σ_i ¼ (x_i² − 1)² + ½ c (x_{i+1} − x_i)²: minima at x = ±1 (all equal); the Hessian
/// 3x_i² − 1 + c·(graph Laplacian) is indefinite near x = 0. Variable n−1 is "isolated" when
/// `isolated`: it does not enter E at all (a rattler).
class DoubleWell : public ets::test::ScaledObjective {
 public:
  DoubleWell(Eigen::Index n, double c, bool isolated) : n_(n), c_(c), isolated_(isolated) {}
  Eigen::Index size() const override { return n_; }
  bool hessian(const Eigen::VectorXd& x, Eigen::SparseMatrix<double>& H) override {
    const Eigen::Index m = active();
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n_, n_);
    for (Eigen::Index i = 0; i < m; ++i) d(i, i) = 3.0 * x(i) * x(i) - 1.0;
    for (Eigen::Index i = 0; i + 1 < m; ++i) {
      d(i, i) += c_;
      d(i + 1, i + 1) += c_;
      d(i, i + 1) -= c_;
      d(i + 1, i) -= c_;
    }
    H = sparse(d);
    ++hessians;
    return true;
  }
  int hessians = 0;

 protected:
  double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) override {
    g.setZero();
    double e = 0.0;
    const Eigen::Index m = active();
    for (Eigen::Index i = 0; i < m; ++i) {
      e += 0.25 * std::pow(x(i) * x(i) - 1.0, 2);
      g(i) += x(i) * (x(i) * x(i) - 1.0);
    }
    for (Eigen::Index i = 0; i + 1 < m; ++i) {
      const double t = x(i + 1) - x(i);
      e += 0.5 * c_ * t * t;
      g(i) -= c_ * t;
      g(i + 1) += c_ * t;
    }
    return e;
  }

 private:
  Eigen::Index active() const { return isolated_ ? n_ - 1 : n_; }
  Eigen::Index n_;
  double c_;
  bool isolated_;
};

std::string rejection(const NewtonOptions& o) {
  try {
    o.validate();
  } catch (const ets::InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST_CASE("CHOLMOD factorises a shifted indefinite matrix and reuses its analysis", "[newton]") {
  Eigen::MatrixXd d = Eigen::MatrixXd::Identity(6, 6) * 2.0;
  d(2, 2) = -3.0;  // smallest eigenvalue −3: needs τ > 3
  d(0, 1) = d(1, 0) = 0.5;
  ets::SparseCholesky c;
  double shift = -1.0;
  REQUIRE(c.factorize(sparse(d), 1e-3, shift));
  CHECK(shift > 3.0);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(6, 1.0, 2.0);
  const Eigen::VectorXd y = c.solve(b);
  CHECK(((d + shift * Eigen::MatrixXd::Identity(6, 6)) * y - b).norm() <= 1e-12 * b.norm());
  const double first = shift;
  d(2, 2) = -2.5;  // still indefinite: the next search starts at a tenth of the last shift
  REQUIRE(c.factorize(sparse(d), 1e-3, shift));
  CHECK(shift > 2.5);
  CHECK(shift <= first);
  d(2, 2) = 4.0;  // same pattern, now positive definite: no shift, no new analysis
  REQUIRE(c.factorize(sparse(d), 1e-3, shift));
  CHECK(shift == 0.0);
  CHECK(c.symbolic_analyses() == 1);
}

TEST_CASE("CHOLMOD solves small (simplicial) and large (supernodal) systems alike", "[newton]") {
  // The 7-point Laplacian of an m×m×m grid plus a shift that makes one eigenvalue negative:
  // m = 10 gives 1000 variables (simplicial), m = 17 gives 4913 (supernodal).
  for (const int m : {10, 17}) {
    const int n = m * m * m;
    auto id = [m](int i, int j, int k) { return (i * m + j) * m + k; };
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        for (int k = 0; k < m; ++k) {
          const int r = id(i, j, k);
          t.emplace_back(r, r, r == 0 ? -1.0 : 6.0);
          if (i + 1 < m) t.emplace_back(r, id(i + 1, j, k), -1.0), t.emplace_back(id(i + 1, j, k), r, -1.0);
          if (j + 1 < m) t.emplace_back(r, id(i, j + 1, k), -1.0), t.emplace_back(id(i, j + 1, k), r, -1.0);
          if (k + 1 < m) t.emplace_back(r, id(i, j, k + 1), -1.0), t.emplace_back(id(i, j, k + 1), r, -1.0);
        }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(t.begin(), t.end());
    ets::SparseCholesky c;
    double shift = -1.0;
    REQUIRE(c.factorize(A, 1e-2, shift));
    INFO(n << " variables, shift " << shift);
    CHECK(shift > 0.0);  // the entry −1 made A indefinite
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
    const Eigen::VectorXd y = c.solve(b);
    Eigen::SparseMatrix<double> I(n, n);
    I.setIdentity();
    // Backward stable: a residual at roundoff times the condition of a well-shifted Laplacian.
    CHECK(((A + shift * I) * y - b).norm() <= 1e-10 * b.norm());
  }
}

TEST_CASE("Newton converges quadratically from an indefinite start", "[newton]") {
  DoubleWell f(12, 0.5, false);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(12, 0.05, 0.3);  // near the saddle x = 0
  NewtonOptions o;
  o.tolerance = 1e-12;
  const auto s = NewtonMinimizer(o).minimize(f, x);
  REQUIRE(s.termination == Termination::Converged);
  CHECK(s.residual_ratio <= 1e-12);
  CHECK((x.array().abs() - 1.0).abs().maxCoeff() <= 1e-10);  // all at +1 or all at −1
  CHECK(std::abs(x.maxCoeff() - x.minCoeff()) <= 1e-10);
  CHECK(s.message.find("largest shift 0,") == std::string::npos);  // the start needed a shift
  CHECK(s.iterations <= 30);
}

TEST_CASE("Newton and the auto chain stop at the tolerance minimize_to is given", "[newton]") {
  const Eigen::VectorXd start = Eigen::VectorXd::LinSpaced(12, 0.05, 0.3);
  for (const ets::Method method : {ets::Method::Newton, ets::Method::Auto}) {
    const auto minimizer = ets::make_minimizer(method, 1e-12, 1000);
    DoubleWell f(12, 0.5, false);
    Eigen::VectorXd full = start, loose = start;
    const auto s_full = minimizer->minimize(f, full);
    const auto s_loose = minimizer->minimize_to(f, loose, 1e-2);
    INFO(s_loose.message);
    REQUIRE(s_full.termination == Termination::Converged);
    REQUIRE(s_loose.termination == Termination::Converged);
    CHECK(minimizer->tolerance() == 1e-12);
    CHECK(s_loose.residual_ratio <= 1e-2);
    CHECK(s_loose.iterations < s_full.iterations);
    CHECK(s_loose.fallbacks == 0);  // the chain's Newton stage reached it
  }
}

TEST_CASE("a variable without Hessian entries never makes Newton singular", "[newton]") {
  DoubleWell f(8, 1.0, true);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(8, 1.3);
  x(7) = 0.42;  // the isolated variable: no force, so it must not move
  NewtonOptions o;
  o.tolerance = 1e-12;
  const auto s = NewtonMinimizer(o).minimize(f, x);
  REQUIRE(s.termination == Termination::Converged);
  CHECK(x(7) == 0.42);
  CHECK(x.head(7).isApprox(Eigen::VectorXd::Ones(7), 1e-10));
}

TEST_CASE("Newton without a Hessian fails with a clear status", "[newton]") {
  ets::test::Quadratic q(5, 10.0);  // provides no hessian()
  Eigen::VectorXd x = Eigen::VectorXd::Zero(5);
  const auto s = NewtonMinimizer().minimize(q, x);
  CHECK(s.termination == Termination::Failed);
  CHECK(s.message.find("no Hessian") != std::string::npos);
}

TEST_CASE("Newton options are validated", "[newton]") {
  NewtonOptions o;
  CHECK(rejection(o) == "accepted");
  o.max_step = 0.0;
  CHECK(rejection(o).find("solver.newton.max_step") != std::string::npos);
  o = NewtonOptions{};
  o.armijo = 0.7;
  CHECK(rejection(o).find("solver.newton.armijo") != std::string::npos);
}

TEST_CASE("Newton converges quadratically on the Hessian of a compressed bed", "[newton]") {
  // A jittered 3×3×3 lattice with impinged caps (R = 1.1 R0) and frozen P̄: the minimum of Π is
  // a nearby equilibrium. The last steps must square the residual (up to a constant).
  ets::test::Scene s = ets::test::lattice_scene(1.1, 41);
  const ets::PotentialData data = s.data();
  ets::EquilibriumObjective f(data, s.bed.x, 1.0, 1.0);
  Eigen::VectorXd u = f.to_scaled(s.bed.x);
  NewtonOptions o;
  o.tolerance = 1e-12;
  const auto r = NewtonMinimizer(o).minimize(f, u);
  REQUIRE(r.termination == Termination::Converged);
  const std::vector<double>& h = r.residual_history;
  std::ostringstream sequence;
  for (double v : h) sequence << v << " ";
  INFO("residual sequence: " << sequence.str());
  REQUIRE(h.size() >= 3);
  CHECK(h.back() <= 1e-12);
  // Quadratic: r_{k+1} <= C r_k² over the last two steps above kQuadraticFloor, with C = 100 (the
  // residual is a ratio of O(1) forces; a linear rate would need r_{k+1}/r_k fixed).
  CHECK(ets::test::quadratic_tail(h, 100.0));
}
