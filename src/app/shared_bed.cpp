#include "ets/app/shared_bed.h"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "ets/io/case_file.h"
#include "ets/io/results.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/state_update.h"

namespace ets {

SharedBed write_shared_bed(const CaseSpec& spec, const std::string& dir, std::ostream* progress) {
  namespace fs = std::filesystem;
  const fs::path root(dir);
  fs::create_directories(root);
  const InitialBed initial = make_initial_bed(spec, progress);
  // The state columns of bed.csv (R, V_cell, P̄) are for the reader; a run recomputes them
  // from x and R0, except V_pl, the history of a restart, which every run then starts from.
  ParticleState state;
  const std::vector<double> Vpl = starting_plastic_volumes(initial.bed, initial.Vpl, "InitialBed::Vpl");
  const StateUpdateSummary up = update_state(initial.bed, initial.container, spec.material, Vpl, state);
  if (!up.ok) throw std::runtime_error("the initial bed has no valid state: " + up.message);
  write_file_atomic((root / "bed.csv").string(), particles_csv(initial.bed, state));
  SharedBed shared;
  shared.case_path = (root / "bed.toml").string();
  shared.case_text = final_case_text(spec, initial.container, "bed.csv");
  write_file_atomic(shared.case_path, shared.case_text);
  shared.particles = initial.bed.size();
  if (initial.fill) shared.fill_seconds = initial.fill->seconds;
  return shared;
}

}  // namespace ets
