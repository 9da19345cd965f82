// Path sensitivities against central differences of full runs, and bad --params.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "ets/app/path_sensitivity.h"
#include "ets/app/run_case.h"
#include "ets/app/scan_grid.h"
#include "ets/app/sensitivity.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "support/cli.h"

namespace {

namespace fs = std::filesystem;

// The bound: sensitivities within 1e-2 relative of central differences of full runs,
// wherever the pressure is above 1 % of its final value.
constexpr double kSensitivityAgreement = 1e-2;
constexpr double kPressureFloor = 0.01;
// Central differences of full runs with a step 1e-2·θ: truncation O(1e-4) relative, and the
// solve's noise (tolerance 1e-9) divided by the step, O(1e-7): a reference 100× better than
// the bound.
constexpr double kCentralStep = 1e-2;
constexpr double kTolerance = 1e-9;
// A sensitivity whose elasticity (θ/P)·dP/dθ is below this is zero for any use; relative errors
// of such are roundoff over roundoff (φ0 leaves P unchanged at fixed walls while every cell is on
// the hardness plateau, as in the bed below).
constexpr double kElasticityFloor = 1e-3;
// A reference run that lands on another branch of equilibria at one increment (random beds
// have several; a roundoff-level change of the path can pick another, numerics.md) makes the
// central difference meaningless there. On one branch the one-sided differences (up − base)/h
// and (base − down)/h agree to O(h) ≈ 1 %; a row where they differ by more than half of the
// larger is such a jump and is not a reference. At most one row per parameter may be skipped
// so, and it is reported.
constexpr double kBranchJump = 0.5;
constexpr int kMaxBranchJumps = 1;

std::vector<ets::CurveRow> full_run(const ets::SharedBed& bed, const std::string& name, double value,
                                    double base_value) {
  std::vector<std::string> o = {"material." + name + "=" + ets::toml_number(value)};
  // φ0 moves D at fixed walls: the run keeps the base's walls, as the perturbed path does.
  if (name == "porosity") {
    const ets::CaseSpec base = ets::parse_case(bed.case_text, bed.case_path);
    o.push_back("loading.target_solid_fraction=" +
                ets::toml_number(base.loading.target_solid_fraction * (1 - value) / (1 - base_value)));
  }
  const ets::CaseSpec spec = ets::parse_case(bed.case_text, bed.case_path, o);
  std::ostringstream quiet;
  ets::CaseResult r = ets::compact_case(spec, ets::make_initial_bed(spec), quiet);
  REQUIRE(r.summary.status == "converged");
  return r.rows;
}

void check_against_central_differences(const std::string& case_path, const std::vector<std::string>& sets,
                                       const std::string& tag, const std::vector<std::string>& names) {
  ets::test::ScratchDir dir(tag);
  std::vector<std::string> all = sets;
  all.push_back("solver.tolerance=" + ets::toml_number(kTolerance));
  const ets::SharedBed bed = ets::write_shared_bed(ets::read_case(case_path, all), dir.path.string());
  std::ostringstream log;
  const ets::PathSensitivity s = ets::path_sensitivity(bed, {}, names, ets::kSensitivityEpsilon, 2, log);
  REQUIRE(s.base_summary.status == "converged");
  const double P_final = s.base.back().upper_punch_pressure;
  for (int j = 0; j < static_cast<int>(names.size()); ++j) {
    const double theta = s.values[j], h = kCentralStep * theta;
    const auto up = full_run(bed, names[j], theta + h, theta), down = full_run(bed, names[j], theta - h, theta);
    REQUIRE(up.size() == s.base.size());
    REQUIRE(down.size() == s.base.size());
    // The scale of dP/dθ: the largest central difference along the path (a sensitivity that
    // passes through zero is compared to the path's scale, not to its own near-zero value).
    double scale = 0.0;
    for (std::size_t k = 0; k < s.base.size(); ++k)
      scale = std::max(scale, std::abs(up[k].upper_punch_pressure - down[k].upper_punch_pressure) / (2 * h));
    int compared = 0, jumps = 0;
    double worst = 0.0;
    for (std::size_t k = 0; k < s.base.size(); ++k) {
      if (s.base[k].upper_punch_pressure < kPressureFloor * P_final) continue;
      const double central = (up[k].upper_punch_pressure - down[k].upper_punch_pressure) / (2 * h);
      const double floor = kElasticityFloor * s.base[k].upper_punch_pressure / std::abs(theta);
      const double forward = (up[k].upper_punch_pressure - s.base[k].upper_punch_pressure) / h;
      const double backward = (s.base[k].upper_punch_pressure - down[k].upper_punch_pressure) / h;
      if (std::abs(forward - backward) >
          kBranchJump * std::max({std::abs(forward), std::abs(backward), 0.1 * scale, floor})) {
        WARN(tag << ": " << names[j] << ": row " << k + 1 << " skipped, a reference run on another branch "
                 << "(one-sided differences " << forward << " and " << backward << ")");
        ++jumps;
        continue;
      }
      REQUIRE(s.dP[j][k]);
      const double e = std::abs(*s.dP[j][k] - central) / std::max({std::abs(central), 0.1 * scale, floor});
      worst = std::max(worst, e);
      ++compared;
    }
    INFO(tag << ": " << names[j] << ": worst relative deviation " << worst << " over " << compared << " rows");
    CHECK(compared >= 5);  // the rows a missing value would skip are few
    CHECK(jumps <= kMaxBranchJumps);
    CHECK(worst <= kSensitivityAgreement);
    CHECK(s.perturbed[j].warm_starts > 0);
  }
}

}  // namespace

