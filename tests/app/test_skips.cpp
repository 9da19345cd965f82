// The skips of issue 4, each switched on and off on a case that exercises it: the Verlet list
// (solver.neighbor_skin) and the symbolic-analysis reuse (solver.reuse_factorization) give the
// same bits, the closed-form cap path (solver.cap_fast_path), the local cells
// (solver.local_cells), the cells rebuilt from their topology (solver.cell_topology) and
// consistent Newton's kept preconditioner (solver.reuse_preconditioner) the same state to the
// solve tolerance. Each prints how often it skipped.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "ets/app/run_case.h"
#include "ets/geometry/ball_clip.h"
#include "ets/io/case_file.h"
#include "support/approx.h"
#include "support/scenes.h"

namespace {

// The demo's granules, 40 of them, in a die that keeps the demo's aspect ratio, to D 0.62 in
// 6 increments: first contact, then loaded increments with caps and impinged contacts.
ets::CaseResult run(const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"particles.count=40", "container.radius=0.00171",
                                  "loading.target_solid_fraction=0.62", "loading.increments=6"};
  all.insert(all.end(), sets.begin(), sets.end());
  const ets::CaseSpec spec = ets::read_case(std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml", all);
  std::ostringstream quiet;
  ets::CaseResult r = ets::compact_case(spec, ets::make_initial_bed(spec), quiet);
  REQUIRE(r.summary.status == "converged");
  REQUIRE(r.rows.size() == 6);
  return r;
}

void same_rows(const ets::CaseResult& a, const ets::CaseResult& b) {
  REQUIRE(a.rows.size() == b.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    CHECK(a.rows[k].upper_punch_pressure == b.rows[k].upper_punch_pressure);
    CHECK(a.rows[k].die_wall_pressure == b.rows[k].die_wall_pressure);
    CHECK(a.rows[k].residual_ratio == b.rows[k].residual_ratio);
    CHECK(a.rows[k].evaluations == b.rows[k].evaluations);
  }
  for (int i = 0; i < a.bed.size(); ++i) CHECK(a.bed.x[i] == b.bed.x[i]);
}

// Both runs solve to residual 1e-6 and stagger 1e-6 from the same start along paths that
// differ by roundoff: the same state to ~1e-5 at worst (as FIRE against L-BFGS).
void same_state(const ets::CaseResult& on, const ets::CaseResult& off) {
  constexpr double kSameState = 1e-4;
  for (std::size_t k = 0; k < on.rows.size(); ++k) {
    INFO("increment " << k + 1);
    CHECK(ets::test::rel_diff(on.rows[k].upper_punch_pressure, off.rows[k].upper_punch_pressure) <= kSameState);
    CHECK(ets::test::rel_diff(on.rows[k].die_wall_pressure, off.rows[k].die_wall_pressure) <= kSameState);
    CHECK(on.rows[k].residual_ratio <= 1e-6);
    CHECK(off.rows[k].residual_ratio <= 1e-6);
  }
  CHECK(on.rows.back().upper_punch_pressure > 0.0);
}

}  // namespace

TEST_CASE("skip: the Verlet list gives the bits of a grid per evaluation", "[app][skips]") {
  const ets::CaseResult on = run({"solver.neighbor_skin=0.5"});
  const ets::CaseResult off = run({"solver.neighbor_skin=0"});
  same_rows(on, off);
  CHECK(off.summary.neighbor_builds == 0);
  // Exercised: far fewer builds than evaluations (one grid each without the list).
  CHECK(on.summary.neighbor_builds > 0);
  CHECK(on.summary.neighbor_builds * 10 < on.summary.evaluations);
  WARN("Verlet list: " << on.summary.neighbor_builds << " builds for " << on.summary.evaluations
                       << " evaluations");
}

TEST_CASE("skip: reusing the symbolic analysis gives the bits of analysing every Hessian",
          "[app][skips]") {
  const ets::CaseResult on = run({"solver.method=\"newton\"", "solver.reuse_factorization=true"});
  const ets::CaseResult off = run({"solver.method=\"newton\"", "solver.reuse_factorization=false"});
  same_rows(on, off);
  // Without reuse, one analysis per factorisation try (>= one per Hessian).
  CHECK(off.summary.symbolic_analyses >= off.summary.hessians);
  CHECK(on.summary.symbolic_analyses > 0);
  CHECK(on.summary.symbolic_analyses < off.summary.symbolic_analyses);
  WARN("symbolic analyses: " << on.summary.symbolic_analyses << " with reuse, "
                             << off.summary.symbolic_analyses << " without, for "
                             << on.summary.hessians << " Hessians");
}

