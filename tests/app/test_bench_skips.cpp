// `ets bench skips` on a tiny bed: one row per configuration, every run converging, the
// bit-identical skips at zero difference, and bad options rejected.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>

#include "ets/app/bench_skips.h"
#include "ets/error.h"

TEST_CASE("bench skips on a tiny bed: rows, ratios, differences", "[app][skips]") {
  ets::SkipsOptions o;
  o.case_path = std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml";
  o.sets = {"particles.count=30", "container.radius=0.00155", "loading.increments=10"};
  o.increments = 2;
  o.repeats = 1;
  std::ostringstream out;
  const ets::SkipsReport r = ets::run_skips_bench(o, out);
  INFO(out.str());
  const char* expect[] = {"none", "neighbor_skin", "cap_fast_path", "reuse_factorization",
                          "local_cells", "cell_topology", "reuse_preconditioner",
                          "linearised_volumes", "roundoff"};
  const bool off[] = {false, true, true, true, true, true, true, false, false};
  REQUIRE(r.rows.size() == 9);
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    const ets::SkipsRow& row = r.rows[k];
    CHECK(row.skip == expect[k]);
    CHECK(row.off == off[k]);
    CHECK(row.status == "converged");
    CHECK(row.increments_done == 2);
    CHECK(row.seconds > 0.0);
    CHECK(row.ratio > 0.0);
    CHECK(row.max_difference >= 0.0);
  }
  CHECK(r.rows[0].ratio == 1.0);
  CHECK(r.rows[0].neighbor_builds > 0);
  CHECK(r.rows[1].neighbor_builds == 0);        // the list off: a grid per evaluation
  CHECK(r.rows[1].max_difference == 0.0);       // the list gives the grid's bits
  CHECK(r.rows[3].max_difference == 0.0);       // no Hessians with L-BFGS: the same run
  CHECK(out.str().find("not exercised") != std::string::npos);
  CHECK(r.rows[0].cells_skipped == 0);          // linearised volumes are off by default
  CHECK(r.rows[0].local_updates > 0);           // local cells after the first update
  CHECK(r.rows[4].local_updates == 0);          // off: CGAL at every update
  CHECK(r.rows[4].tessellations > r.rows[0].tessellations);
  CHECK(r.rows[4].max_difference <= 1e-4);      // exact cells either way: the solve tolerance
  CHECK(r.rows[0].cells_rebuilt > 0);           // cells rebuilt from their topology
  CHECK(r.rows[4].cells_rebuilt == 0);          // no local cells, nothing to rebuild
  CHECK(r.rows[5].cells_rebuilt == 0);          // off: every local cell clipped
  CHECK(r.rows[5].max_difference <= 1e-4);      // the same cells to rounding
  CHECK(r.rows[6].newton_steps == 0);           // loose increments: no consistent Newton,
  CHECK(r.rows[6].max_difference == 0.0);       // so the same run
  CHECK(out.str().find("no consistent Newton steps") != std::string::npos);
  CHECK(r.rows[7].cells_skipped > 0);           // a loose bed: most cells far above V1
  CHECK(r.rows[7].max_difference <= 1e-4);      // the same state (to the solve tolerance)

  o.increments = 11;  // more than the case's schedule
  CHECK_THROWS_AS(ets::run_skips_bench(o, out), ets::InputError);
  o.increments = 1;
  o.repeats = 0;
  CHECK_THROWS_AS(ets::run_skips_bench(o, out), ets::InputError);
}
