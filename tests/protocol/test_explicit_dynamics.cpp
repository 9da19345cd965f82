// The explicit-DEM baseline: its time-step stiffness on analytic cases, bad options, and a slow
// uniaxial compression of the simple-cubic lattice that ends where the quasi-static solver does,
// and a restart from a densified equilibrium that starts in equilibrium only with its history.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "ets/app/run_case.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "ets/model/pressure_law.h"
#include "ets/protocol/explicit_dynamics.h"
#include "ets/protocol/state_update.h"
#include "support/densified.h"

TEST_CASE("explicit: contact stiffness of a cap and of the pressure law", "[explicit]") {
  ets::Material m;
  m.hardness = 1e8;
  m.bulk_modulus = 1e10;
  // Loose cell (v > v1): the pressure law is flat, only the cap's 2πP̄R is left.
  CHECK(ets::contact_stiffness(m, 1e8, 1e-3, 2.0, 1.0) == Approx(2 * M_PI * 1e8 * 1e-3).epsilon(1e-14));
  // Dense cell (v < v2): slope 1/r = κ/H̄ of p(v), so dP̄/dV = κ/Vs.
  const double V = 0.95, Vs = 1.0, R = 1e-3;
  const double disc = M_PI * R * R;
  CHECK(ets::contact_stiffness(m, 5e8, R, V, Vs) ==
        Approx(2 * M_PI * 5e8 * R + m.bulk_modulus / Vs * disc * disc).epsilon(1e-12));
}

TEST_CASE("explicit: bad options are named", "[explicit]") {
  ets::ExplicitOptions o;
  o.punch_speed = 0.0;
  CHECK_THROWS_AS(o.validate(), ets::InputError);
  o = {};
  o.update_every = 0;
  CHECK_THROWS_AS(o.validate(), ets::InputError);
  o = {};
  o.time_step_factor = 2.0;
  CHECK_THROWS_AS(o.validate(), ets::InputError);
}

TEST_CASE("explicit: a slow uniaxial compression of the lattice ends at the quasi-static state", "[explicit]") {
  // The lattice pressed by its top wall alone from D = π/6 to 0.56: both solvers see the same
  // potential, bed and walls; the explicit run is quasi-static when KE/W < 1e-3, and then its
  // punch pressure is the quasi-static one up to its residual (~1e-3 of the forces), so 2 %.
  const ets::CaseSpec spec = ets::read_case(std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml",
                                            {"loading.strain_ratio=[0, 0, 1]", "loading.target_solid_fraction=0.56",
                                             "loading.increments=10"});
  std::ostringstream quiet;
  const ets::CaseResult qs = ets::compact_case(spec, ets::make_initial_bed(spec), quiet);
  REQUIRE(qs.summary.status == "converged");
  ets::InitialBed initial = ets::make_initial_bed(spec);
  ets::ExplicitOptions o;
  o.target_solid_fraction = 0.56;
  o.punch_speed = 0.02;
  o.update_every = 10;
  const ets::ExplicitSummary e = ets::integrate_explicit(initial.bed, initial.container, spec.material, {}, o, nullptr);
  INFO("steps " << e.steps << ", KE/W " << e.kinetic_over_work << ", residual " << e.residual_ratio
       << ", P " << e.upper_punch_pressure << " vs " << qs.rows.back().upper_punch_pressure);
  REQUIRE(e.completed);
  CHECK(e.kinetic_over_work < 1e-3);
  CHECK(e.solid_fraction == Approx(0.56).epsilon(1e-3));
  CHECK(e.upper_punch_pressure == Approx(qs.rows.back().upper_punch_pressure).epsilon(0.02));
  CHECK(e.residual_ratio > qs.rows.back().residual_ratio);  // what the baseline is measured for
}

TEST_CASE("explicit: a restart from a densified equilibrium starts in equilibrium with its plastic volumes",
          "[explicit][restart]") {
  // A jittered 3×3×3 lattice of the demo's granules compacted in a box to D 0.8 (granule
  // fraction 1.07: granules densified), then in a box 2.5 % larger to D 0.795 from that history
  // (tests/support/densified.h, as in test_restart.cpp): an equilibrium in which densified
  // granules sit in cells larger than they are. The explicit run restarted there with the
  // run's V_pl recomputes that state, so it starts at the quasi-static residual; started from
  // V0 instead, those granules swell back towards their free volume and the start is far from
  // balance.
  ets::Container box;
  ets::Bed bed = ets::test::jittered_lattice(3, 1e-3, 0.03, 0.95, 1.05, 11, box);
  const ets::Material m = ets::test::demo_material();
  ets::ParticleState first, second;
  REQUIRE(ets::test::compact_densifying_box(bed, box, first, 0.8, 10, {}).completed);
  ets::Container larger = ets::test::grown_box(box, 0.8 / 0.78);  // its walls move to D 0.795
  REQUIRE(ets::test::compact_densifying_box(bed, larger, second, 0.795, 1, first.Vpl).completed);
  int unfilled_densified = 0;
  for (int i = 0; i < bed.size(); ++i)
    unfilled_densified += second.Vpl[i] < ets::initial_volume(bed.R0[i]) * (1 - 1e-9) && !second.filled[i];
  REQUIRE(unfilled_densified > 0);  // the case exercises the history

  ets::ExplicitOptions o;
  o.target_solid_fraction = 0.7951;  // a few hundred steps: the start is what is tested
  o.max_seconds = 60.0;
  auto start_residual = [&](const std::vector<double>& Vpl) {
    ets::Bed b = bed;
    ets::Container c = larger;
    const ets::ExplicitSummary e = ets::integrate_explicit(b, c, m, Vpl, o, nullptr);
    INFO(e.message);
    CHECK(e.completed);
    return e.initial_residual_ratio;
  };
  const double kept = start_residual(second.Vpl), lost = start_residual({});
  INFO("start residual ratio with V_pl " << kept << ", from V0 " << lost << "; " << unfilled_densified
       << " densified granules unfilled");
  CHECK(kept <= 1e-6);  // the quasi-static run's tolerance
  CHECK(lost > 1e-2);
  CHECK_THROWS_AS(ets::integrate_explicit(bed, larger, m, std::vector<double>(3, 1.0), o, nullptr),
                  std::invalid_argument);
}
