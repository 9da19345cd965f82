// The densification wall: 30 of the demo's granules in a die of radius 1.63 mm, restarted at
// D 0.7438 (tests/data/densification_wall_30.csv, the particles.csv of a run of
// cases/mcc_die.toml with 30 granules, seed 1, 10 increments to D 0.85, that stopped at its
// 10th), and compacted to D 0.78 in one increment. There the stagger stagnates (no new lowest
// change in 20 passes, at changes of 1e-4–1e-3) in the first attempt and in all five
// cut-backs; the consistent relaxation (FIRE on the consistent forces, then consistent
// Newton) finishes the first attempt. Whether a stagger converges at the wall depends on its
// path (to D 0.765 and 0.775 it converges, to 0.77 it fails), so a change of rounding can move
// the case; to D 0.78 it fails at all six step sizes, the firmest failure of those tried.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ets/app/run_case.h"
#include "ets/io/case_file.h"
#include "ets/protocol/initial_bed.h"

using namespace ets;

namespace {

const char* kCase =
    "[container]\nshape = \"cylinder\"\nradius = 1.63e-3\nz_top = 0.0017882815832310339\n"
    "[particles]\nfile = \"bed.csv\"\n"
    "[material]\nhardness = 50e6\nbulk_modulus = 7e9\nalpha = 5\nbeta = 3\nporosity = 0.25\n"
    "densification = true\n"
    "[loading]\ntarget_solid_fraction = 0.78\nincrements = 1\n"
    "[solver]\nmethod = \"lbfgs\"\ntolerance = 1e-6\n";

CaseResult compact_with(int relaxation_steps, const std::string& extra = "",
                        std::string* log = nullptr) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "ets_test_densification_wall";
  fs::create_directories(dir);
  fs::copy_file(fs::path(ETS_SOURCE_DIR) / "tests/data/densification_wall_30.csv", dir / "bed.csv",
                fs::copy_options::overwrite_existing);
  { std::ofstream(dir / "case.toml") << kCase; }
  std::vector<std::string> sets{"solver.consistent_relaxation=" + std::to_string(relaxation_steps)};
  if (!extra.empty()) sets.push_back(extra);
  const CaseSpec spec = read_case((dir / "case.toml").string(), sets);
  std::ostringstream progress;
  CaseResult r = compact_case(spec, make_initial_bed(spec), progress);
  fs::remove_all(dir);
  INFO(progress.str());
  if (log) *log = progress.str();
  return r;
}

}  // namespace

TEST_CASE("the consistent relaxation passes an increment of the densification wall",
          "[app][consistent_relaxation]") {
  const CaseResult without = compact_with(0);
  const CaseResult with = compact_with(5000);
  // Without it the stagger fails the first attempt (the case exercises the wall) ...
  CHECK(without.summary.increments_rejected >= 1);
  CHECK(without.summary.consistent_relaxations == 0);
  // ... with it the same attempt converges.
  WARN("consistent relaxation: " << with.summary.consistent_relaxation_steps << " FIRE steps");
  REQUIRE(with.summary.status == "converged");
  CHECK(with.summary.increments_rejected == 0);
  CHECK(with.summary.consistent_relaxations_converged == 1);
  REQUIRE(with.rows.size() == 1);
  const CurveRow& row = with.rows.back();
  CHECK(row.solid_fraction == Approx(0.78).epsilon(1e-12));
  // §7's test of the accepted state, and the invariant of §6: with no friction, upper and lower
  // punch carry the same force, to the residual ratio (1e-6 of the mean contact force, a few
  // granules per punch: 1e-5 of the punch force).
  CHECK(row.residual_ratio <= 1e-6);
  CHECK(row.stagger_change <= 1e-6);
  CHECK(std::abs(row.upper_punch_pressure - row.lower_punch_pressure) <=
        1e-5 * row.upper_punch_pressure);
}

// A relaxation starts from the updated state of lowest residual ratio in its attempt, where a
// failed minimiser stopped included. Passes of two evaluations fail every time here, so the
// relaxation alone (and Newton after it) carries the increment, and its checking pass starts
// converged. On this bed the first pass's end (residual ratio 0.16 once updated) beats the
// prediction (0.30); on the demo's increment 43 it was the other way round (94.5 against 0.68).
TEST_CASE("a relaxation after a failed first pass starts from its best state",
          "[app][consistent_relaxation]") {
  std::string log;
  const CaseResult r = compact_with(5000, "solver.max_iterations=2", &log);
  INFO(log);
  CHECK(log.find("(pass 1, from where pass 1's minimiser stopped)") != std::string::npos);
  REQUIRE(r.summary.status == "converged");
  CHECK(r.summary.consistent_relaxations_converged == 1);
  REQUIRE(r.rows.size() == 1);
  CHECK(r.rows.back().residual_ratio <= 1e-6);
}
