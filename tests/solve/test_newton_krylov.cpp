// Newton–Krylov on a small nonlinear system with a known root: convergence (quadratic at the
// end), the step cap and line search from far, points where the residual cannot be evaluated,
// the order of its calls to the system, a kept preconditioner, and a caller's stop.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "ets/solve/newton_krylov.h"

using namespace ets;

namespace {

// G(z) = b − (A z + z³) with A symmetric positive definite and z³ componentwise: J = A + 3 z²,
// whose root z* = 1 is set through b. The preconditioner is A alone (the linear part).
struct Cubic {
  static constexpr int n = 6;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::LLT<Eigen::MatrixXd> llt;
  std::vector<std::string> calls;
  double z_max = 1e300;  // the residual fails above it
  bool exact_preconditioner = false;  // prepare factorises J(z) = A + 3 z² instead of keeping A

  Cubic() {
    A = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      A(i, i) = 2.0 + 0.1 * i;
      if (i + 1 < n) A(i, i + 1) = A(i + 1, i) = -0.5;
    }
    const Eigen::VectorXd root = Eigen::VectorXd::Ones(n);
    b = A * root + root.array().cube().matrix();
    llt.compute(A);
  }

  NewtonKrylovProblem problem(double target) {
    NewtonKrylovProblem p;
    p.residual = [this](const Eigen::VectorXd& z, Eigen::VectorXd& G) {
      calls.push_back("residual");
      if (z.maxCoeff() > z_max) return false;
      G = b - (A * z + z.array().cube().matrix());
      return true;
    };
    p.check = [this, target](const Eigen::VectorXd&, const Eigen::VectorXd& G) {
      calls.push_back("check");
      return G.lpNorm<Eigen::Infinity>() <= target;
    };
    p.prepare = [this](const Eigen::VectorXd& z) {
      calls.push_back("prepare");
      if (exact_preconditioner)
        llt.compute(A + Eigen::MatrixXd(z.array().square().matrix().asDiagonal()) * 3.0);
      return true;
    };
    p.precondition = [this](const Eigen::VectorXd& v) { return Eigen::VectorXd(llt.solve(v)); };
    return p;
  }
};

// From z = 0.5 the Newton steps are below 1: a cap of 1 never acts.
NewtonKrylovOptions uncapped() {
  NewtonKrylovOptions o;
  o.max_steps = 20;
  o.max_step = 1.0;
  return o;
}

}  // namespace

TEST_CASE("Newton–Krylov converges to the root of a cubic system, quadratically at the end",
          "[solve][newton_krylov]") {
  Cubic c;
  Eigen::VectorXd z = Eigen::VectorXd::Constant(Cubic::n, 0.5);
  NewtonKrylovOptions o = uncapped();
  o.krylov_tolerance = 1e-10;
  const NewtonKrylovResult r = newton_krylov(c.problem(1e-11), z, o);
  INFO(r.message);
  REQUIRE(r.converged);
  CHECK((z - Eigen::VectorXd::Ones(Cubic::n)).lpNorm<Eigen::Infinity>() <= 1e-10);
  // Each of the last two steps shrinks ‖G‖ at least 100-fold (the forward difference, 1e-7,
  // limits the last one to ~1e-7 relative: still far below 1e-2).
  const std::size_t k = r.norms.size();
  REQUIRE(k >= 3);
  CHECK(r.norms[k - 1] <= 1e-2 * r.norms[k - 2]);
  CHECK(r.norms[k - 2] <= 1e-2 * r.norms[k - 3]);
}

TEST_CASE("Newton–Krylov caps its steps and backs off where the residual cannot be evaluated",
          "[solve][newton_krylov]") {
  Cubic c;
  // From 10 the Newton step towards 1 is about −6.5: capped at 0.5 per step it takes many
  // steps, and every accepted point stays in the valid region.
  Eigen::VectorXd z = Eigen::VectorXd::Constant(Cubic::n, 10.0);
  c.z_max = 10.0 + 1e-12;
  NewtonKrylovOptions o;
  o.max_steps = 60;
  o.max_step = 0.5;
  const NewtonKrylovResult capped = newton_krylov(c.problem(1e-10), z, o);
  INFO(capped.message);
  REQUIRE(capped.converged);
  CHECK(capped.steps >= 18);  // 9 units at 0.5 per step at best
  CHECK(z.maxCoeff() <= 1.0 + 1e-9);
  // ‖G‖ falls at every accepted step (Armijo).
  for (std::size_t i = 1; i < capped.norms.size(); ++i) CHECK(capped.norms[i] < capped.norms[i - 1]);

  // A start in the invalid region is reported, with no step taken.
  Cubic d;
  d.z_max = 0.0;
  Eigen::VectorXd w = Eigen::VectorXd::Constant(Cubic::n, 0.5);
  const NewtonKrylovResult invalid = newton_krylov(d.problem(1e-10), w, NewtonKrylovOptions{});
  CHECK_FALSE(invalid.converged);
  CHECK(invalid.steps == 0);
  CHECK(invalid.message == "no valid point at the start");

  // Too few steps: reported as such.
  Cubic e;
  Eigen::VectorXd v = Eigen::VectorXd::Constant(Cubic::n, 10.0);
  o.max_steps = 3;
  const NewtonKrylovResult short_run = newton_krylov(e.problem(1e-10), v, o);
  CHECK_FALSE(short_run.converged);
  CHECK(short_run.steps == 3);
  CHECK(short_run.message == "3 Newton steps");
}

