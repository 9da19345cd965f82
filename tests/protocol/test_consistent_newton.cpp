// Newton–Krylov and FIRE on the consistent forces: from a lagged (one-pass) state Newton
// converges fast to a state the stagger leaves unchanged, it finds the fixed point the stagger
// converges to, and the FIRE relaxation reaches the same fixed point.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "ets/mechanics/potential.h"
#include "ets/protocol/consistent_newton.h"
#include "ets/protocol/consistent_relaxation.h"
#include "ets/protocol/load_stepping.h"
#include "ets/protocol/state_update.h"
#include "ets/solve/lbfgs.h"
#include "support/approx.h"
#include "support/beds.h"
#include "support/loading.h"

using namespace ets;

namespace {

struct Last : IncrementObserver {
  CurveRow row;
  void on_increment(const CurveRow& r, const Bed&, const ParticleState&, const Container&) override {
    row = r;
  }
};

// A jittered 3×3×3 lattice of the demo's granules compacted in a box to D in 8 increments.
struct Lattice {
  static constexpr double kR0 = 0.5e-3;  // mean initial radius of its granules, m
  Bed bed;
  Container box;
  ParticleState state;
  Material material = test::demo_material();
  CompactionSummary summary;
  CurveRow last;  // the last increment
  Lattice(double D, Stagger stagger, double consistent_newton) {
    bed = test::jittered_lattice(3, 1e-3, 0.03, 0.95, 1.05, 11, box);
    LoadSteppingOptions o = test::isotropic_loading(D, 8);
    o.stagger = stagger;
    o.consistent_newton = consistent_newton;
    Last observer;
    summary = compact(bed, box, state, material, LbfgsMinimizer(LbfgsOptions{}), o, observer);
    REQUIRE(summary.completed);
    last = observer.row;
  }
  // PotentialData::force_floor of the run: force_floor(tolerance)·H̄·R̄0².
  double floor() const { return force_floor(1e-6) * material.hardness * kR0 * kR0; }
  // The residual ratio of the consistent forces at bed.x (the state updated there).
  double consistent_residual(ParticleState& st) const {
    const StateUpdateSummary up = update_state(bed, box, material, state.Vpl, st);
    REQUIRE(up.ok);
    PotentialData d{&box, &bed.R0, &st.R, &st.P, nullptr, nullptr, nullptr, floor()};
    return evaluate_potential(d, bed.x).residual_ratio;
  }
  // A consistent Newton solve of the last increment (its committed Vpl) from bed.x, in place,
  // with `st` the state it starts from and returns.
  ConsistentNewtonSummary newton(const ConsistentNewtonOptions& o, ParticleState& st) {
    return solve_consistent(bed, box, material, state.Vpl, st, kR0, floor(), o);
  }
  // That residual ratio from the run's last state, left as it is.
  double start_residual() const {
    ParticleState st = state;
    return consistent_residual(st);
  }
};

}  // namespace

TEST_CASE("consistent Newton converges fast from a lagged state to a fixed point of the stagger",
          "[protocol][consistent_newton]") {
  // One pass per increment (lagged): loaded and impinged, its state not yet consistent.
  Lattice lagged(0.6, Stagger::Lagged, 0.0);
  const std::vector<double> committed = lagged.state.Vpl;  // of the last increment
  const double r0 = lagged.start_residual();
  // One pass per increment leaves the consistent forces far from balance: Newton has work.
  CHECK(r0 > 1e-2);

  ConsistentNewtonOptions o;
  o.target = 1e-10;
  ParticleState state = lagged.state;
  const ConsistentNewtonSummary s =
      solve_consistent(lagged.bed, lagged.box, lagged.material, committed, state,
                       Lattice::kR0, lagged.floor(), o);
  INFO(s.message);
  for (double h : s.history) UNSCOPED_INFO("residual ratio " << h);
  REQUIRE(s.converged);
  CHECK(s.residual_ratio <= 1e-10);
  CHECK(s.history.front() == Approx(r0).epsilon(1e-12));
  CHECK(s.steps <= 6);
  // Quadratic near the solution: each of the last two steps shrinks the residual at least
  // 100-fold (the stagger contracts by ~0.77 per pass where it converges at all).
  const std::size_t k = s.history.size();
  REQUIRE(k >= 3);
  CHECK(s.history[k - 1] <= 1e-2 * s.history[k - 2]);
  CHECK(s.history[k - 2] <= 1e-2 * s.history[k - 3]);

  // The state returned is S(x): updating it again changes nothing, and the frozen pass (with
  // its volume feedback) starts converged, so the stagger stops at its next check.
  ParticleState again = state;
  const StateUpdateSummary up =
      update_state(lagged.bed, lagged.box, lagged.material, committed, again);
  REQUIRE(up.ok);
  CHECK(up.change <= 1e-12);  // the R solve's own tolerance is 1e-14 relative
  PotentialData frozen{&lagged.box, &lagged.bed.R0, &state.R, &state.P, nullptr, &state.Vt,
                       &state.feedback, lagged.floor()};
  CHECK(evaluate_potential(frozen, lagged.bed.x).residual_ratio <= 1e-10);
}

