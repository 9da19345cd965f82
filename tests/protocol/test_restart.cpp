// A restart from a run's particles.csv keeps the granules' densification: InitialBed reads
// V_pl, and the load stepping starts from those plastic volumes instead of V0.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "ets/error.h"
#include "ets/io/case_file.h"
#include "ets/io/results.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/load_stepping.h"
#include "ets/protocol/state_update.h"
#include "support/beds.h"
#include "support/densified.h"

using namespace ets;

namespace {

int count_densified(const Bed& bed, const ParticleState& s) {
  int n = 0;
  for (int i = 0; i < bed.size(); ++i) n += s.Vpl[i] < initial_volume(bed.R0[i]) * (1 - 1e-9);
  return n;
}

}  // namespace

TEST_CASE("a restart continues from the plastic volumes it is given", "[protocol][restart]") {
  Container box;
  Bed bed = test::jittered_lattice(3, 1e-3, 0.03, 0.95, 1.05, 11, box);
  ParticleState first;
  REQUIRE(test::compact_densifying_box(bed, box, first, 0.8, 10, {}).completed);
  const int densified = count_densified(bed, first);
  REQUIRE(densified > 0);  // the case exercises the history

  // History shows where cells are larger than the densified granules: restart in a box 2.5 %
  // larger in volume (D0 = 0.78) and compact to D = 0.795 < 0.8 only.
  const Container larger = test::grown_box(box, 0.8 / 0.78);
  auto restart = [&](std::vector<double> Vpl, ParticleState& state) {
    Bed b = bed;
    Container c = larger;
    const CompactionSummary s = test::compact_densifying_box(b, c, state, 0.795, 1, std::move(Vpl));
    REQUIRE(s.completed);
    return b;
  };
  ParticleState kept, lost;
  const Bed b_kept = restart(first.Vpl, kept);
  const Bed b_lost = restart({}, lost);
  int grew_kept = 0, grew_lost = 0;
  for (int i = 0; i < bed.size(); ++i) {
    grew_kept += kept.Vpl[i] > first.Vpl[i] * (1 + 1e-12);
    grew_lost += lost.Vpl[i] > first.Vpl[i] * (1 + 1e-12);
  }
  // Densification is irreversible (ets-model.md §3): given its history, no granule regains
  // plastic volume; started from V0 instead, the granules in the larger cells have.
  CHECK(grew_kept == 0);
  CHECK(count_densified(b_kept, kept) == densified);
  CHECK(grew_lost > 0);

  ParticleState wrong;
  Bed b = bed;
  Container c = box;
  CHECK_THROWS_AS(test::compact_densifying_box(b, c, wrong, 0.9, 1, std::vector<double>(3, 1e-9)),
                  std::invalid_argument);
}

TEST_CASE("a particle file's V_pl is the restart's history, checked against V0", "[protocol][restart]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "ets_test_restart";
  fs::create_directories(dir);
  Container box;
  Bed bed = test::jittered_lattice(2, 1e-3, 0.0, 1.0, 1.0, 3, box);
  ParticleState state;
  std::vector<double> Vpl(bed.size());
  for (int i = 0; i < bed.size(); ++i) Vpl[i] = initial_volume(bed.R0[i]);
  REQUIRE(update_state(bed, box, test::demo_material(), Vpl, state).ok);

  { std::ofstream(dir / "case.toml") << test::kDensifyingLatticeCase; }
  auto read_with = [&](const ParticleState& s) {
    { std::ofstream(dir / "bed.csv") << particles_csv(bed, s); }
    return make_initial_bed(read_case((dir / "case.toml").string(), {}));
  };

  // V0 as written (17 digits) is no history: a poured bed's file starts as its fill did.
  CHECK(read_with(state).Vpl.empty());
  ParticleState dense = state;
  dense.Vpl[5] *= 0.9;
  const InitialBed restarted = read_with(dense);
  REQUIRE(restarted.Vpl.size() == 8);
  CHECK(restarted.Vpl[5] == dense.Vpl[5]);
  CHECK(restarted.Vpl[0] == initial_volume(bed.R0[0]));
  dense.Vpl[2] *= 1.01;  // more than the granule's initial volume
  CHECK_THROWS_WITH(read_with(dense), Catch::Contains("line 4, column V_pl") && Catch::Contains("(0, V0]"));
  fs::remove_all(dir);
}
