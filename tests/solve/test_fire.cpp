// FIRE 2.0 on objectives with known minimisers; its statuses, displacement limit and option checks.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "ets/error.h"
#include "ets/solve/fire.h"
#include "../support/test_objectives.h"

namespace {

using Catch::Matchers::Contains;
using ets::FireMinimizer;
using ets::FireOptions;
using ets::Termination;

FireOptions tight() {
  FireOptions o;
  o.tolerance = 1e-8;
  return o;
}

std::string rejection(const FireOptions& o) {
  try {
    o.validate();
  } catch (const ets::InputError& e) {
    CHECK(e.file() == "solver");
    return e.what();
  }
  return "accepted";
}

/// Records the largest per-coordinate change between consecutive evaluation points.
class StepRecorder : public ets::Objective {
 public:
  explicit StepRecorder(ets::Objective& inner) : inner_(inner) {}
  Eigen::Index size() const override { return inner_.size(); }
  ets::Evaluation evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    if (previous_.size() == x.size())
      largest_ = std::max(largest_, (x - previous_).lpNorm<Eigen::Infinity>());
    previous_ = x;
    return inner_.evaluate(x, gradient);
  }
  double largest() const { return largest_; }

 private:
  ets::Objective& inner_;
  Eigen::VectorXd previous_;
  double largest_ = 0.0;
};

/// E = ½·k·x² in one variable with k = 1e8: with dt fixed at 0.1 every step overshoots.
class Stiff1D : public ets::test::ScaledObjective {
 public:
  Eigen::Index size() const override { return 1; }

 protected:
  double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    gradient = 1e8 * x;
    return 0.5 * 1e8 * x.squaredNorm();
  }
};

}  // namespace

