#include "ets/app/verify.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "ets/error.h"
#include "ets/io/case_file.h"
#include "ets/io/results.h"
#include "ets/mechanics/potential.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/state_update.h"

namespace ets {
namespace {

double rel(double a, double b) {
  const double s = std::max(std::abs(a), std::abs(b));
  return s > 0.0 ? std::abs(a - b) / s : 0.0;
}

}  // namespace

VerifyReport verify_result(const std::string& dir) {
  namespace fs = std::filesystem;
  // The run folder, or its final.toml given itself.
  const bool file = fs::is_regular_file(dir);
  const std::string case_path = file ? dir : (fs::path(dir) / "final.toml").string();
  if (!file && !fs::exists(case_path))
    throw InputError(dir, "final.toml", "missing",
                     "a finished run folder holds final.toml (or give that file itself)");
  const CaseSpec spec = read_case(case_path);
  const ParticleTable table = read_particles_csv(spec.particles.file);
  if (table.state.size() != table.bed.size())
    throw InputError(spec.particles.file, "columns", "R,V_cell,P,V_pl,filled",
                     "a result's particles.csv holds the state columns");

  const Bed& bed = table.bed;
  const Container container =
      initial_container(spec.container, spec.container.shape == ContainerShape::Cylinder
                                            ? spec.container.z_top
                                            : spec.container.size.z());
  ParticleState state = table.state;  // the stored state, recomputed in place below
  const StateUpdateSummary up = update_state(bed, container, spec.material, table.state.Vpl, state);

  VerifyReport report;
  report.tolerance = spec.solver.tolerance;
  report.particles = bed.size();
  if (!up.ok) {
    report.message = "state update failed: " + up.message;
    return report;
  }
  // With linearised volumes the stored V of a particle that skipped its cell is V_lin, off the
  // exact V by its linearisation error; its P̄, Vpl and R do not depend on V (state_update.h).
  const bool exact_volumes = !spec.solver.linearised_volumes;
  for (int i = 0; i < bed.size(); ++i)
    report.state_deviation =
        std::max({report.state_deviation, rel(state.P[i], table.state.P[i]),
                  rel(state.R[i], table.state.R[i]),
                  exact_volumes ? rel(state.V[i], table.state.V[i]) : 0.0,
                  rel(state.Vpl[i], table.state.Vpl[i])});

  double mean_R0 = 0.0;
  for (double r : bed.R0) mean_R0 += r / bed.size();
  const PotentialData data{&container, &bed.R0, &state.R, &state.P, nullptr, nullptr, nullptr,
                           force_floor(spec.solver.tolerance) * spec.material.hardness * mean_R0 * mean_R0};
  const PotentialResult r = evaluate_potential(data, bed.x);
  report.residual_ratio = r.valid ? r.residual_ratio : INFINITY;
  report.upper_punch_pressure = r.wall_force[static_cast<int>(Wall::Top)] / container.punch_area();
  report.lower_punch_pressure = r.wall_force[static_cast<int>(Wall::Bottom)] / container.punch_area();

  const bool balanced = report.residual_ratio <= report.tolerance;
  const bool reproduces = report.state_deviation <= kStateReproduction;
  report.passed = balanced && reproduces;
  std::vector<std::string> reasons;
  if (!balanced) reasons.push_back("residual ratio above the tolerance");
  if (!balanced && spec.solver.stagger == Stagger::Lagged)
    reasons.push_back("a lagged run (solver.stagger = \"lagged\") balances each increment's "
                      "frozen pass, not the state updated after it, which is out of balance by "
                      "about the increment (docs/model.md §7)");
  if (!reproduces) reasons.push_back("the stored state does not follow from the stored positions");
  if (report.passed) reasons.push_back("equilibrium verified");
  std::ostringstream m;
  for (std::size_t k = 0; k < reasons.size(); ++k) m << (k ? "; " : "") << reasons[k];
  report.message = m.str();
  return report;
}

}  // namespace ets
