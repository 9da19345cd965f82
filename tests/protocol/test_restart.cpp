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

  // V0 as written (17 digits) reads back as V0 exactly: a poured bed's file starts as its fill
  // did (the restart is told by the Vpl being given, not by their values).
  const InitialBed undensified = read_with(state);
  REQUIRE(undensified.Vpl.size() == 8);
  for (int i = 0; i < 8; ++i) CHECK(undensified.Vpl[i] == initial_volume(bed.R0[i]));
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

TEST_CASE("a restart under load starts loaded, densified or not; a bed topped by its punch does not",
          "[protocol][restart]") {
  Container box;
  Bed bed = test::jittered_lattice(3, 1e-3, 0.03, 0.95, 1.05, 11, box);
  ParticleState first;
  REQUIRE(test::compact_densifying_box(bed, box, first, 0.6, 4, {}).completed);
  REQUIRE(count_densified(bed, first) == 0);  // the case: a loaded state without history

  // One more step, from the file's plastic volumes (all V0) or without them. Only a loaded
  // increment runs consistent Newton (load_stepping.cpp), so its count tells how it started.
  auto restart = [&](std::vector<double> Vpl) {
    Bed b = bed;
    Container c = box;
    ParticleState s;
    return test::compact_densifying_box(b, c, s, 0.63, 1, std::move(Vpl));
  };
  const CompactionSummary restarted = restart(first.Vpl), fresh_start = restart({});
  INFO(restarted.message << " | " << fresh_start.message);
  CHECK(restarted.completed);
  CHECK(restarted.consistent_newton_runs >= 1);
  CHECK(fresh_start.consistent_newton_runs == 0);  // a fresh bed starts loose

  // A shared bed (a fill written with its state) has its upper wall on its highest granule's
  // top: given its V0s it starts loose, bit for bit as without them.
  Container fresh_box;
  const Bed fresh = test::jittered_lattice(3, 1e-3, 0.03, 0.95, 1.05, 11, fresh_box);
  fresh_box.hi.z() = top_of(fresh);
  const std::vector<double> V0 = starting_plastic_volumes(fresh, {}, "V0");
  Bed with = fresh, without = fresh;
  Container c_with = fresh_box, c_without = fresh_box;
  ParticleState s_with, s_without;
  const CompactionSummary a = test::compact_densifying_box(with, c_with, s_with, 0.56, 2, V0);
  const CompactionSummary b = test::compact_densifying_box(without, c_without, s_without, 0.56, 2, {});
  REQUIRE(a.completed);
  REQUIRE(b.completed);
  CHECK(a.evaluations == b.evaluations);
  CHECK(with.x == without.x);
}
