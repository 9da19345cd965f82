// The settle's progress line: ProgressObjective forwards every evaluation unchanged and writes
// a line only when its interval has passed.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>

#include "ets/solve/lbfgs.h"
#include "ets/solve/progress_objective.h"
#include "../support/forwarding.h"
#include "../support/test_objectives.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

TEST_CASE("progress objective: same values, a line per interval", "[solve][progress]") {
  ets::test::Quadratic plain(6, 100.0), inner(6, 100.0);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);

  SECTION("interval 0: a line after every evaluation, values forwarded bit for bit") {
    std::ostringstream out;
    ets::ProgressObjective shown(inner, out, "ets: settling 6 granules", 0.0);
    const Eigen::VectorXd g_plain = ets::test::check_forwarded(plain, shown, x0);
    Eigen::VectorXd g_shown;
    shown.evaluate(x0 + g_plain, g_shown);
    CHECK(shown.lines() == 2);
    CHECK(inner.evaluations() == 2);
    CHECK_THAT(out.str(), StartsWith("ets: settling 6 granules: 1 evaluations, residual ratio "));
    CHECK_THAT(out.str(), Contains("2 evaluations"));
  }

  SECTION("a long interval: no line, and a minimiser converges through the wrapper as without it") {
    std::ostringstream out;
    ets::ProgressObjective shown(inner, out, "label", 1e9);
    ets::LbfgsOptions o;
    o.tolerance = 1e-8;
    Eigen::VectorXd xa = x0, xb = x0;
    const ets::MinimizerSummary sa = ets::LbfgsMinimizer(o).minimize(plain, xa);
    const ets::MinimizerSummary sb = ets::LbfgsMinimizer(o).minimize(shown, xb);
    CHECK(sb.converged());
    CHECK(sa.evaluations == sb.evaluations);
    CHECK(xa == xb);
    CHECK(shown.lines() == 0);
    CHECK(out.str().empty());
  }

  SECTION("minimize_showing_progress: no stream, no wrapper and no label; a stream, the lines") {
    ets::LbfgsOptions o;
    o.tolerance = 1e-8;
    int labels = 0;
    auto label = [&] {
      ++labels;
      return std::string("label");
    };
    Eigen::VectorXd xa = x0, xb = x0;
    const ets::MinimizerSummary sa =
        ets::minimize_showing_progress(ets::LbfgsMinimizer(o), plain, xa, o.tolerance, nullptr, label, 0.0);
    CHECK(labels == 0);
    std::ostringstream out;
    const ets::MinimizerSummary sb =
        ets::minimize_showing_progress(ets::LbfgsMinimizer(o), inner, xb, o.tolerance, &out, label, 0.0);
    CHECK(labels == 1);
    CHECK(sa.evaluations == sb.evaluations);
    CHECK(xa == xb);
    CHECK_THAT(out.str(), StartsWith("label: 1 evaluations"));
  }
}
