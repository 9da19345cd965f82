// Newton on the demo case (issue: "On the demo case, Newton reaches a residual ratio of 1e-10
// and converges quadratically in its last iterations"). The bed of cases/mcc_die.toml is
// scaled to 60 granules (die radius ∝ count^(1/3), so the bed keeps its aspect ratio) and
// compacted with L-BFGS to D = 0.62, where most contacts are impinged; then the punch moves on
// by 0.5 % of the bed height and one frozen pass is solved with Newton from the affinely
// mapped positions.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "ets/app/run_case.h"
#include "ets/io/case_file.h"
#include "ets/mechanics/equilibrium_objective.h"
#include "ets/protocol/initial_bed.h"
#include "ets/solve/newton.h"
#include "../support/convergence.h"

TEST_CASE("Newton on the demo bed reaches 1e-10 with a quadratic tail", "[newton][demo]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "ets_newton_demo";
  fs::remove_all(dir);
  const double radius = 5.0e-3 * std::cbrt(60.0 / 1000.0);
  const ets::CaseSpec spec = ets::read_case(
      std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml",
      {"particles.count=60", "container.radius=" + std::to_string(radius),
       "loading.target_solid_fraction=0.62", "loading.increments=12", "output.vtk_every=0"});
  std::ostringstream progress;
  const ets::RunSummary run = ets::run_case(spec, dir.string(), progress);
  INFO(progress.str());
  REQUIRE(run.status == "converged");

  // The converged state, read back as `ets verify` reads it.
  const ets::CaseSpec final_spec = ets::read_case((dir / "final.toml").string());
  ets::InitialBed final = ets::make_initial_bed(final_spec);
  const ets::ParticleTable table = ets::read_particles_csv((dir / "particles.csv").string());
  ets::Container c = final.container;
  const double top = c.hi.z(), step = 0.005 * (c.hi.z() - c.lo.z());
  c.hi.z() = top - step;
  std::vector<ets::Vec3> x = final.bed.x;
  for (ets::Vec3& p : x) p.z() *= (top - step) / top;  // lower punch at z = 0

  double mean_R0 = 0.0;
  for (double r : final.bed.R0) mean_R0 += r / final.bed.size();
  const double force_scale = spec.material.hardness * mean_R0 * mean_R0;
  constexpr double kTolerance = 1e-10;
  const ets::PotentialData data{&c, &final.bed.R0, &table.state.R, &table.state.P, nullptr,
                                nullptr, nullptr, ets::force_floor(kTolerance) * force_scale};
  ets::EquilibriumObjective objective(data, x, mean_R0, force_scale);
  Eigen::VectorXd u = objective.to_scaled(x);
  ets::NewtonOptions o;
  o.tolerance = kTolerance;
  const ets::MinimizerSummary s = ets::NewtonMinimizer(o).minimize(objective, u);

  std::ostringstream seq;
  for (double r : s.residual_history) seq << r << " ";
  INFO("residual ratios: " << seq.str() << "(" << s.message << ")");
  REQUIRE(s.termination == ets::Termination::Converged);
  CHECK(s.residual_ratio <= kTolerance);
  const std::vector<double>& h = s.residual_history;
  REQUIRE(h.size() >= 4);
  CHECK(h.front() >= 1e-3);  // the moved punch left the bed far out of balance
  // Quadratic tail: the last two steps above kQuadraticFloor square the ratio up to C = 100, the
  // spread of contact stiffnesses over the mean.
  CHECK(ets::test::quadratic_tail(h, 100.0));
  fs::remove_all(dir);
}
