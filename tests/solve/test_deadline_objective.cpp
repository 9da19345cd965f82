// The wall-time bound inside a minimisation: DeadlineObjective forwards every call unchanged
// before its deadline and throws TimeUp after it, and every minimiser lets TimeUp through.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "ets/solve/deadline_objective.h"
#include "ets/solve/fire.h"
#include "ets/solve/lbfgs.h"
#include "ets/solve/newton.h"
#include "../support/forwarding.h"
#include "../support/test_objectives.h"

namespace {

using Clock = ets::DeadlineObjective::Clock;

// An evaluation that takes at least kNap: the deadline below is then certainly passed after
// the first evaluation, whatever the machine.
constexpr auto kNap = std::chrono::milliseconds(5);
constexpr auto kBound = std::chrono::microseconds(500);

class Slow : public ets::test::Quadratic {
 public:
  Slow() : Quadratic(6, 100.0) {}

 protected:
  double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    std::this_thread::sleep_for(kNap);
    return Quadratic::energy_and_gradient(x, gradient);
  }
};

}  // namespace

TEST_CASE("deadline objective: forwards before its deadline, throws after it", "[solve][deadline]") {
  ets::test::Quadratic plain(6, 100.0), inner(6, 100.0);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);

  SECTION("no deadline: the same values bit for bit, and a minimiser converges as without it") {
    ets::DeadlineObjective timed(inner, ets::deadline_after(Clock::now(), 0.0));
    ets::test::check_forwarded(plain, timed, x0);
    ets::LbfgsOptions o;
    o.tolerance = 1e-8;
    const ets::LbfgsMinimizer lbfgs(o);
    Eigen::VectorXd x = x0, y = x0;
    const ets::MinimizerSummary s = lbfgs.minimize(plain, x);
    const ets::MinimizerSummary t = lbfgs.minimize(timed, y);
    REQUIRE(t.converged());
    CHECK(t.evaluations == s.evaluations);
    CHECK(x == y);
  }

  SECTION("a deadline passed: no call reaches the objective") {
    ets::DeadlineObjective timed(inner, Clock::now() - std::chrono::seconds(1));
    Eigen::VectorXd g;
    Eigen::SparseMatrix<double> H;
    CHECK_THROWS_AS(timed.evaluate(x0, g), ets::TimeUp);
    CHECK_THROWS_AS(timed.hessian(x0, H), ets::TimeUp);
    CHECK(inner.evaluations() == 0);
  }

  SECTION("a deadline far off stays far off") {
    CHECK(ets::deadline_after(Clock::now(), -1.0) == Clock::time_point::max());
    const auto start = Clock::now();
    CHECK(ets::deadline_after(start, 1e9) > start + std::chrono::hours(24 * 365 * 31));
  }
}

TEST_CASE("deadline objective: every minimiser stops at the deadline by letting TimeUp through",
          "[solve][deadline]") {
  // Far from converged (tolerance 1e-12 on a condition-100 quadratic needs tens of
  // evaluations), so only the deadline can end these runs. The first evaluation may or may
  // not be checked before the 0.5 ms are up; it takes 5 ms, so the next check is after them.
  Slow slow;
  ets::DeadlineObjective timed(slow, Clock::now() + kBound);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  SECTION("L-BFGS (NLopt)") {
    ets::LbfgsOptions o;
    o.tolerance = 1e-12;
    CHECK_THROWS_AS(ets::LbfgsMinimizer(o).minimize(timed, x), ets::TimeUp);
  }
  SECTION("FIRE") {
    ets::FireOptions o;
    o.tolerance = 1e-12;
    CHECK_THROWS_AS(ets::FireMinimizer(o).minimize(timed, x), ets::TimeUp);
  }
  SECTION("Newton: the Hessian is checked too") {
    ets::NewtonOptions o;
    o.tolerance = 1e-12;
    CHECK_THROWS_AS(ets::NewtonMinimizer(o).minimize(timed, x), ets::TimeUp);
  }
  CHECK(slow.evaluations() <= 1);
}
