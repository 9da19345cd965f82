// Load stepping end to end on small beds: converged increments, the punch force balance the
// residual allows, and FIRE against L-BFGS.
#include <catch2/catch.hpp>

#include <cmath>

#include "ets/mechanics/potential.h"
#include "ets/protocol/load_stepping.h"
#include "ets/protocol/state_update.h"
#include "ets/solve/fire.h"
#include "ets/solve/lbfgs.h"
#include "ets/solve/newton.h"
#include "support/approx.h"
#include "support/beds.h"
#include "support/loading.h"

using namespace ets;

namespace {

struct Rows : IncrementObserver {
  std::vector<CurveRow> rows;
  std::vector<int> cutbacks;
  std::vector<std::string> reasons;
  void on_increment(const CurveRow& r, const Bed&, const ParticleState&, const Container&) override {
    rows.push_back(r);
  }
  void on_cutback(int, int n, const std::string& reason) override {
    cutbacks.push_back(n);
    reasons.push_back(reason);
  }
};

// Eight granules in a die of radius 1.6 mm: two layers of four, slightly jittered.
Bed small_die_bed(Container& die) {
  Bed bed;
  std::mt19937_64 rng(4);
  const double r = 0.5e-3;
  for (int layer = 0; layer < 2; ++layer)
    for (int q = 0; q < 4; ++q) {
      const double phi = M_PI / 2 * q + layer * M_PI / 4;
      bed.x.push_back(Vec3(0.75e-3 * std::cos(phi), 0.75e-3 * std::sin(phi), r + layer * 1.6 * r) +
                      2e-5 * Vec3(test::uniform(rng, -1, 1), test::uniform(rng, -1, 1), 0));
      bed.R0.push_back(r * test::uniform(rng, 0.95, 1.05));
    }
  double top = 0;
  for (int i = 0; i < bed.size(); ++i) top = std::max(top, bed.x[i].z() + bed.R0[i]);
  die = Container::cylinder(1.6e-3, 0.0, top);
  return bed;
}

}  // namespace

TEST_CASE("a punch step past the centres of a loose bed is cut back and says why",
          "[protocol][load_stepping]") {
  Container die;
  Bed bed = small_die_bed(die);  // top layer's centres 0.5 mm below the punch
  const double z_centres = bed.x.back().z();
  ParticleState state;
  LoadSteppingOptions o;
  // One increment to D 0.32 moves the punch from 1.8 to ~1.25 mm, below those centres.
  o.target_solid_fraction = 0.32;
  o.increments = 1;
  Rows rows;
  const CompactionSummary s =
      compact(bed, die, state, test::demo_material(), LbfgsMinimizer(LbfgsOptions{}), o, rows);
  REQUIRE(s.completed);
  CHECK(die.hi.z() < z_centres);  // the step did pass them
  REQUIRE(!rows.reasons.empty());
  CHECK_THAT(rows.reasons.front(), Catch::Contains("is outside the container its walls moved to"));
  CHECK(rows.rows.back().residual_ratio <= o.tolerance);
}

TEST_CASE("a small die run converges and the punch forces balance", "[protocol][load_stepping]") {
  Container die;
  Bed bed = small_die_bed(die);
  ParticleState state;
  LoadSteppingOptions o;
  o.target_solid_fraction = 0.55;
  o.increments = 8;
  Rows rows;
  const LbfgsMinimizer lbfgs(LbfgsOptions{});
  const CompactionSummary s = compact(bed, die, state, test::demo_material(), lbfgs, o, rows);
  REQUIRE(s.completed);
  REQUIRE(rows.rows.size() == 8);
  const CurveRow& last = rows.rows.back();
  CHECK(last.solid_fraction == Approx(0.55).epsilon(1e-12));
  CHECK(last.residual_ratio <= o.tolerance);
  CHECK(last.stagger_change <= o.stagger_tol);
  CHECK(last.upper_punch_pressure > 0.0);
  // Σ_i f_iz = F_bottom − F_top (die faces push horizontally), so the punch forces may differ
  // by at most N · max|f_i| = N · residual · F̄.
  const PotentialData data{&die, &bed.R0, &state.R, &state.P, nullptr};
  const PotentialResult r = evaluate_potential(data, bed.x);
  const double top = r.wall_force[int(Wall::Top)], bottom = r.wall_force[int(Wall::Bottom)];
  CHECK(std::abs(top - bottom) <= bed.size() * r.residual_ratio * r.mean_force);
  CHECK(last.lower_punch_pressure == Approx(last.upper_punch_pressure).epsilon(1e-4));
}

