// Inexact stagger passes (LoadSteppingOptions::pass_forcing): each pass stops at a share of the
// residual it starts from, and the increments reach the equilibria of exact passes.
#include <catch2/catch.hpp>

#include <vector>

#include "ets/protocol/load_stepping.h"
#include "ets/solve/lbfgs.h"
#include "support/approx.h"
#include "support/beds.h"
#include "support/loading.h"

using namespace ets;

namespace {

struct Rows : IncrementObserver {
  std::vector<CurveRow> rows;
  void on_increment(const CurveRow& r, const Bed&, const ParticleState&, const Container&) override {
    rows.push_back(r);
  }
};

// A jittered 3×3×3 lattice of the demo's granules compacted in a box to D = 0.7 in 8
// increments (impinged from about D 0.6), with passes of the given forcing.
struct Run {
  CompactionSummary summary;
  std::vector<CurveRow> rows;
  explicit Run(double pass_forcing) {
    Container box;
    Bed bed = test::jittered_lattice(3, 1e-3, 0.03, 0.95, 1.05, 11, box);
    ParticleState state;
    LoadSteppingOptions o = test::isotropic_loading(0.7, 8);
    o.pass_forcing = pass_forcing;
    Rows observer;
    summary = compact(bed, box, state, test::demo_material(), LbfgsMinimizer(LbfgsOptions{}), o,
                      observer);
    REQUIRE(summary.completed);
    rows = observer.rows;
  }
};

}  // namespace

TEST_CASE("inexact passes reach the equilibria of exact passes with fewer evaluations",
          "[protocol][load_stepping]") {
  const Run exact(0.0), inexact(0.1);
  REQUIRE(exact.rows.size() == inexact.rows.size());
  WARN("evaluations: " << inexact.summary.evaluations << " with pass_forcing 0.1, "
                       << exact.summary.evaluations << " with exact passes");
  // Exercised: the loose passes save evaluations (the increments need more passes).
  CHECK(inexact.summary.evaluations < exact.summary.evaluations);
  for (std::size_t k = 0; k < exact.rows.size(); ++k) {
    const CurveRow &a = inexact.rows[k], &b = exact.rows[k];
    INFO("increment " << k + 1);
    // Both accepted on §7's test of the updated state, which does not depend on the passes.
    CHECK(a.residual_ratio <= 1e-6);
    CHECK(a.stagger_change <= 1e-6);
    // So the same equilibrium to ~1e-5 at worst, as in test_consistent_newton.cpp, where the
    // bed is loaded. Not in increment 1: the loose lattice jams there (D 0.415), and its soft
    // modes leave equilibria within the tolerance whose punch pressures differ by ~2e-3
    // (measured: 1.35499 against 1.35715 MPa, residual ratios 6.3e-7 and 8.8e-7); which one a
    // path reaches depends on its line searches (session 12: a trial point with a centre
    // outside its own cell, no longer rejected, moved the inexact run to the other one).
    if (k == 0) continue;
    CHECK(test::rel_diff(a.upper_punch_pressure, b.upper_punch_pressure) <= 1e-4);
    CHECK(test::rel_diff(a.die_wall_pressure, b.die_wall_pressure) <= 1e-4);
  }
}
