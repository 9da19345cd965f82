// Path sensitivities against central differences of full runs, and bad --params.
#include <catch2/catch.hpp>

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

std::vector<ets::CurveRow> full_run(const ets::SharedBed& bed, const std::string& name, double value) {
  const ets::CaseSpec spec = ets::parse_case(bed.case_text, bed.case_path,
                                             {"material." + name + "=" + ets::toml_number(value)});
  std::ostringstream quiet;
  ets::CaseResult r = ets::compact_case(spec, ets::make_initial_bed(spec), quiet);
  REQUIRE(r.summary.status == "converged");
  return r.rows;
}

void check_against_central_differences(const std::string& case_path, const std::vector<std::string>& sets,
                                       const std::string& tag) {
  ets::test::ScratchDir dir(tag);
  std::vector<std::string> all = sets;
  all.push_back("solver.tolerance=" + ets::toml_number(kTolerance));
  const ets::SharedBed bed = ets::write_shared_bed(ets::read_case(case_path, all), dir.path.string());
  std::ostringstream log;
  const std::vector<std::string> names = {"hardness", "bulk_modulus"};
  const ets::PathSensitivity s = ets::path_sensitivity(bed, {}, names, ets::kSensitivityEpsilon, 2, log);
  REQUIRE(s.base_summary.status == "converged");
  const double P_final = s.base.back().upper_punch_pressure;
  for (int j = 0; j < 2; ++j) {
    const double theta = s.values[j], h = kCentralStep * theta;
    const auto up = full_run(bed, names[j], theta + h), down = full_run(bed, names[j], theta - h);
    REQUIRE(up.size() == s.base.size());
    REQUIRE(down.size() == s.base.size());
    int compared = 0;
    double worst = 0.0;
    // The scale of dP/dθ: the largest central difference along the path (a sensitivity that
    // passes through zero is compared to the path's scale, not to its own near-zero value).
    double scale = 0.0;
    for (std::size_t k = 0; k < s.base.size(); ++k)
      scale = std::max(scale, std::abs(up[k].upper_punch_pressure - down[k].upper_punch_pressure) / (2 * h));
    for (std::size_t k = 0; k < s.base.size(); ++k) {
      if (s.base[k].upper_punch_pressure < kPressureFloor * P_final) continue;
      const double central = (up[k].upper_punch_pressure - down[k].upper_punch_pressure) / (2 * h);
      REQUIRE(s.dP[j][k]);
      const double e = std::abs(*s.dP[j][k] - central) / std::max(std::abs(central), 0.1 * scale);
      worst = std::max(worst, e);
      ++compared;
    }
    INFO(tag << ": " << names[j] << ": worst relative deviation " << worst << " over " << compared << " rows");
    CHECK(compared >= 5);
    CHECK(worst <= kSensitivityAgreement);
    CHECK(s.perturbed[j].warm_starts > 0);
  }
}

}  // namespace

TEST_CASE("path sensitivities match central differences: lattice", "[app][sensitivity]") {
  check_against_central_differences(std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml",
                                    {"loading.increments=20"}, "sens_lattice");
}

TEST_CASE("path sensitivities match central differences: random bed", "[app][sensitivity]") {
  check_against_central_differences(
      std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml",
      {"particles.count=40", "container.radius=" + std::to_string(5.0e-3 * std::cbrt(0.04)),
       "loading.target_solid_fraction=0.56", "loading.increments=8", "solver.max_seconds=0"},
      "sens_bed");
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
  // θ(1 + ε) must satisfy the constraints: κ = β·H̄·(1 + 1e-4) breaks κ > β·H̄ once H̄ grows 1e-3.
  o.epsilon = 1e-3;
  o.sets = {"material.bulk_modulus=3.0003e8"};
  CHECK_THROWS_AS(ets::run_sensitivity(o, log), ets::InputError);
  CHECK(!fs::exists(fs::path(o.out_dir) / "bed.csv"));
}
