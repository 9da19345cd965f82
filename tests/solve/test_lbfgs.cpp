// L-BFGS (NLopt) with ETS's residual stop: convergence, status mapping, non-finite handling,
// option checks, and agreement with FIRE.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "ets/error.h"
#include "ets/solve/fire.h"
#include "ets/solve/lbfgs.h"
#include "../support/test_objectives.h"

namespace {

using Catch::Matchers::Contains;
using ets::LbfgsMinimizer;
using ets::LbfgsOptions;
using ets::Termination;

LbfgsOptions tight() {
  LbfgsOptions o;
  o.tolerance = 1e-8;
  return o;
}

std::string rejection(const LbfgsOptions& o) {
  try {
    o.validate();
  } catch (const ets::InputError& e) {
    CHECK(e.file() == "solver");
    return e.what();
  }
  return "accepted";
}

/// Throws from the third evaluation on.
class Throwing : public ets::test::ScaledObjective {
 public:
  Eigen::Index size() const override { return 3; }

 protected:
  double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    if (++calls_ > 2) throw std::domain_error("objective broke");
    gradient = 2.0 * x;
    return x.squaredNorm();
  }

 private:
  int calls_ = 0;
};

}  // namespace

TEST_CASE("L-BFGS converges on an ill-conditioned quadratic to its minimiser", "[lbfgs]") {
  ets::test::Quadratic q(30, 1e3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(30);
  const auto s = LbfgsMinimizer(tight()).minimize(q, x);

  REQUIRE(s.termination == Termination::Converged);
  CHECK(s.residual_ratio <= 1e-8);
  Eigen::VectorXd g(30);
  CHECK(q.evaluate(x, g).residual_ratio == Approx(s.residual_ratio));
  // |x − x*|₂ <= |g|₂ / λ_min <= √n·max|g_i| / λ_min, with F̄ = 1.
  CHECK((x - q.minimiser()).lpNorm<Eigen::Infinity>() <=
        std::sqrt(30.0) * 1e-8 / q.smallest_eigenvalue());
  CHECK(s.iterations > 0);
  CHECK(s.iterations <= s.evaluations);
  CHECK(s.evaluations <= tight().max_evaluations);
}

TEST_CASE("L-BFGS finds the minimum of the Rosenbrock function", "[lbfgs]") {
  for (const Eigen::Index n : {Eigen::Index(2), Eigen::Index(10)}) {
    ets::test::Rosenbrock r(n);
    Eigen::VectorXd x = r.start();
    const auto s = LbfgsMinimizer(tight()).minimize(r, x);
    INFO("n = " << n << ": " << s.message);
    REQUIRE(s.termination == Termination::Converged);
    CHECK(s.residual_ratio <= 1e-8);
    CHECK((x.array() - 1.0).abs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("L-BFGS stops on the residual relative to the start forces", "[lbfgs]") {
  ets::test::Rosenbrock r(2);
  Eigen::VectorXd x = r.start();
  r.use_start_scale(x);
  const auto s = LbfgsMinimizer(tight()).minimize(r, x);
  REQUIRE(s.termination == Termination::Converged);
  Eigen::VectorXd g(2);
  r.evaluate(x, g);
  CHECK(g.lpNorm<Eigen::Infinity>() <= 1e-8 * r.force_scale());
}

TEST_CASE("L-BFGS reports MaxIterations when the evaluation budget is spent", "[lbfgs]") {
  ets::test::Quadratic q(30, 1e3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(30);
  LbfgsOptions o = tight();
  o.max_evaluations = 5;
  const auto s = LbfgsMinimizer(o).minimize(q, x);
  CHECK(s.termination == Termination::MaxIterations);
  CHECK(s.evaluations <= 5);
  CHECK(s.residual_ratio > 1e-8);
  Eigen::VectorXd g(30);
  CHECK(q.evaluate(x, g).residual_ratio == Approx(s.residual_ratio));
}

TEST_CASE("L-BFGS reports NonFinite when no finite progress is possible", "[lbfgs]") {
  SECTION("NaN at the start point") {
    ets::test::NanAfter f(5, 0);
    Eigen::VectorXd x = Eigen::VectorXd::Ones(5);
    const auto s = LbfgsMinimizer(tight()).minimize(f, x);
    CHECK(s.termination == Termination::NonFinite);
    CHECK(x == Eigen::VectorXd::Ones(5));
    CHECK(s.evaluations == 1);
  }
  SECTION("NaN everywhere but the start point") {
    ets::test::NanAfter f(5, 1);
    Eigen::VectorXd x = Eigen::VectorXd::Ones(5);
    const auto s = LbfgsMinimizer(tight()).minimize(f, x);
    CHECK(s.termination == Termination::NonFinite);
    CHECK_FALSE(s.converged());
    CHECK(x == Eigen::VectorXd::Ones(5));
    CHECK(s.energy == Approx(2.5));
    CHECK(s.evaluations < tight().max_evaluations);
  }
}

TEST_CASE("L-BFGS backtracks out of a region where the objective is NaN", "[lbfgs]") {
  ets::test::NanOutside f(10, 0.5);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(10, 3.0);
  const auto s = LbfgsMinimizer(tight()).minimize(f, x);
  REQUIRE(s.termination == Termination::Converged);
  CHECK((x.array() - f.centre()).abs().maxCoeff() < 1e-7);
}

TEST_CASE("L-BFGS lets an exception of the objective through", "[lbfgs]") {
  Throwing f;
  Eigen::VectorXd x = Eigen::VectorXd::Ones(3);
  CHECK_THROWS_WITH(LbfgsMinimizer(tight()).minimize(f, x), "objective broke");
}

TEST_CASE("LbfgsOptions::validate names the bad field and its range", "[lbfgs]") {
  CHECK(rejection(LbfgsOptions{}) == "accepted");

  LbfgsOptions o;
  o.tolerance = 0.0;
  CHECK_THAT(rejection(o), Contains("solver.lbfgs.tolerance") && Contains("> 0"));

  o = LbfgsOptions{};
  o.max_evaluations = 0;
  CHECK_THAT(rejection(o), Contains("solver.lbfgs.max_evaluations") && Contains(">= 1"));

  o = LbfgsOptions{};
  o.memory = 0;
  CHECK_THAT(rejection(o), Contains("solver.lbfgs.memory") && Contains(">= 1"));

  CHECK_THROWS_AS(LbfgsMinimizer(o), ets::InputError);
}

TEST_CASE("FIRE and L-BFGS agree on the minimiser", "[lbfgs][fire]") {
  ets::FireOptions fire_options;
  fire_options.tolerance = 1e-8;
  const ets::FireMinimizer fire(fire_options);
  const LbfgsMinimizer lbfgs(tight());

  SECTION("quadratic") {
    ets::test::Quadratic q(30, 1e3);
    Eigen::VectorXd a = Eigen::VectorXd::Zero(30);
    Eigen::VectorXd b = a;
    REQUIRE(fire.minimize(q, a).converged());
    REQUIRE(lbfgs.minimize(q, b).converged());
    CHECK((a - b).lpNorm<Eigen::Infinity>() < 1e-6);
  }
  SECTION("Rosenbrock, n = 10") {
    ets::test::Rosenbrock r(10);
    Eigen::VectorXd a = r.start();
    Eigen::VectorXd b = a;
    REQUIRE(fire.minimize(r, a).converged());
    REQUIRE(lbfgs.minimize(r, b).converged());
    CHECK((a - b).lpNorm<Eigen::Infinity>() < 1e-6);
  }
}

TEST_CASE("FIRE and L-BFGS minimize_to stop at the tolerance given, minimize at the options'",
          "[lbfgs][fire]") {
  ets::FireOptions fire_options;
  fire_options.tolerance = 1e-8;
  const ets::FireMinimizer fire(fire_options);
  const LbfgsMinimizer lbfgs(tight());
  for (const ets::Minimizer* m : {static_cast<const ets::Minimizer*>(&fire),
                                  static_cast<const ets::Minimizer*>(&lbfgs)}) {
    ets::test::Quadratic q(30, 1e3);
    Eigen::VectorXd full = Eigen::VectorXd::Zero(30), loose = full, same = full;
    const auto s_full = m->minimize(q, full);
    const auto s_loose = m->minimize_to(q, loose, 1e-3);
    const auto s_same = m->minimize_to(q, same, m->tolerance());
    INFO(s_loose.message);
    REQUIRE(s_loose.termination == Termination::Converged);
    CHECK(s_loose.residual_ratio <= 1e-3);
    CHECK(s_loose.residual_ratio > 1e-8);  // it stopped there, not at the options' 1e-8
    CHECK(s_loose.evaluations < s_full.evaluations);
    CHECK(same == full);
    CHECK(s_same.evaluations == s_full.evaluations);
  }
}
