// The fill: a regression case from `ets bench stability --seed 7` (run 1), where the settle's
// line search let every granule fall through the lower punch (a centre beyond a wall had a
// finite energy) and the bed came back with zero height.
#include <catch2/catch.hpp>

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
  const FillSummary s = fill_bed(o, m, LbfgsMinimizer(lo), die, bed);
  CHECK(s.settle.converged());
  REQUIRE(bed.size() == 25);
  CHECK(die.hi.z() > die.lo.z() + o.diameter_min);
  for (const Vec3& x : bed.x) CHECK(die.contains(x));
}
