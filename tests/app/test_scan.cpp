// `ets scan` and `ets scan-merge`: grid parsing, the point/chain numbering, a scan point against
// a direct run (warm-started or not), sharded-and-merged against unsharded byte for byte, and
// bad input rejected before any simulation.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ets/app/run_case.h"
#include "ets/app/scan.h"
#include "ets/app/scan_grid.h"
#include "ets/app/scan_merge.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "support/cli.h"

namespace {

namespace fs = std::filesystem;

const std::string kLattice = std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Scan points are solved to the case tolerance from different starts (cold, or the chain's
// previous point), so they agree with a direct run to the accuracy of the solve, not to the
// bit. The tests run at tolerance 1e-9: a residual ratio r leaves the punch pressure within
// about r of equilibrium per contact, so 1e-6 relative is 1000× that margin and still
// 1000× below a change of a grid step (which moves the pressure by tens of %).
constexpr double kScanTolerance = 1e-9;
constexpr double kSamePressure = 1e-6;

}  // namespace

TEST_CASE("grid parsing: lists, linear and log ranges, and errors", "[app][scan]") {
  using ets::parse_grid;
  const ets::GridAxis list = parse_grid("material.hardness=1e8,2e8,3.5e8");
  CHECK(list.key == "material.hardness");
  CHECK(list.values == std::vector<double>{1e8, 2e8, 3.5e8});
  const ets::GridAxis lin = parse_grid("material.alpha=2:5:4");
  REQUIRE(lin.values.size() == 4);
  CHECK(lin.values[1] == Approx(3.0).epsilon(1e-15));
  CHECK(lin.values[3] == 5.0);  // hi exactly
  const ets::GridAxis lg = parse_grid("material.bulk_modulus=1e9:1e11:3:log");
  REQUIRE(lg.values.size() == 3);
  CHECK(lg.values[1] == Approx(1e10).epsilon(1e-14));
  CHECK(lg.values[2] == 1e11);
  CHECK(parse_grid("material.beta=3:9:1").values == std::vector<double>{3.0});

  CHECK_THROWS_AS(parse_grid("material.hardness"), ets::InputError);          // no '='
  CHECK_THROWS_AS(parse_grid("material.hardness="), ets::InputError);         // empty
  CHECK_THROWS_AS(parse_grid("material.hardness=1e8,abc"), ets::InputError);  // not a number
  CHECK_THROWS_AS(parse_grid("material.hardness=1e8,,2e8"), ets::InputError);
  CHECK_THROWS_AS(parse_grid("material.hardness=1:2:0"), ets::InputError);    // count < 1
  CHECK_THROWS_AS(parse_grid("material.hardness=1:2:2.5"), ets::InputError);
  CHECK_THROWS_AS(parse_grid("material.hardness=-1:2:3:log"), ets::InputError);
  CHECK_THROWS_AS(parse_grid("material.hardness=1:2:3:cubic"), ets::InputError);
  CHECK_THROWS_AS(parse_grid("hardness=1"), ets::InputError);                 // no section
  CHECK_THROWS_AS(parse_grid("particles.count=10,20"), ets::InputError);      // the shared bed
  CHECK_THROWS_AS(parse_grid("container.radius=1e-3"), ets::InputError);
  CHECK_THROWS_AS(parse_grid("material.alpha=2", {list, ets::GridAxis{"material.alpha", {3}}}),
                  ets::InputError);  // twice
  try {
    parse_grid("material.hardness=1e8,x");
    FAIL("no error");
  } catch (const ets::InputError& e) {
    CHECK(e.key() == "material.hardness");
    CHECK(e.value() == "x");
  }
  CHECK(ets::toml_number(50.0) == "50");
  CHECK(std::stod(ets::toml_number(0.1)) == 0.1);  // 17 digits read back exactly
}

TEST_CASE("scan points: first key fastest, chains along it, shards keep chains", "[app][scan]") {
  const std::vector<ets::GridAxis> axes = {{"a.x", {1, 2, 3}}, {"a.y", {10, 20}}};
  const std::vector<ets::ScanPoint> p = ets::scan_points(axes);
  REQUIRE(p.size() == 6);
  CHECK(p[4].values == std::vector<double>{2, 20});
  CHECK(p[4].chain == 1);
  CHECK(p[4].link == 1);
  const ets::Shard s = ets::parse_shard("1/2");
  CHECK((s.index == 1 && s.count == 2));
  int in = 0;
  for (const ets::ScanPoint& q : p) in += ets::in_shard(q, s);
  CHECK(in == 3);  // chain 1 only
  // Chains of 2 along the first key: [0 1] [2] [3 4] [5].
  const std::vector<ets::ScanPoint> q = ets::scan_points(axes, 2);
  std::vector<int> chains, links;
  for (const ets::ScanPoint& x : q) chains.push_back(x.chain), links.push_back(x.link);
  CHECK(chains == std::vector<int>{0, 0, 1, 2, 2, 3});
  CHECK(links == std::vector<int>{0, 1, 0, 0, 1, 0});
  CHECK_THROWS_AS(ets::parse_shard("2/2"), ets::InputError);
  CHECK_THROWS_AS(ets::parse_shard("1"), ets::InputError);
  CHECK_THROWS_AS(ets::parse_shard("-1/3"), ets::InputError);
}

TEST_CASE("a scan point equals a direct run, cold or warm-started", "[app][scan]") {
  ets::test::ScratchDir dir("scan_direct");
  // A random bed (scaled demo, 40 granules) to D 0.56, where contacts form and change: the
  // warm start from the chain's previous point is a real change of start. The lattice follows.
  const double radius = 5.0e-3 * std::cbrt(40.0 / 1000.0);
  const std::vector<std::string> sets = {
      "particles.count=40", "container.radius=" + std::to_string(radius),
      "loading.target_solid_fraction=0.56", "loading.increments=8",
      "solver.tolerance=" + ets::toml_number(kScanTolerance), "solver.max_seconds=0"};
  for (const std::string& case_path : {std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml", kLattice}) {
    ets::ScanOptions o;
    o.case_path = case_path;
    if (case_path != kLattice) o.sets = sets;
    else o.sets = {"solver.tolerance=" + ets::toml_number(kScanTolerance), "loading.increments=20"};
    o.grids = {"material.hardness=1e8,1.5e8", "material.bulk_modulus=2e10"};
    o.out_dir = (dir.path / fs::path(case_path).stem()).string();
    o.jobs = 1;
    std::ostringstream log;
    const ets::ScanReport r = ets::run_scan(o, log);
    REQUIRE(r.rows.size() == 2);
    REQUIRE(r.converged == 2);
    CHECK(r.rows[0].warm_starts == 0);
    CHECK(r.rows[1].warm_starts > 0);  // the second point started from the first
    for (const ets::ScanRow& row : r.rows) {
      // The direct run: `ets run DIR/bed.toml` with the point's values (the fill settles under
      // the case's own material, so the scan's one bed is the bed of the comparison), cold.
      const std::vector<std::string> overrides = {
          "material.hardness=" + ets::toml_number(row.values[0]),
          "material.bulk_modulus=" + ets::toml_number(row.values[1])};
      const ets::CaseSpec spec = ets::read_case((fs::path(o.out_dir) / "bed.toml").string(), overrides);
      std::ostringstream quiet;
      const ets::CaseResult direct = ets::compact_case(spec, ets::make_initial_bed(spec), quiet);
      REQUIRE(direct.summary.status == "converged");
      REQUIRE(row.final);
      CHECK(row.final->solid_fraction == Approx(direct.rows.back().solid_fraction).epsilon(1e-12));
      const double P = direct.rows.back().upper_punch_pressure;
      CHECK(std::abs(row.final->upper_punch_pressure - P) <= kSamePressure * P);
      CHECK(row.final->residual_ratio <= kScanTolerance);
    }
  }
}

TEST_CASE("scan: sharded then merged equals unsharded, byte for byte", "[app][scan]") {
  ets::test::ScratchDir dir("scan_shards");
  ets::ScanOptions o;
  o.case_path = kLattice;
  o.sets = {"loading.increments=10"};
  o.grids = {"material.hardness=5e7:2e8:3:log", "material.bulk_modulus=5e9,2e10"};
  std::ostringstream log;
  o.out_dir = (dir.path / "whole").string();
  o.jobs = 2;
  REQUIRE(ets::run_scan(o, log).converged == 6);
  std::vector<std::string> shards;
  for (const char* s : {"1/2", "0/2"}) {
    o.shard = s;
    o.jobs = 1;
    o.out_dir = (dir.path / ("shard" + std::string(1, s[0]))).string();
    ets::run_scan(o, log);
    shards.push_back(o.out_dir);
  }
  const fs::path merged = dir.path / "merged";
  CHECK(ets::merge_scans(shards, merged.string(), log) == 6);
  const fs::path whole = dir.path / "whole";
  for (const char* f : {"scan.csv", "scan.json", "bed.csv", "bed.toml"})
    CHECK(slurp(whole / f) == slurp(merged / f));
  for (int p = 0; p < 6; ++p) {
    const std::string name = "curves/000" + std::to_string(p) + "/curve.csv";
    CHECK(!slurp(whole / name).empty());
    CHECK(slurp(whole / name) == slurp(merged / name));
  }
  // A missing shard, or one given twice, is an error naming it.
  CHECK_THROWS_AS(ets::merge_scans({shards[0]}, (dir.path / "m2").string(), log), ets::InputError);
  CHECK_THROWS_AS(ets::merge_scans({shards[0], shards[0]}, (dir.path / "m3").string(), log), ets::InputError);
  CHECK_THROWS_AS(ets::merge_scans({shards[0], whole.string()}, (dir.path / "m4").string(), log), ets::InputError);
}

TEST_CASE("scan: bad input is rejected before any simulation; a failing point is reported", "[app][scan]") {
  ets::test::ScratchDir dir("scan_bad");
  std::ostringstream log;
  auto attempt = [&](std::vector<std::string> grids, const std::string& name) {
    ets::ScanOptions o;
    o.case_path = kLattice;
    o.grids = std::move(grids);
    o.out_dir = (dir.path / name).string();
    return o;
  };
  // Unknown key, and a value that breaks κ > β·H̄ at one point of the product only.
  for (const auto& [grids, key] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"material.hardnes=1e8,2e8"}, "material.hardnes"},
           {{"material.hardness=1e8,4e9", "material.bulk_modulus=2e10,1e10"}, "material.bulk_modulus"}}) {
    const ets::ScanOptions o = attempt(grids, "bad");
    try {
      ets::run_scan(o, log);
      FAIL("no error");
    } catch (const ets::InputError& e) {
      CHECK(std::string(e.what()).find(key) != std::string::npos);
    }
    CHECK(!fs::exists(fs::path(o.out_dir) / "bed.csv"));  // nothing was run
  }
  // Two minimiser iterations cannot solve an increment from a cold start: that point stops
  // after its cut-backs, reported; the scan goes on to the next.
  ets::ScanOptions o = attempt({"solver.max_iterations=2,20000"}, "failing");
  o.case_path = std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml";
  o.sets = {"particles.count=20", "container.radius=" + std::to_string(5.0e-3 * std::cbrt(0.02)),
            "loading.target_solid_fraction=0.45", "loading.increments=3"};
  const ets::ScanReport r = ets::run_scan(o, log);
  REQUIRE(r.rows.size() == 2);
  CHECK(r.rows[0].status == "stopped");
  CHECK(!r.rows[0].message.empty());
  CHECK(r.rows[1].status == "converged");
  CHECK(slurp(fs::path(o.out_dir) / "scan.csv").find("stopped") != std::string::npos);
}
