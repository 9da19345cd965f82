// `ets fit`: known parameters recovered from a curve simulated with them (1 % noise) to within
// the reported confidence, and bad data rejected before any simulation.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "ets/app/fit.h"
#include "ets/app/run_case.h"
#include "ets/app/shared_bed.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "support/cli.h"

namespace {

namespace fs = std::filesystem;

const std::string kLattice = std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml";

// 1 % relative noise, as the issue asks; recovered within 2 σ (95 % for a normal estimate).
constexpr double kNoise = 0.01;
constexpr double kSigmas = 2.0;

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST_CASE("fit recovers hardness and bulk modulus from a noisy simulated curve", "[app][fit]") {
  ets::test::ScratchDir dir("fit_recover");
  // The "experiment": the lattice at H̄ = 1e8, κ = 1e10 (the case's values), every third row,
  // with seeded normal noise (Box–Muller on mt19937, the same numbers on every platform).
  const ets::CaseSpec truth = ets::read_case(kLattice);
  std::ostringstream quiet;
  const ets::CaseResult r = ets::compact_case(truth, ets::make_initial_bed(truth), quiet);
  REQUIRE(r.summary.status == "converged");
  std::mt19937 rng(7);
  auto normal = [&] {
    const double u1 = (rng() + 1.0) / 4294967297.0, u2 = (rng() + 1.0) / 4294967297.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  };
  std::ostringstream data;
  data << "solid_fraction,pressure\n";
  data.precision(17);
  int points = 0;
  for (std::size_t k = 4; k < r.rows.size(); k += 3, ++points)
    data << r.rows[k].solid_fraction << "," << r.rows[k].upper_punch_pressure * (1.0 + kNoise * normal()) << "\n";
  write(dir.path / "measured.csv", data.str());
  REQUIRE(points >= 10);

  ets::FitOptions o;
  o.case_path = kLattice;
  o.sets = {"material.hardness=1.3e8", "material.bulk_modulus=1.4e10"};  // the start: 30 %, 40 % off
  o.data_path = (dir.path / "measured.csv").string();
  o.params = {"hardness", "bulk_modulus"};
  o.out_dir = (dir.path / "fit").string();
  std::ostringstream log;
  const ets::FitReport f = ets::run_fit(o, log);
  INFO(log.str());
  REQUIRE(f.values.size() == 2);
  const double true_values[] = {truth.material.hardness, truth.material.bulk_modulus};
  for (int j = 0; j < 2; ++j) {
    INFO(o.params[j] << " = " << f.values[j] << " ± " << f.sigmas[j] << ", true " << true_values[j]);
    CHECK(std::isfinite(f.sigmas[j]));
    CHECK(f.sigmas[j] > 0.0);
    CHECK(std::abs(f.values[j] - true_values[j]) <= kSigmas * f.sigmas[j]);
  }
  // The residual left is the noise: its rms is about kNoise (within a factor 2 for ~10 points).
  CHECK(f.sigma_residual <= 2.0 * kNoise);
  CHECK(f.sigma_residual >= 0.5 * kNoise);
  CHECK(f.simulations <= o.max_runs + 6);
  const std::string fit_json = [&] {
    std::ifstream in(fs::path(o.out_dir) / "fit.json");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  CHECK(fit_json.find("\"hardness\"") != std::string::npos);
  CHECK(fit_json.find("\"sigma\"") != std::string::npos);
}

TEST_CASE("fit: bad data and options rejected before any simulation", "[app][fit]") {
  ets::test::ScratchDir dir("fit_bad");
  ets::FitOptions o;
  o.case_path = kLattice;
  o.params = {"hardness", "bulk_modulus"};
  o.out_dir = (dir.path / "fit").string();
  const fs::path data = dir.path / "m.csv";
  o.data_path = data.string();
  std::ostringstream log;
  for (const std::string& text :
       {std::string(""), std::string("solid_fraction,pressure\n"), std::string("D,P\n0.6,1e6\n"),
        std::string("solid_fraction,pressure\n0.6,abc\n0.7,2e6\n0.8,3e6\n"),
        std::string("solid_fraction,pressure\n0.6,-1\n0.7,2e6\n0.8,3e6\n"),
        std::string("solid_fraction,pressure\n1.2,1e6\n0.7,2e6\n0.8,3e6\n"),
        std::string("solid_fraction,pressure\n0.6,1e6\n0.7,2e6\n"),          // 2 rows for 2 parameters
        std::string("solid_fraction,pressure\n0.6,1e6\n0.7,2e6\n0.995,3e6\n")}) {  // above the target 0.99
    write(data, text);
    INFO(text);
    CHECK_THROWS_AS(ets::run_fit(o, log), ets::InputError);
  }
  write(data, "solid_fraction,pressure\n0.6,1e6\n0.7,2e6\n0.8,3e6\n");
  o.params = {"hardnes"};
  CHECK_THROWS_AS(ets::run_fit(o, log), ets::InputError);
  o.params = {"hardness"};
  o.max_runs = 3;
  CHECK_THROWS_AS(ets::run_fit(o, log), ets::InputError);
  o.data_path = (dir.path / "missing.csv").string();
  o.max_runs = 40;
  CHECK_THROWS_AS(ets::run_fit(o, log), ets::InputError);
  CHECK(!fs::exists(fs::path(o.out_dir) / "bed.csv"));
}
