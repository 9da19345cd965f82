// The measures of `ets bench work-precision` (curve error, Pareto front) on analytic curves,
// and the bench itself on the simple-cubic lattice, whose stagger converges in a few passes.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ets/app/bench_work_precision.h"
#include "ets/app/work_precision.h"
#include "ets/error.h"

namespace {

ets::CurveRow row(double D, double P) {
  ets::CurveRow r;
  r.solid_fraction = D;
  r.upper_punch_pressure = P;
  return r;
}

}  // namespace

TEST_CASE("curve error: interpolated reference, pressure floor, range", "[app][work-precision]") {
  // Reference P = 100 (D − 0.5) on D ∈ [0.5, 0.9]: final pressure 40, floor 0.4 (D = 0.504).
  std::vector<ets::CurveRow> ref;
  for (int k = 0; k <= 40; ++k) ref.push_back(row(0.5 + 0.01 * k, 100.0 * 0.01 * k));
  // Linear interpolation is exact on a line: a run on the line has error 0 to roundoff.
  std::vector<ets::CurveRow> exact = {row(0.555, 5.5), row(0.7333, 23.33), row(0.9, 40.0)};
  int compared = 0;
  CHECK(ets::curve_error(exact, ref, &compared) <= 1e-14);
  CHECK(compared == 3);
  // 2 % high at D = 0.8 (P_ref 30), 1 % low at 0.6; a row below the floor (D = 0.502, P_ref
  // 0.2) with a huge relative error and one beyond the reference (D = 0.95) are not compared.
  std::vector<ets::CurveRow> run = {row(0.502, 5.0), row(0.6, 9.9), row(0.8, 30.6), row(0.95, 1e9)};
  CHECK(ets::curve_error(run, ref, &compared) == Approx(0.02).epsilon(1e-12));
  CHECK(compared == 2);
  // Reference rows in any order give the same error.
  std::vector<ets::CurveRow> shuffled(ref.rbegin(), ref.rend());
  shuffled.push_back(shuffled.front());  // the final row is still the last one
  shuffled.erase(shuffled.begin());
  CHECK(ets::curve_error(run, shuffled) == Approx(0.02).epsilon(1e-12));
  // Nothing comparable: NaN, never a silent zero.
  CHECK(std::isnan(ets::curve_error({row(0.95, 1.0)}, ref)));
  CHECK(std::isnan(ets::curve_error(run, {})));
}

TEST_CASE("Pareto front: non-dominated points by increasing time", "[app][work-precision]") {
  const double nan = std::nan("");
  const std::vector<ets::WorkPoint> p = {
      {1.0, 1e-2}, {2.0, 1e-3}, {1.5, 1e-1}, {3.0, 1e-3}, {0.5, nan}, {4.0, 1e-6}, {2.5, 1e-4}};
  const std::vector<int> front = ets::pareto_front(p);
  // {1.5, 1e-1} is beaten by {1.0, 1e-2}; {3.0, 1e-3} by {2.0, 1e-3}; NaN is left out.
  CHECK(front == std::vector<int>{0, 1, 6, 5});
}

TEST_CASE("bench work-precision on the lattice: rows, errors, front", "[app][work-precision]") {
  namespace fs = std::filesystem;
  ets::WorkPrecisionOptions o;
  o.case_path = std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml";
  o.sets = {"loading.target_solid_fraction=0.9"};
  o.out_dir = (fs::temp_directory_path() / "ets_work_precision_test").string();
  o.methods = {"lbfgs", "newton"};
  o.tolerances = {1e-6, 1e-8};
  o.increments = {5, 10};
  fs::remove_all(o.out_dir);
  std::ostringstream out;
  const ets::WorkPrecisionReport r = ets::run_work_precision(o, out);
  INFO(out.str());
  CHECK(r.reference_status == "converged");
  REQUIRE(r.rows.size() == 2 * 2 * 2 * 2);
  for (const ets::WorkPrecisionRow& row : r.rows) {
    INFO(row.method << " " << row.tolerance << " " << row.stagger << " " << row.increments);
    CHECK(row.status == "converged");
    CHECK(row.compared == row.increments);  // every row lies above the 1 % floor
    // Every row agrees with the reference to the solve tolerance (times the pressure's
    // condition, a few units on this lattice). The lagged stagger too: the lattice's centres
    // balance by symmetry whatever P̄ and R, so its one pass lands where the converged stagger
    // does and its update gives the exact state. (Its error of the order of the increment
    // needs disorder: test_consistent_newton.cpp's jittered lattice.)
    CHECK(row.error <= 100.0 * row.tolerance);
  }
  REQUIRE(!r.front.empty());
  for (std::size_t k = 1; k < r.front.size(); ++k) {
    CHECK(r.rows[r.front[k]].seconds >= r.rows[r.front[k - 1]].seconds);
    CHECK(r.rows[r.front[k]].error < r.rows[r.front[k - 1]].error);
  }
  std::ifstream csv(fs::path(o.out_dir) / "work_precision.csv");
  std::string header;
  std::getline(csv, header);
  CHECK(header.rfind("method,tolerance,stagger,increments,status", 0) == 0);
  int lines = 0;
  for (std::string line; std::getline(csv, line);) lines += !line.empty();
  CHECK(lines == 16);
  CHECK(out.str().find("Pareto front") != std::string::npos);
  fs::remove_all(o.out_dir);
}

TEST_CASE("bench work-precision rejects bad options before any run", "[app][work-precision]") {
  ets::WorkPrecisionOptions o;
  o.case_path = std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml";
  o.out_dir = (std::filesystem::temp_directory_path() / "ets_wp_bad").string();
  std::ostringstream out;
  o.methods = {"lbfgs", "cg"};
  CHECK_THROWS_WITH(ets::run_work_precision(o, out), Catch::Contains("--methods") && Catch::Contains("cg"));
  o.methods = {"lbfgs"};
  o.tolerances = {0.0};
  CHECK_THROWS_WITH(ets::run_work_precision(o, out), Catch::Contains("--tolerances"));
  o.tolerances = {1e-6};
  o.increments = {0};
  CHECK_THROWS_WITH(ets::run_work_precision(o, out), Catch::Contains("--increments"));
  CHECK(!std::filesystem::exists(o.out_dir));
}