TEST_CASE("a lagged increment is one pass at the last increment's state, then one update (§7)",
          "[protocol][load_stepping]") {
  // §7 with stagger = "lagged": move the walls, minimise Π with the P̄ and R of the last
  // update frozen, update once. So each reported state is the update of its positions, and
  // those positions minimise the Π of the state before (no volume feedback, no update at the
  // predicted positions, the pass solved to the tolerance and not to the stagger's forcing).
  struct States : IncrementObserver {
    std::vector<std::vector<Vec3>> x;
    std::vector<ParticleState> state;
    std::vector<Container> walls;
    void on_increment(const CurveRow&, const Bed& b, const ParticleState& s, const Container& c) override {
      x.push_back(b.x);
      state.push_back(s);
      walls.push_back(c);
    }
  };
  Container die;
  Bed bed = small_die_bed(die);
  const Bed initial = bed;
  const Container initial_die = die;
  const Material mat = test::demo_material();
  LoadSteppingOptions o;
  o.target_solid_fraction = 0.6;
  o.increments = 6;
  o.stagger = Stagger::Lagged;
  ParticleState state;
  States seen;
  const LbfgsMinimizer lbfgs(LbfgsOptions{});
  const CompactionSummary s = compact(bed, die, state, mat, lbfgs, o, seen);
  REQUIRE(s.completed);
  REQUIRE(s.increments_rejected == 0);
  REQUIRE(seen.x.size() == 6);
  // One update for the initial bed and one per increment (the converged stagger has two at
  // least: the predicted positions', then each pass's).
  CHECK(s.tessellations + s.local_updates == 1 + 6);

  std::vector<double> committed = starting_plastic_volumes(initial, {}, "the test's Vpl");
  ParticleState before;
  REQUIRE(update_state(initial, initial_die, mat, committed, before).ok);
  double mean_R0 = 0.0;
  for (double r : initial.R0) mean_R0 += r / initial.size();
  const double floor = force_floor(o.tolerance) * mat.hardness * mean_R0 * mean_R0;
  int loaded = 0;
  for (std::size_t k = 0; k < seen.x.size(); ++k) {
    INFO("increment " << k + 1);
    Bed at = initial;
    at.x = seen.x[k];
    // The pass: the frozen Π of the state before, at these walls, is in balance.
    const PotentialData frozen{&seen.walls[k], &at.R0, &before.R, &before.P, nullptr, nullptr,
                               nullptr, floor};
    const PotentialResult r = evaluate_potential(frozen, at.x);
    REQUIRE(r.valid);
    CHECK(r.residual_ratio <= o.tolerance);
    loaded += r.wall_force[int(Wall::Top)] > 0.0;
    // The update: the reported state is that of these positions.
    ParticleState updated = before;
    REQUIRE(update_state(at, seen.walls[k], mat, committed, updated).ok);
    for (int i = 0; i < at.size(); ++i) {
      CHECK(seen.state[k].R[i] == Approx(updated.R[i]).epsilon(1e-12));
      CHECK(seen.state[k].P[i] == Approx(updated.P[i]).epsilon(1e-12));
    }
    before = seen.state[k];
    committed = before.Vpl;
  }
  CHECK(loaded >= 3);  // the feedback and the stagger's forcing would have had a say
}