TEST_CASE("path sensitivities match central differences: lattice", "[app][sensitivity]") {
  check_against_central_differences(std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml",
                                    {"loading.increments=20"}, "sens_lattice", {"hardness", "bulk_modulus"});
}

TEST_CASE("path sensitivities match central differences: random bed", "[app][sensitivity]") {
  check_against_central_differences(
      std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml",
      {"particles.count=40", "container.radius=" + std::to_string(5.0e-3 * std::cbrt(0.04)),
       "loading.target_solid_fraction=0.56", "loading.increments=8", "solver.max_seconds=0"},
      "sens_bed", {"hardness", "bulk_modulus", "porosity"});
}

TEST_CASE("sensitivity: bad parameters rejected before any run", "[app][sensitivity]") {
  ets::test::ScratchDir dir("sens_bad");
  ets::SensitivityOptions o;
  o.case_path = std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml";
  o.out_dir = (dir.path / "out").string();
  std::ostringstream log;
  for (const std::vector<std::string>& params :
       {std::vector<std::string>{}, {"hardnes"}, {"hardness", "hardness"}, {"diameter_min"}}) {
    o.params = params;
    CHECK_THROWS_AS(ets::run_sensitivity(o, log), ets::InputError);
  }
  o.params = {"hardness"};
  o.epsilon = 0.0;
  CHECK_THROWS_AS(ets::run_sensitivity(o, log), ets::InputError);
  // At κ = β·H̄·(1 + 1e-4), H̄(1 + 1e-3) breaks κ > β·H̄: the step turns backward.
  const ets::CaseSpec edge = ets::read_case(o.case_path, {"material.bulk_modulus=3.0003e8"});
  CHECK(ets::perturbation(edge, "hardness", 1e-3).step == Approx(-1e5));
  CHECK(ets::perturbation(edge, "bulk_modulus", 1e-3).step == Approx(3.0003e5));
  // β = 1.0001 with κ = β·H̄·(1 + 1e-5): β(1 + 1e-3) breaks κ > β·H̄ and β(1 − 1e-3) breaks
  // β > 1, so β has no valid neighbour; rejected before any run.
  o.params = {"beta"};
  o.sets = {"material.beta=1.0001", "material.bulk_modulus=1.000110001e8"};
  CHECK_THROWS_AS(ets::run_sensitivity(o, log), ets::InputError);
  CHECK(!fs::exists(fs::path(o.out_dir) / "bed.csv"));
}

TEST_CASE("sensitivity at fixed D: interpolation, and the porosity's shift of D", "[app][sensitivity]") {
  // Base P = 100·D on D = 0.5, 0.6, 0.7; at fixed walls dP/dH = 2 and dP/dφ0 = 0.
  ets::PathSensitivity s;
  for (double D : {0.5, 0.6, 0.7}) {
    ets::CurveRow r;
    r.solid_fraction = D;
    r.upper_punch_pressure = 100.0 * D;
    s.base.push_back(r);
  }
  s.names = {"hardness", "porosity"};
  s.values = {1.0, 0.2};
  s.dP = {{2.0, 2.0, 2.0}, {0.0, 0.0, 0.0}};
  CHECK(*ets::sensitivity_at(s, 0, 0.55) == Approx(2.0).epsilon(1e-14));
  // D ∝ 1 − φ0 at fixed walls: P(D) = 100 D gives dP/dφ0|D = 0 + 100·D/(1 − φ0).
  CHECK(*ets::sensitivity_at(s, 1, 0.6) == Approx(100.0 * 0.6 / 0.8).epsilon(1e-12));
  CHECK(*ets::sensitivity_at(s, 1, 0.65) == Approx(100.0 * 0.65 / 0.8).epsilon(1e-12));
  CHECK_FALSE(ets::sensitivity_at(s, 0, 0.75));  // outside the rows
  s.dP[0][2].reset();
  CHECK_FALSE(ets::sensitivity_at(s, 0, 0.65));  // a bracketing value is missing
}