TEST_CASE("Newton–Krylov checks each accepted point, then prepares there, before evaluating again",
          "[solve][newton_krylov]") {
  Cubic c;
  Eigen::VectorXd z = Eigen::VectorXd::Constant(Cubic::n, 0.5);
  const NewtonKrylovResult r = newton_krylov(c.problem(1e-9), z, uncapped());
  REQUIRE(r.converged);
  const std::vector<std::string>& s = c.calls;
  REQUIRE(s.size() >= 3);
  CHECK(s[0] == "residual");
  CHECK(s[1] == "check");
  CHECK(s.back() == "check");
  int checks = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != "check") continue;
    ++checks;
    REQUIRE(i > 0);
    CHECK(s[i - 1] == "residual");  // right after the accepted point's evaluation
    if (i + 1 < s.size()) CHECK(s[i + 1] == "prepare");
  }
  CHECK(checks == r.steps + 1);
  CHECK(r.evaluations == static_cast<int>(std::count(s.begin(), s.end(), "residual")));
}

TEST_CASE("Newton–Krylov keeps its preconditioner while GMRES reaches its tolerance with it",
          "[solve][newton_krylov]") {
  // 20 Krylov vectors on 6 unknowns: GMRES solves every step exactly whatever M is, so the
  // first preconditioner serves every step.
  Cubic kept;
  Eigen::VectorXd z = Eigen::VectorXd::Constant(Cubic::n, 0.5);
  NewtonKrylovOptions o = uncapped();
  o.reuse_preconditioner = true;
  const NewtonKrylovResult r = newton_krylov(kept.problem(1e-9), z, o);
  INFO(r.message);
  REQUIRE(r.converged);
  CHECK(r.steps >= 3);
  CHECK(r.preparations == 1);
  CHECK(std::count(kept.calls.begin(), kept.calls.end(), "prepare") == 1);
  CHECK((z - Eigen::VectorXd::Ones(Cubic::n)).lpNorm<Eigen::Infinity>() <= 1e-8);

  // Without reuse, one preconditioner per step: the same root.
  Cubic fresh;
  Eigen::VectorXd w = Eigen::VectorXd::Constant(Cubic::n, 0.5);
  const NewtonKrylovResult f = newton_krylov(fresh.problem(1e-9), w, uncapped());
  REQUIRE(f.converged);
  CHECK(f.preparations == f.steps);
  CHECK((w - z).lpNorm<Eigen::Infinity>() <= 1e-8);

  // One Krylov vector with M = J at the point it was built: exact there (to the difference
  // step), short of the tolerance once J has moved far enough. Steps far from the root
  // rebuild M where they stand and solve again; the last, where z (and so J) barely moves,
  // may keep it. It converges as a fresh preconditioner at every step does.
  Cubic one;
  one.exact_preconditioner = true;
  Eigen::VectorXd v = Eigen::VectorXd::Constant(Cubic::n, 0.5);
  o.krylov_vectors = 1;
  const NewtonKrylovResult rebuilt = newton_krylov(one.problem(1e-9), v, o);
  INFO(rebuilt.message);
  REQUIRE(rebuilt.converged);
  CHECK(rebuilt.steps >= 3);
  CHECK(rebuilt.preparations >= 2);  // the kept M fell short at least once
  CHECK(rebuilt.preparations <= rebuilt.steps);
  // `preparations` counts the calls of prepare.
  CHECK(std::count(one.calls.begin(), one.calls.end(), "prepare") == rebuilt.preparations);
  CHECK((v - Eigen::VectorXd::Ones(Cubic::n)).lpNorm<Eigen::Infinity>() <= 1e-8);
}

TEST_CASE("Newton–Krylov stops before a step when its caller asks, at its last accepted point",
          "[solve][newton_krylov]") {
  // Unstopped, the cubic from 0.5 takes at least 3 steps (above). Asked before every step,
  // the caller lets two run and stops the third before its prepare.
  Cubic c;
  NewtonKrylovProblem p = c.problem(1e-9);
  int asked = 0;
  p.stop = [&] { return ++asked > 2; };
  Eigen::VectorXd z = Eigen::VectorXd::Constant(Cubic::n, 0.5);
  const NewtonKrylovResult r = newton_krylov(p, z, uncapped());
  CHECK_FALSE(r.converged);
  CHECK(r.message == "stopped by the caller before step 3");
  CHECK(r.steps == 2);
  CHECK(asked == 3);
  CHECK(std::count(c.calls.begin(), c.calls.end(), "prepare") == 2);
  // The point it returns is the second accepted one: that of a solve of two steps at most.
  Cubic two;
  Eigen::VectorXd w = Eigen::VectorXd::Constant(Cubic::n, 0.5);
  NewtonKrylovOptions o = uncapped();
  o.max_steps = 2;
  const NewtonKrylovResult t = newton_krylov(two.problem(1e-9), w, o);
  REQUIRE(t.message == "2 Newton steps");
  CHECK(z == w);
  CHECK(r.norms == t.norms);
}
