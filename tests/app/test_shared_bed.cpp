// The one bed of benches, scans, sensitivities and fits keeps a restart's history: the V_pl of
// the particle file it was read from.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "ets/app/shared_bed.h"
#include "ets/io/case_file.h"
#include "ets/io/results.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/state_update.h"
#include "support/densified.h"

TEST_CASE("the shared bed of a restart keeps its plastic volumes", "[app][restart]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "ets_test_shared_bed";
  fs::remove_all(dir);
  fs::create_directories(dir);
  ets::Container box;
  ets::Bed bed = ets::test::jittered_lattice(2, 1e-3, 0.0, 1.0, 1.0, 3, box);
  const ets::Material m = ets::test::demo_material();
  std::vector<double> Vpl(bed.size());
  for (int i = 0; i < bed.size(); ++i) Vpl[i] = ets::initial_volume(bed.R0[i]);
  Vpl[5] *= 0.9;  // a densified granule (in a cell larger than it: the trial V_pl keeps it)
  ets::ParticleState state;
  REQUIRE(ets::update_state(bed, box, m, Vpl, state).ok);
  { std::ofstream(dir / "bed.csv") << ets::particles_csv(bed, state); }
  { std::ofstream(dir / "case.toml") << ets::test::kDensifyingLatticeCase; }

  const ets::SharedBed shared =
      ets::write_shared_bed(ets::read_case((dir / "case.toml").string(), {}), (dir / "shared").string());
  const ets::InitialBed again = ets::make_initial_bed(ets::read_case(shared.case_path, {}));
  REQUIRE(again.Vpl.size() == 8);
  CHECK(again.Vpl[5] == Vpl[5]);  // 17 significant digits: exact
  CHECK(again.Vpl[0] == ets::initial_volume(bed.R0[0]));
  fs::remove_all(dir);
}