TEST_CASE("FIRE, L-BFGS and Newton reach the same final state", "[protocol][load_stepping]") {
  auto run = [](const Minimizer& m) {
    Container box;
    Bed bed = test::jittered_lattice(2, 1e-3, 0.02, 0.98, 1.02, 7, box);
    ParticleState state;
    const LoadSteppingOptions o = test::isotropic_loading(0.8, 6);
    Material mat = test::demo_material();
    mat.porosity = 0.0;
    Rows rows;
    const CompactionSummary s = compact(bed, box, state, mat, m, o, rows);
    REQUIRE(s.completed);
    return rows.rows.back();
  };
  const CurveRow fire = run(FireMinimizer(FireOptions{}));
  const CurveRow lbfgs = run(LbfgsMinimizer(LbfgsOptions{}));
  CHECK(fire.upper_punch_pressure > 0.0);
  // Both stop at residual 1e-6 and stagger 1e-6: the same equilibrium to ~1e-5 at worst.
  CHECK(test::rel_diff(fire.upper_punch_pressure, lbfgs.upper_punch_pressure) <= 1e-4);
  CHECK(test::rel_diff(fire.die_wall_pressure, lbfgs.die_wall_pressure) <= 1e-4);
  NewtonOptions tight;
  tight.tolerance = 1e-10;  // Newton has no energy-precision floor: it goes far below 1e-6
  const CurveRow newton = run(NewtonMinimizer(tight));
  CHECK(test::rel_diff(newton.upper_punch_pressure, lbfgs.upper_punch_pressure) <= 1e-4);
  CHECK(test::rel_diff(newton.die_wall_pressure, lbfgs.die_wall_pressure) <= 1e-4);
  CHECK(newton.solve_residual_ratio <= 1e-10);
  // Quadratic convergence: a few Newton steps per pass where L-BFGS needs tens of evaluations.
  CHECK(newton.evaluations < lbfgs.evaluations);
}

TEST_CASE("force control reaches the state displacement control reaches at that pressure",
          "[protocol][load_stepping]") {
  // Without densification the model has no history (Vpl = V0), so the equilibrium at a given
  // punch position does not depend on the path: a force-controlled run to the pressure that
  // displacement control measured must end at the same solid fraction.
  Material mat = test::demo_material();
  mat.porosity = 0.0;
  mat.densification = false;
  auto run = [&](const LoadSteppingOptions& o, Bed& bed, Container& die) {
    bed = small_die_bed(die);
    ParticleState state;
    Rows rows;
    const LbfgsMinimizer lbfgs(LbfgsOptions{});
    const CompactionSummary s = compact(bed, die, state, mat, lbfgs, o, rows);
    REQUIRE(s.completed);
    return rows.rows.back();
  };
  LoadSteppingOptions displacement;
  displacement.target_solid_fraction = 0.72;
  displacement.increments = 8;
  Bed bed_d, bed_f;
  Container die_d, die_f;
  const CurveRow d = run(displacement, bed_d, die_d);
  REQUIRE(d.upper_punch_pressure > 0.0);
  LoadSteppingOptions force = displacement;
  force.control = Control::Force;
  force.target_pressure = d.upper_punch_pressure;
  const CurveRow f = run(force, bed_f, die_f);
  CHECK(f.upper_punch_pressure == Approx(d.upper_punch_pressure).epsilon(1e-5));
  // Both at residual 1e-6: the punch position agrees to ~1e-6 of the bed's compliance.
  CHECK(f.solid_fraction == Approx(d.solid_fraction).epsilon(1e-4));
  CHECK(f.residual_ratio <= force.tolerance);
}

TEST_CASE("adaptive increments grow on easy steps and end exactly at the target",
          "[protocol][load_stepping]") {
  Material mat = test::demo_material();
  mat.porosity = 0.0;
  mat.densification = false;  // no history: both runs must end in the same state
  auto run = [&](const LoadSteppingOptions& o) {
    Container box;
    Bed bed = test::jittered_lattice(2, 1e-3, 0.02, 0.98, 1.02, 7, box);
    ParticleState state;
    Rows rows;
    const CompactionSummary s = compact(bed, box, state, mat, LbfgsMinimizer(LbfgsOptions{}), o, rows);
    REQUIRE(s.completed);
    for (const CurveRow& r : rows.rows) CHECK(r.residual_ratio <= o.tolerance);
    return rows.rows;
  };
  LoadSteppingOptions fixed = test::isotropic_loading(0.8, 24);
  LoadSteppingOptions adaptive = fixed;
  adaptive.adaptive = true;
  adaptive.min_step = 1e-3;
  adaptive.max_step = 0.2;
  const auto a = run(adaptive), f = run(fixed);
  CHECK(a.size() < f.size());  // the lattice converges in a few passes: the step grows
  CHECK(a.back().solid_fraction == Approx(0.8).epsilon(1e-12));
  // The work-precision bench on the lattice (tests/app/test_work_precision.cpp, numerics.md)
  // puts a converged stagger at tolerance 1e-6 within 100 × the tolerance of its reference
  // whatever the step (5 or 10 increments alike): the error that predicts for any step size.
  CHECK(test::rel_diff(a.back().upper_punch_pressure, f.back().upper_punch_pressure) <=
        100.0 * fixed.tolerance);
  for (std::size_t k = 1; k < a.size(); ++k) {  // each step at most max_step in D
    CHECK(a[k].solid_fraction > a[k - 1].solid_fraction);
    CHECK(a[k].solid_fraction - a[k - 1].solid_fraction <= adaptive.max_step + 1e-12);
  }
}

