// The fill: a regression case from `ets bench stability --seed 7` (run 1), where the settle's
// line search let every granule fall through the lower punch (a centre beyond a wall had a
// finite energy) and the bed came back with zero height.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>

#include "ets/protocol/fill.h"
#include "ets/solve/lbfgs.h"

using namespace ets;

TEST_CASE("settling keeps every granule inside the die", "[protocol][fill]") {
  FillOptions o;
  o.count = 25;
  o.diameter_min = 0.5e-3;
  o.diameter_max = 1.0e-3;
  o.seed = 176826032;
  Material m;
  m.hardness = 50e6;
  m.bulk_modulus = 3509562253.0753179;
  m.alpha = 10;
  m.porosity = 0.25;
  m.densification = true;
  LbfgsOptions lo;
  lo.tolerance = 1e-3;
  lo.max_evaluations = 5000;
  Container die = Container::cylinder(0.0018820720577620569, 0.0, 1.0);
  Bed bed;
  std::ostringstream progress;
  o.progress = &progress;
  const FillSummary s = fill_bed(o, m, LbfgsMinimizer(lo), die, bed);
  CHECK(s.settle.converged());
  CHECK(progress.str().find("ets: filled 25 granules, settled: converged, residual ratio") !=
        std::string::npos);
  REQUIRE(bed.size() == 25);
  CHECK(die.hi.z() > die.lo.z() + o.diameter_min);
  for (const Vec3& x : bed.x) CHECK(die.contains(x));

  // A settle out of evaluations is said to be one, on the progress stream as in the summary.
  lo.max_evaluations = 5;
  std::ostringstream cut;
  o.progress = &cut;
  Bed short_bed;
  Container short_die = Container::cylinder(0.0018820720577620569, 0.0, 1.0);
  const FillSummary t = fill_bed(o, m, LbfgsMinimizer(lo), short_die, short_bed);
  CHECK_FALSE(t.settle.converged());
  CHECK(cut.str().find("settled: max_iterations") != std::string::npos);
  CHECK(cut.str().find("(not settled:") != std::string::npos);
}
