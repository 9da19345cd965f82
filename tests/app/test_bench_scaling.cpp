// `ets bench scaling` on tiny beds: one row per N and thread count, every run completing its
// increment, a finite fitted exponent and the OpenMP speed-up; and the log-log fit itself.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>

#include "ets/app/bench_scaling.h"
#include "ets/error.h"
#include "support/cli.h"

TEST_CASE("log-log slope: exact on a power law, NaN without two points", "[app][scaling]") {
  const std::vector<double> x = {1e3, 4e3, 1.6e4};
  std::vector<double> y;
  for (double v : x) y.push_back(2.5e-4 * std::pow(v, 1.15));
  CHECK(ets::loglog_slope(x, y) == Approx(1.15).epsilon(1e-12));
  CHECK(std::isnan(ets::loglog_slope({1e3}, {1.0})));
  CHECK(std::isnan(ets::loglog_slope({1e3, 1e3}, {1.0, 2.0})));
  CHECK(std::isnan(ets::loglog_slope({1e3, 2e3}, {1.0, 0.0})));  // a zero time is no point
}

TEST_CASE("bench scaling on tiny beds: rows, exponent, speed-up", "[app][scaling]") {
  ets::test::ScratchDir dir("scaling");
  ets::ScalingOptions o;
  o.case_path = std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml";
  o.particles = {60, 30};  // run in increasing order whatever the order given
  o.increments = 1;
  o.threads = {1, 2};
  o.max_seconds = 120.0;
  o.out_dir = dir.path.string();
  std::ostringstream out;
  const ets::ScalingReport r = ets::run_scaling(o, out);
  INFO(out.str());
  REQUIRE(r.rows.size() == 4);
  const int expect_N[] = {30, 30, 60, 60}, expect_t[] = {1, 2, 1, 2};
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    const ets::ScalingRow& row = r.rows[k];
    CHECK(row.particles == expect_N[k]);
    CHECK(row.threads == expect_t[k]);
    CHECK(row.status == "converged");
    CHECK(row.increments_done == 1);
    CHECK(row.loaded_increments == 0);  // a poured bed starts loose
    CHECK(row.seconds_per_increment > 0.0);
    CHECK(row.evaluations_per_increment >= 1.0);
    CHECK(row.seconds_per_evaluation > 0.0);
    CHECK((row.tessellation_share > 0.0 && row.tessellation_share < 1.0));
    CHECK(row.peak_rss_mb > 0.0);
    CHECK(std::isfinite(row.speedup));
    CHECK(row.speedup > 0.0);
  }
  // The kernels give the same bits for every thread count, so the runs take the same path.
  CHECK(r.rows[0].evaluations == r.rows[1].evaluations);
  CHECK(r.rows[2].evaluations == r.rows[3].evaluations);
  CHECK(r.rows[0].speedup == 1.0);
  REQUIRE(r.exponents.size() == 2);
  CHECK(std::isfinite(r.exponents[0]));
  CHECK(std::isfinite(r.exponents[1]));
  REQUIRE(r.evaluation_exponents.size() == 2);
  CHECK(std::isfinite(r.evaluation_exponents[0]));
  CHECK(out.str().find("fitted exponent") != std::string::npos);
}

TEST_CASE("bench scaling times the increments that start under load apart", "[app][scaling]") {
  // 16 increments of the demo's schedule take the tiny beds from D 0.34 past first contact.
  ets::test::ScratchDir dir("scaling_loaded");
  ets::ScalingOptions o;
  o.case_path = std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml";
  o.particles = {30, 60};
  o.increments = 16;
  o.threads = {1};
  o.out_dir = dir.path.string();
  std::ostringstream out;
  const ets::ScalingReport r = ets::run_scaling(o, out);
  INFO(out.str());
  REQUIRE(r.rows.size() == 2);
  for (const ets::ScalingRow& row : r.rows) {
    REQUIRE(row.increments_done == 16);
    CHECK(row.loaded_increments >= 1);
    CHECK(row.loaded_increments <= 15);  // the first increment starts from the loose pour
    CHECK(row.seconds_per_loaded_increment > 0.0);
  }
  REQUIRE(r.loaded_exponents.size() == 1);
  CHECK(std::isfinite(r.loaded_exponents[0]));
  CHECK(out.str().find("loaded:") != std::string::npos);
}

TEST_CASE("bench scaling rejects bad options", "[app][scaling]") {
  ets::ScalingOptions o;
  o.particles = {1};
  CHECK_THROWS_AS(o.validate(), ets::InputError);
  o.particles = {100};
  o.increments = 0;
  CHECK_THROWS_AS(o.validate(), ets::InputError);
  o.increments = 2;
  o.threads = {0};
  CHECK_THROWS_AS(o.validate(), ets::InputError);
  o.threads = {1, 2};
  CHECK_NOTHROW(o.validate());
  // More increments than the case's schedule has.
  o.case_path = std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml";
  o.increments = 51;
  std::ostringstream out;
  CHECK_THROWS_AS(ets::run_scaling(o, out), ets::InputError);
}