TEST_CASE("a run past its time bound stops at once and keeps what converged",
          "[protocol][load_stepping]") {
  Container die;
  Bed bed = small_die_bed(die);
  ParticleState state;
  LoadSteppingOptions o;
  o.target_solid_fraction = 0.55;
  o.increments = 8;
  o.max_seconds = 1e-9;  // spent before the first pass
  Rows rows;
  const CompactionSummary s = compact(bed, die, state, test::demo_material(), LbfgsMinimizer(LbfgsOptions{}), o, rows);
  CHECK_FALSE(s.completed);
  CHECK(s.timed_out);
  CHECK(s.message.find("time limit") != std::string::npos);
  CHECK(rows.cutbacks.empty());  // no retries once the time is out
  CHECK(rows.rows.empty());
}

TEST_CASE("a target below the initial solid fraction is an input error", "[protocol][load_stepping]") {
  Container die;
  Bed bed = small_die_bed(die);
  ParticleState state;
  LoadSteppingOptions o;
  o.target_solid_fraction = 0.05;
  Rows rows;
  const LbfgsMinimizer lbfgs(LbfgsOptions{});
  REQUIRE_THROWS_WITH(compact(bed, die, state, test::demo_material(), lbfgs, o, rows),
                      Catch::Contains("loading.target_solid_fraction") &&
                          Catch::Contains("initial solid fraction"));
}

// Minimises normally for its first `healthy` calls, fails for `failed` calls (one pass with
// all its restarts: the increment is cut back), minimises normally for `again` more (a sub-step
// of the cut-back increment converges), then always fails.
class FailingAfter : public Minimizer {
 public:
  FailingAfter(const Minimizer& inner, int healthy, int failed, int again)
      : inner_(inner), healthy_(healthy), failed_(failed), again_(again) {}
  MinimizerSummary minimize_to(Objective& objective, Eigen::VectorXd& x, double tolerance) const override {
    const int call = calls_++;
    const int back = healthy_ + failed_;
    if (call < healthy_ || (call >= back && call < back + again_))
      return inner_.minimize_to(objective, x, tolerance);
    MinimizerSummary s;
    s.termination = Termination::Failed;
    s.message = "made to fail";
    s.residual_ratio = 1.0;
    return s;
  }
  double tolerance() const override { return inner_.tolerance(); }

 private:
  const Minimizer& inner_;
  int healthy_, failed_, again_;
  mutable int calls_ = 0;
};

TEST_CASE("a failing increment is cut back five times, then the run stops", "[protocol][load_stepping]") {
  Container die;
  Bed bed = small_die_bed(die);
  ParticleState state;
  LoadSteppingOptions o;
  o.target_solid_fraction = 0.55;
  o.increments = 8;
  Rows rows;
  const LbfgsMinimizer lbfgs(LbfgsOptions{});
  // kMaxRestarts + 1 = 11 failed calls fail one pass.
  const FailingAfter failing(lbfgs, 12, 11, 3);  // a few increments, then a failing one
  const CompactionSummary s = compact(bed, die, state, test::demo_material(), failing, o, rows);
  CHECK_FALSE(s.completed);
  CHECK_THAT(s.message, Catch::Contains("cut-backs") && Catch::Contains("made to fail"));
  REQUIRE(rows.cutbacks.size() >= 6);  // the one-off failure, then the final run of them
  CHECK(rows.cutbacks.back() == 6);
  // Increments before the failing one stay reported, and the run ends in the state of the
  // last of them (not of a converged sub-step of the failed increment).
  REQUIRE(!rows.rows.empty());
  CHECK(static_cast<int>(rows.rows.size()) == s.increments_done);
  CHECK(die.hi.z() == rows.rows.back().punch_position);
}