TEST_CASE("consistent Newton with the bounded preconditioner reaches the same fixed point",
          "[protocol][consistent_newton]") {
  // The same solve as above twice: the exact frozen Hessian, then the feedback bounded on the
  // contacts' pattern (stiffness.h). GMRES works harder with the weaker M, Newton not: J·v is
  // differenced either way and each step is solved to the same 1e-3.
  Lattice lagged(0.6, Stagger::Lagged, 0.0);
  const std::vector<Vec3> x0 = lagged.bed.x;
  auto solve = [&](FeedbackCoupling coupling, std::vector<Vec3>& x) {
    ConsistentNewtonOptions o;
    o.target = 1e-10;
    o.preconditioner = coupling;
    lagged.bed.x = x0;
    ParticleState state = lagged.state;
    const ConsistentNewtonSummary s = lagged.newton(o, state);
    x = lagged.bed.x;
    return s;
  };
  std::vector<Vec3> xe, xb;
  const ConsistentNewtonSummary e = solve(FeedbackCoupling::exact, xe);
  const ConsistentNewtonSummary b = solve(FeedbackCoupling::bounded, xb);
  INFO(b.message);
  for (double h : b.history) UNSCOPED_INFO("bounded: residual ratio " << h);
  REQUIRE(e.converged);
  REQUIRE(b.converged);
  CHECK(b.residual_ratio <= 1e-10);
  // Measured: 6 steps either way, 64 state updates exact and 99 bounded.
  CHECK(b.steps <= e.steps + 2);
  CHECK(b.state_updates > e.state_updates);  // the weaker preconditioner is in use
  // One fixed point: both end within the target's reach of each other. Forces of 1e-10 F̄ on
  // contacts of stiffness ~H̄R̄0 move centres by ~1e-10 R̄0; 1e-8 R̄0 leaves 100× (measured:
  // 1.3e-11 R̄0).
  double worst = 0.0;
  for (std::size_t i = 0; i < xe.size(); ++i) worst = std::max(worst, (xe[i] - xb[i]).norm());
  CHECK(worst <= 1e-8 * Lattice::kR0);
}

TEST_CASE("the stagger reaches the same states with and without consistent Newton",
          "[protocol][consistent_newton]") {
  const Lattice with(0.6, Stagger::Converged, 1e-3), without(0.6, Stagger::Converged, 0.0);
  const CurveRow& a = with.last;
  const CurveRow& b = without.last;
  WARN("consistent Newton: " << with.summary.consistent_newton_converged << " of "
                             << with.summary.consistent_newton_runs << " solves converged; passes "
                             << a.passes << " against " << b.passes << " in the last increment");
  CHECK(with.summary.consistent_newton_converged >= 1);  // the case exercises it
  CHECK(without.summary.consistent_newton_runs == 0);
  CHECK(a.residual_ratio <= 1e-6);
  CHECK(a.stagger_change <= 1e-6);
  // Both stop at residual 1e-6 and stagger 1e-6: the same equilibrium to ~1e-5 at worst (as
  // FIRE, L-BFGS and Newton in test_load_stepping.cpp).
  CHECK(test::rel_diff(a.upper_punch_pressure, b.upper_punch_pressure) <= 1e-4);
  CHECK(test::rel_diff(a.die_wall_pressure, b.die_wall_pressure) <= 1e-4);
}

TEST_CASE("a consistent Newton solve stopped short returns its best point once tenfold better",
          "[protocol][consistent_newton]") {
  Lattice lagged(0.6, Stagger::Lagged, 0.0);
  const std::vector<double> committed = lagged.state.Vpl;
  const double r0 = lagged.start_residual();
  REQUIRE(r0 > 1e-2);
  const std::vector<Vec3> x0 = lagged.bed.x;

  // Three steps of a solve that converges quadratically in 6 (above: 0.58 → 0.13, 0.076,
  // 0.0057, then 1e-4 and below): far below the start, short of a target it cannot reach in three.
  ConsistentNewtonOptions o;
  o.target = 1e-10;
  o.newton.max_steps = 3;
  ParticleState state = lagged.state;
  const ConsistentNewtonSummary s =
      solve_consistent(lagged.bed, lagged.box, lagged.material, committed, state,
                       Lattice::kR0, lagged.floor(), o);
  for (double h : s.history) UNSCOPED_INFO("residual ratio " << h);
  REQUIRE_FALSE(s.converged);
  REQUIRE(s.improved);
  CHECK(s.residual_ratio <= 0.1 * r0);
  CHECK(s.residual_ratio == *std::min_element(s.history.begin(), s.history.end()));
  CHECK(lagged.bed.x != x0);
  // The point returned is what it claims: its residual ratio, with `state` its S.
  ParticleState again = state;
  CHECK(lagged.consistent_residual(again) == Approx(s.residual_ratio).epsilon(1e-9));
  for (std::size_t i = 0; i < state.R.size(); ++i)
    CHECK(again.R[i] == Approx(state.R[i]).epsilon(1e-12));  // the R solve's own 1e-14
}

