// The state update with linearised volumes (VolumeCache): the same state as with every cell
// exact, the same bits for any thread count, and a compaction that gives the same curve with
// the skip on and off while actually skipping.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "ets/app/run_case.h"
#include "ets/io/case_file.h"
#include "ets/mechanics/potential.h"
#include "ets/parallel.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/state_update.h"

using namespace ets;

namespace {

CaseSpec demo_case(int granules, std::vector<std::string> overrides = {}) {
  const double radius = 5.0e-3 * std::cbrt(granules / 1000.0);
  overrides.push_back("particles.count=" + std::to_string(granules));
  overrides.push_back("container.radius=" + std::to_string(radius));
  return read_case(std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml", overrides);
}

struct ThreadCount {
  int saved = thread_count();
  ~ThreadCount() { set_thread_count(saved); }
};

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), std::abs(b)); }

// 150 of the demo's granules poured, then squeezed affinely to `squeeze` of their height, with
// nothing committed yet (Vpl = the initial volumes).
struct SqueezedBed {
  CaseSpec spec;
  Bed bed;
  Container die;
  std::vector<double> Vpl;
};

SqueezedBed squeezed_bed(double squeeze) {
  SqueezedBed s{demo_case(150), {}, {}, {}};
  const InitialBed initial = make_initial_bed(s.spec);
  s.bed = initial.bed;
  s.die = initial.container;
  s.die.hi.z() *= squeeze;
  for (Vec3& p : s.bed.x) p.z() *= squeeze;
  for (double R0 : s.bed.R0) s.Vpl.push_back(initial_volume(R0));
  return s;
}

}  // namespace

TEST_CASE("state update: linearised volumes give the exact path's state", "[protocol][state_update]") {
  // The demo's granules squeezed to 60 % of their poured height: a fifth of the cells
  // lies below its critical volume (densifying), most above. Then every centre moves by up to
  // 0.5 % of R0 and the punch comes down by as much, as between two stagger passes.
  SqueezedBed squeezed = squeezed_bed(0.6);
  const CaseSpec& spec = squeezed.spec;
  Bed& bed = squeezed.bed;
  Container& die = squeezed.die;
  const std::vector<double>& Vpl = squeezed.Vpl;

  ParticleState plain, skipped;
  VolumeCache cache;
  REQUIRE(update_state(bed, die, spec.material, Vpl, plain).ok);
  const StateUpdateSummary first = update_state(bed, die, spec.material, Vpl, skipped, {&cache});
  REQUIRE(first.ok);
  CHECK(first.tessellated);  // an empty cache: one tessellation, every cell exact
  CHECK(first.cells_exact == bed.size());

  std::mt19937_64 rng(3);
  const double step = 0.005 * bed.R0[0];
  std::uniform_real_distribution<double> u(-step, step);
  for (Vec3& p : bed.x) p += Vec3(u(rng), u(rng), u(rng));
  die.hi.z() -= step;
  REQUIRE(update_state(bed, die, spec.material, Vpl, plain).ok);
  ThreadCount restore;
  set_thread_count(1);
  VolumeCache cache2 = cache;
  ParticleState skipped2 = skipped;
  const StateUpdateSummary up = update_state(bed, die, spec.material, Vpl, skipped, {&cache});
  REQUIRE(up.ok);
  WARN("second update: " << up.cells_skipped << " skipped, " << up.cells_exact << " exact");
  CHECK_FALSE(up.tessellated);
  CHECK(up.cells_skipped > bed.size() / 2);
  CHECK(up.cells_exact > 0);

  // P̄, Vpl, Vt and "filled" follow from V only below the critical volume: the same bits. R is
  // solved from another (equivalent) set of planes: the R solve's own accuracy, 1e-14, with a
  // margin of 100 for the different rounding of another plane order. V differs for a skipped
  // particle by its linearisation error (≈ 1e-4 of V at most here, tested in
  // test_linearised_volume.cpp); kVolume = 1e-3 only catches a wrong volume.
  constexpr double kRadius = 1e-12;
  constexpr double kVolume = 1e-3;
  int differ = 0;
  double worst_R = 0.0, worst_V = 0.0;
  for (int i = 0; i < bed.size(); ++i) {
    differ += plain.P[i] != skipped.P[i] || plain.Vpl[i] != skipped.Vpl[i] ||
              plain.Vt[i] != skipped.Vt[i] || plain.filled[i] != skipped.filled[i];
    worst_R = std::max(worst_R, relative(plain.R[i], skipped.R[i]));
    worst_V = std::max(worst_V, relative(plain.V[i], skipped.V[i]));
  }
  CHECK(differ == 0);
  CHECK(worst_R <= kRadius);
  CHECK(worst_V <= kVolume);

  // The same bits with two threads.
  set_thread_count(2);
  const StateUpdateSummary up2 = update_state(bed, die, spec.material, Vpl, skipped2, {&cache2});
  CHECK(up2.cells_skipped == up.cells_skipped);
  CHECK(skipped2.R == skipped.R);
  CHECK(skipped2.V == skipped.V);
  CHECK(skipped2.feedback == skipped.feedback);
  CHECK(up2.change == up.change);
}

