// Warm starts: a recorded path answers only at its own walls, a warm-started run reaches the
// cold run's state, and a warm start that leads nowhere is retried from the predictor.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "ets/app/run_case.h"
#include "ets/io/case_file.h"
#include "ets/protocol/warm_start.h"

namespace {

ets::CaseSpec lattice() {
  return ets::read_case(std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml",
                        {"loading.increments=10", "loading.target_solid_fraction=0.7", "solver.tolerance=1e-9"});
}

// Puts every centre at the box's centre: a start without a valid state.
class Collapsed : public ets::WarmStart {
 public:
  bool start(const ets::Container& next, std::vector<ets::Vec3>& x) const override {
    for (ets::Vec3& p : x) p = 0.5 * (next.lo + next.hi);
    ++calls;
    return true;
  }
  mutable int calls = 0;
};

}  // namespace

TEST_CASE("recorded path: positions at the same walls only", "[protocol][warm-start]") {
  ets::RecordedPath path;
  ets::Bed bed;
  bed.x = {ets::Vec3(0.1, 0.2, 0.3)};
  bed.R0 = {0.05};
  const ets::Container c = ets::Container::box(ets::Vec3(0, 0, 0), ets::Vec3(1, 1, 1));
  path.on_increment({}, bed, {}, c);
  std::vector<ets::Vec3> x = {ets::Vec3::Zero()};
  CHECK(path.start(c, x));
  CHECK(x[0] == bed.x[0]);
  ets::Container moved = c;
  moved.hi.z() -= 1e-9;  // 1e-9 of the height: another increment
  x = {ets::Vec3::Zero()};
  CHECK_FALSE(path.start(moved, x));
  CHECK(x[0] == ets::Vec3::Zero());
  moved.hi.z() = c.hi.z() - 1e-14;  // roundoff of the same walls
  CHECK(path.start(moved, x));
  std::vector<ets::Vec3> two(2, ets::Vec3::Zero());
  CHECK_FALSE(path.start(c, two));  // another bed
}

TEST_CASE("warm-started run reaches the cold run's states; a bad warm start is retried cold",
          "[protocol][warm-start]") {
  const ets::CaseSpec spec = lattice();
  std::ostringstream quiet;
  ets::RecordedPath path;
  const ets::CaseResult cold = ets::compact_case(spec, ets::make_initial_bed(spec), quiet, &path);
  REQUIRE(cold.summary.status == "converged");
  REQUIRE(path.size() == 10);

  // From the cold run's own states: every increment starts at its answer.
  const ets::CaseResult warm = ets::compact_case(spec, ets::make_initial_bed(spec), quiet, nullptr, &path);
  REQUIRE(warm.summary.status == "converged");
  CHECK(warm.summary.warm_starts == 10);
  CHECK(warm.summary.evaluations < cold.summary.evaluations);
  for (std::size_t k = 0; k < cold.rows.size(); ++k)
    CHECK(std::abs(warm.rows[k].upper_punch_pressure - cold.rows[k].upper_punch_pressure) <=
          1e-6 * cold.rows[k].upper_punch_pressure);

  // A start without a valid state fails each time and is retried from the predictor, with no
  // cut-back: the run is the cold run, bit for bit.
  Collapsed bad;
  const ets::CaseResult retried = ets::compact_case(spec, ets::make_initial_bed(spec), quiet, nullptr, &bad);
  REQUIRE(retried.summary.status == "converged");
  CHECK(bad.calls == 10);
  CHECK(retried.summary.warm_starts == 0);
  CHECK(retried.summary.increments_rejected == 10);
  REQUIRE(retried.rows.size() == cold.rows.size());
  for (std::size_t k = 0; k < cold.rows.size(); ++k)
    CHECK(retried.rows[k].upper_punch_pressure == cold.rows[k].upper_punch_pressure);
}
