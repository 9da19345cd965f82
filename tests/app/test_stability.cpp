// The stability subset of `ets bench stability`: a seeded sweep of small beds over materials,
// size ratios, densification, increments, targets and methods. Every run must converge
// (residual and stagger within tolerance, finite outputs) or stop with a clear status and its
// converged increments on disk; the bench counts anything else as a failure.
#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>

#include "ets/app/bench_stability.h"

TEST_CASE("the stability subset: every run converges or reports", "[app][stability]") {
  ets::StabilityOptions o;
  o.runs = 4;
  o.seed = 1;
  o.particles = 12;
  o.max_increments = 15;
  o.max_seconds = 20.0;  // the bound of each run's compaction; a run that hits it reports
  o.out_dir = (std::filesystem::temp_directory_path() / "ets_stability_test").string();
  std::ostringstream out;
  const ets::StabilityReport r = ets::run_stability(o, out);
  INFO(out.str());
  CHECK(r.runs == 4);
  CHECK(r.converged + r.reported + r.failures == r.runs);
  CHECK(r.failures == 0);
  CHECK(out.str().find("stability: 4 runs, ") != std::string::npos);
  std::filesystem::remove_all(o.out_dir);
}