TEST_CASE("FIRE converges on an ill-conditioned quadratic to its minimiser", "[fire]") {
  ets::test::Quadratic q(30, 1e3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(30);
  const auto s = FireMinimizer(tight()).minimize(q, x);

  REQUIRE(s.termination == Termination::Converged);
  CHECK(s.converged());
  CHECK(s.residual_ratio <= 1e-8);
  Eigen::VectorXd g(30);
  CHECK(q.evaluate(x, g).residual_ratio == Approx(s.residual_ratio));
  // |x − x*|₂ <= |g|₂ / λ_min <= √n·max|g_i| / λ_min, with F̄ = 1.
  CHECK((x - q.minimiser()).lpNorm<Eigen::Infinity>() <=
        std::sqrt(30.0) * 1e-8 / q.smallest_eigenvalue());
  CHECK(s.iterations > 0);
  CHECK(s.iterations < tight().max_iterations);
  CHECK(s.evaluations > s.iterations);
}

TEST_CASE("FIRE finds the minimum of the Rosenbrock function", "[fire]") {
  for (const Eigen::Index n : {Eigen::Index(2), Eigen::Index(10)}) {
    ets::test::Rosenbrock r(n);
    Eigen::VectorXd x = r.start();
    const auto s = FireMinimizer(tight()).minimize(r, x);
    INFO("n = " << n << ": " << s.message);
    REQUIRE(s.termination == Termination::Converged);
    CHECK(s.residual_ratio <= 1e-8);
    CHECK((x.array() - 1.0).abs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("FIRE reports MaxIterations when the budget is too small", "[fire]") {
  ets::test::Quadratic q(30, 1e3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(30);
  Eigen::VectorXd g(30);
  const double start_energy = q.evaluate(x, g).energy;
  FireOptions o = tight();
  o.max_iterations = 10;
  const auto s = FireMinimizer(o).minimize(q, x);

  CHECK(s.termination == Termination::MaxIterations);
  CHECK_FALSE(s.converged());
  CHECK(s.iterations <= 10);
  CHECK(s.residual_ratio > 1e-8);
  CHECK(x.allFinite());
  CHECK(s.energy < start_energy);
  CHECK(q.evaluate(x, g).energy == Approx(s.energy));
}

TEST_CASE("FIRE reports NonFinite for NaN and returns the last finite point", "[fire]") {
  SECTION("NaN at the start point") {
    ets::test::NanAfter f(5, 0);
    Eigen::VectorXd x = Eigen::VectorXd::Ones(5);
    const auto s = FireMinimizer(tight()).minimize(f, x);
    CHECK(s.termination == Termination::NonFinite);
    CHECK(x == Eigen::VectorXd::Ones(5));
    CHECK(s.evaluations == 1);
  }
  SECTION("NaN after ten finite evaluations") {
    ets::test::NanAfter f(5, 10);
    Eigen::VectorXd x = Eigen::VectorXd::Ones(5);
    const auto s = FireMinimizer(tight()).minimize(f, x);
    CHECK(s.termination == Termination::NonFinite);
    CHECK_FALSE(s.converged());
    CHECK(x.allFinite());
    CHECK(std::isfinite(s.energy));
    CHECK(s.energy == Approx(0.5 * x.squaredNorm()));
    CHECK(s.evaluations <= 11);
  }
}

TEST_CASE("FIRE returns at once when the start point is converged", "[fire]") {
  ets::test::Quadratic q(30, 1e3);
  Eigen::VectorXd x = q.minimiser();
  const auto s = FireMinimizer(tight()).minimize(q, x);
  CHECK(s.termination == Termination::Converged);
  CHECK(s.iterations == 0);
  CHECK(x == q.minimiser());
}

TEST_CASE("FIRE limits the displacement per step", "[fire]") {
  ets::test::Rosenbrock r(10);
  StepRecorder recorder(r);
  Eigen::VectorXd x = r.start();
  FireOptions o = tight();
  o.max_step = 0.05;
  const auto s = FireMinimizer(o).minimize(recorder, x);
  CHECK(s.termination == Termination::Converged);
  // One integration step moves at most max_step; a reset adds a retreat of at most max_step/2.
  CHECK(recorder.largest() <= 1.5 * o.max_step * (1.0 + 1e-12));
  CHECK(recorder.largest() > 0.5 * o.max_step);
}

TEST_CASE("FIRE reports Stalled after max_uphill consecutive uphill steps", "[fire]") {
  Stiff1D f;
  Eigen::VectorXd x = Eigen::VectorXd::Ones(1);
  FireOptions o = tight();
  o.dt_initial = o.dt_min = o.dt_max = 0.1;
  o.max_uphill = 50;
  const auto s = FireMinimizer(o).minimize(f, x);
  CHECK(s.termination == Termination::Stalled);
  CHECK(s.iterations < o.max_iterations);
  CHECK(x.allFinite());
}

TEST_CASE("FireOptions::validate names the bad field and its range", "[fire]") {
  CHECK(rejection(FireOptions{}) == "accepted");

  FireOptions o;
  o.f_dec = 1.5;
  CHECK_THAT(rejection(o), Contains("solver.fire.f_dec") && Contains("(0, 1)"));

  o = FireOptions{};
  o.dt_initial = 2.0 * o.dt_max;
  CHECK_THAT(rejection(o), Contains("solver.fire.dt_initial") && Contains("dt_max"));

  o = FireOptions{};
  o.n_delay = -1;
  CHECK_THAT(rejection(o), Contains("solver.fire.n_delay") && Contains(">= 0"));

  o = FireOptions{};
  o.alpha0 = 0.0;
  CHECK_THAT(rejection(o), Contains("solver.fire.alpha0"));

  o = FireOptions{};
  o.max_step = 0.0;
  CHECK_THAT(rejection(o), Contains("solver.fire.max_step"));

  o = FireOptions{};
  o.tolerance = -1e-6;
  CHECK_THAT(rejection(o), Contains("solver.fire.tolerance") && Contains("> 0"));

  o = FireOptions{};
  o.f_inc = 1.0;
  CHECK_THAT(rejection(o), Contains("solver.fire.f_inc"));

  o = FireOptions{};
  o.max_iterations = 0;
  CHECK_THROWS_AS(FireMinimizer(o), ets::InputError);
}