TEST_CASE("a consistent Newton solve stops at its time bound and leaves the bed as it was",
          "[protocol][consistent_newton]") {
  Lattice lagged(0.6, Stagger::Lagged, 0.0);
  const std::vector<Vec3> x0 = lagged.bed.x;
  // A bound shorter than the start's own state update: checked before step 1, it stops there.
  ConsistentNewtonOptions o;
  o.max_seconds = 1e-9;
  ParticleState state = lagged.state;
  const ConsistentNewtonSummary s = lagged.newton(o, state);
  CHECK_FALSE(s.converged);
  CHECK_FALSE(s.improved);
  CHECK(s.message == "time limit of 1e-09 s reached before step 1");
  CHECK(s.steps == 0);
  CHECK(s.factorizations == 0);
  CHECK(s.history.size() == 1);  // the start's residual ratio alone
  CHECK(s.residual_ratio == s.history.front());
  CHECK(lagged.bed.x == x0);
  CHECK(state.R == lagged.state.R);
}

TEST_CASE("the consistent relaxation reaches Newton's fixed point from a lagged state",
          "[protocol][consistent_newton]") {
  Lattice lagged(0.6, Stagger::Lagged, 0.0);
  const std::vector<double> committed = lagged.state.Vpl;
  const double r0 = lagged.start_residual();
  CHECK(r0 > 1e-2);  // as above: work to do

  Bed newton_bed = lagged.bed;
  ParticleState newton_state = lagged.state;
  ConsistentNewtonOptions n;
  n.target = 1e-10;
  REQUIRE(solve_consistent(newton_bed, lagged.box, lagged.material, committed, newton_state,
                           Lattice::kR0, lagged.floor(), n)
              .converged);

  ConsistentRelaxationOptions o;
  o.target = 1e-9;
  {  // Out of time at once: unconverged, and bed and state as they were.
    ConsistentRelaxationOptions late = o;
    late.max_seconds = 1e-12;
    Bed bed = lagged.bed;
    ParticleState st = lagged.state;
    const ConsistentRelaxationSummary t = relax_consistent(
        bed, lagged.box, lagged.material, committed, st, Lattice::kR0, lagged.floor(), late);
    CHECK_FALSE(t.converged);
    CHECK_THAT(t.message, Catch::Contains("time limit"));
    CHECK(bed.x == lagged.bed.x);
    CHECK(st.R == lagged.state.R);
  }
  ParticleState state = lagged.state;
  const ConsistentRelaxationSummary s = relax_consistent(
      lagged.bed, lagged.box, lagged.material, committed, state, Lattice::kR0, lagged.floor(), o);
  INFO(s.message);
  REQUIRE(s.converged);
  WARN("consistent relaxation: " << s.steps << " FIRE steps from residual ratio " << r0);
  CHECK(s.residual_ratio <= 1e-9);
  CHECK(s.state_updates == s.steps + 1);  // one state update per step and one at the start
  // The returned state is S(x): an update at the returned positions gives the relaxation's
  // own residual ratio, to the R solve's 1e-14 (relative) in forces of O(F̄), i.e. ~1e-13 in the
  // ratio, from other R guesses.
  ParticleState again = state;
  CHECK(std::abs(lagged.consistent_residual(again) - s.residual_ratio) <= 1e-12);
  // The lattice has one equilibrium near its start: Newton's. Residual ratios of 1e-9 and 1e-10
  // leave positions uncertain by ~residual × (force / stiffness) ~ 1e-9 R0; 1e-7 R0 allows for
  // the compliance of the softest mode.
  double largest = 0.0;
  for (int i = 0; i < lagged.bed.size(); ++i)
    largest = std::max(largest, (lagged.bed.x[i] - newton_bed.x[i]).norm());
  CHECK(largest <= 1e-7 * Lattice::kR0);
  for (int i = 0; i < lagged.bed.size(); ++i)
    CHECK(test::rel_diff(state.R[i], newton_state.R[i]) <= 1e-8);
}