TEST_CASE("skip: local cells give the states of a CGAL tessellation per update", "[app][skips]") {
  const ets::CaseResult on = run({"solver.local_cells=true"});
  const ets::CaseResult off = run({"solver.local_cells=false"});
  // Both runs have exact cells at every update; the cells' clip orders, and so their
  // rounding, may differ where planes tie, and the solves carry that along.
  same_state(on, off);
  // Exercised: with the skip every update after the first clips locally; without it none does.
  CHECK(off.summary.local_updates == 0);
  CHECK(on.summary.local_updates > 0);
  CHECK(on.summary.tessellations == 1);
  CHECK(off.summary.tessellations == on.summary.local_updates + on.summary.tessellations);
  WARN("local cells: " << on.summary.local_updates << " of " << off.summary.tessellations
                       << " state updates without CGAL; cells " << on.summary.seconds.tessellation
                       << " s with, " << off.summary.seconds.tessellation << " s without");
}

TEST_CASE("skip: cells rebuilt from their topology give the states of clipped cells",
          "[app][skips]") {
  const ets::CaseResult on = run({"solver.cell_topology=true"});
  const ets::CaseResult off = run({"solver.cell_topology=false"});
  // A rebuilt cell is the clipped one with other rounding (Cramer's rule at each vertex).
  same_state(on, off);
  // Exercised: most local cells are rebuilt with the skip, none without it.
  CHECK(off.summary.cells_rebuilt == 0);
  CHECK(on.summary.local_updates > 0);
  CHECK(on.summary.cells_rebuilt > 0);
  WARN("cell topology: " << on.summary.cells_rebuilt << " of " << on.summary.cells_exact
                         << " exact cells rebuilt; cells " << on.summary.seconds.tessellation
                         << " s with, " << off.summary.seconds.tessellation << " s without");
}

TEST_CASE("skip: a kept preconditioner gives consistent Newton's states with fewer factorisations",
          "[app][skips]") {
  const ets::CaseResult on = run({"solver.reuse_preconditioner=true"});
  const ets::CaseResult off = run({"solver.reuse_preconditioner=false"});
  // The iterates differ (another M in GMRES); each solve stops at the same tolerance.
  same_state(on, off);
  // Exercised: solves of more than one step, each of them factorising without the skip.
  REQUIRE(off.summary.consistent_newton_steps > off.summary.consistent_newton_runs);
  CHECK(off.summary.consistent_newton_factorizations >= off.summary.consistent_newton_steps);
  CHECK(on.summary.consistent_newton_factorizations > 0);
  CHECK(on.summary.consistent_newton_factorizations < on.summary.consistent_newton_steps);
  WARN("kept preconditioner: " << on.summary.consistent_newton_factorizations
                               << " factorisations for " << on.summary.consistent_newton_steps
                               << " consistent Newton steps (without: "
                               << off.summary.consistent_newton_factorizations << " for "
                               << off.summary.consistent_newton_steps << ")");
}

TEST_CASE("skip: the closed-form caps are the exact path's shape to roundoff", "[app][skips]") {
  SECTION("one ball with three caps that do not meet") {
    const std::vector<ets::ClipPlane> planes = {{ets::Vec3(1, 0, 0), 0.8, 1},
                                                {ets::Vec3(0, 1, 0), 0.7, 2},
                                                {ets::Vec3(0, 0, -1), 0.9, 3}};
    const ets::ClippedBall fast = ets::clip_ball(1.0, planes, true);
    const ets::ClippedBall exact = ets::clip_ball(1.0, planes, false);
    CHECK_FALSE(fast.impinged);
    CHECK(exact.impinged);  // took the polyhedral path
    // The exact path sums disc-polygon areas and solid angles: roundoff of ~10 operations.
    constexpr double kRoundoff = 1e-13;
    CHECK(ets::test::rel_diff(fast.volume, exact.volume) <= kRoundoff);
    CHECK(ets::test::rel_diff(fast.removed_volume, exact.removed_volume) <= 1e-12);
    CHECK(ets::test::rel_diff(fast.free_area, exact.free_area) <= kRoundoff);
    REQUIRE(fast.faces.size() == exact.faces.size());
    for (std::size_t f = 0; f < fast.faces.size(); ++f) {
      CHECK(fast.faces[f].id == exact.faces[f].id);
      CHECK(ets::test::rel_diff(fast.faces[f].area, exact.faces[f].area) <= kRoundoff);
      CHECK((fast.faces[f].centroid - exact.faces[f].centroid).norm() <= kRoundoff);
    }
  }
  SECTION("a compaction") {
    const ets::CaseResult on = run({"solver.cap_fast_path=true"});
    const ets::CaseResult off = run({"solver.cap_fast_path=false"});
    same_state(on, off);
    WARN("closed-form caps: " << on.summary.seconds.geometry << " s of geometry with, "
                              << off.summary.seconds.geometry << " s without");
  }
}