TEST_CASE("state update: a compaction gives the same curve with linearised volumes on and off",
          "[protocol][state_update]") {
  // 40 of the demo's granules to D = 0.7 in 8 increments: the loose bed skips nearly every
  // cell; by the end the mean cell is below the densification volume and cells are exact.
  // Without local cells, so that every exact update is a CGAL tessellation that the skip saves.
  const std::vector<std::string> common = {"loading.target_solid_fraction=0.7",
                                           "loading.increments=8", "solver.max_seconds=0",
                                           "solver.local_cells=false"};
  std::vector<std::string> on = common;
  on.push_back("solver.linearised_volumes=true");
  const CaseSpec off_spec = demo_case(40, common), on_spec = demo_case(40, on);
  REQUIRE(on_spec.solver.linearised_volumes);
  std::ostringstream quiet;
  const CaseResult off = compact_case(off_spec, make_initial_bed(off_spec), quiet);
  const CaseResult with = compact_case(on_spec, make_initial_bed(on_spec), quiet);
  REQUIRE(off.summary.status == "converged");
  REQUIRE(with.summary.status == "converged");
  const RunSummary& s = with.summary;
  WARN("linearised volumes: " << s.cells_skipped << " particle updates skipped their cell, "
                              << s.cells_exact << " exact, " << s.tessellations
                              << " tessellations (off: " << off.summary.tessellations << ")");
  CHECK(s.cells_skipped > 0);
  CHECK(s.cells_exact > 0);
  CHECK(s.tessellations < off.summary.tessellations);
  CHECK(off.summary.cells_skipped == 0);

  // Both runs solve the same equations to the same tolerances; they differ only in rounding
  // (R to 1e-14 from another plane set), which the minimiser and the stagger carry into the
  // positions within their tolerances. The punch pressure is the force balance of a state of
  // residual ratio <= 1e-6 and stagger change <= 1e-6: kPressure = 1e-5 relative leaves a
  // margin of 10 for the two runs' errors adding up.
  constexpr double kPressure = 1e-5;
  REQUIRE(with.rows.size() == off.rows.size());
  for (std::size_t k = 0; k < off.rows.size(); ++k) {
    INFO("increment " << k + 1);
    CHECK(with.rows[k].solid_fraction == off.rows[k].solid_fraction);
    const double scale = std::max(1.0, off.rows[k].upper_punch_pressure);
    CHECK(std::abs(with.rows[k].upper_punch_pressure - off.rows[k].upper_punch_pressure) <=
          kPressure * scale);
  }
}

TEST_CASE("state update: its shapes give the potential's forces without clipping again",
          "[protocol][state_update]") {
  // A squeezed 150-granule die bed: caps, impinged balls and filled cells. The update's
  // shapes come from each cell's planes, the potential's own from its neighbour search: the
  // same Ω_i, with the rounding of another plane set.
  SqueezedBed squeezed = squeezed_bed(0.65);
  const CaseSpec& spec = squeezed.spec;
  const Bed& bed = squeezed.bed;
  const Container& die = squeezed.die;
  const std::vector<double>& Vpl = squeezed.Vpl;
  ParticleState state;
  REQUIRE(update_state(bed, die, spec.material, Vpl, state).ok);
  std::vector<ClippedBall> shapes;
  StateUpdateOptions o;
  o.shapes = &shapes;
  REQUIRE(update_state(bed, die, spec.material, Vpl, state, o).ok);  // seeded: local cells
  REQUIRE(static_cast<int>(shapes.size()) == bed.size());

  PotentialData own{&die, &bed.R0, &state.R, &state.P, nullptr, nullptr, nullptr, 0.0};
  PotentialData given = own;
  given.shapes = &shapes;
  const PotentialResult a = evaluate_potential(own, bed.x);
  const PotentialResult b = evaluate_potential(given, bed.x);
  REQUIRE(a.valid);
  REQUIRE(b.valid);
  int filled = 0;
  for (char f : state.filled) filled += f;
  WARN(filled << " filled, " << a.impinged << " impinged of " << bed.size());
  CHECK(filled > 0);
  CHECK(a.impinged > filled);
  CHECK(b.impinged == a.impinged);
  CHECK(b.contacts == a.contacts);
  // Face areas and centroids from two plane sets agree to ~1e-13 of R² and R (the exact
  // path's roundoff, test_skips.cpp); a force is P̄·S per face, so the forces agree to that
  // times H̄ R0², and the energy (Σ P̄ × removed volume) to that relative.
  constexpr double kRoundoff = 1e-12;
  const double force_scale = spec.material.hardness * bed.R0[0] * bed.R0[0];
  double worst = 0.0;
  for (int i = 0; i < bed.size(); ++i) worst = std::max(worst, (a.force[i] - b.force[i]).norm());
  CHECK(worst <= kRoundoff * force_scale);
  CHECK(relative(a.energy, b.energy) <= kRoundoff);
  for (int w = 0; w < kWallCount; ++w)
    CHECK(std::abs(a.wall_force[w] - b.wall_force[w]) <= kRoundoff * force_scale * bed.size());
}
