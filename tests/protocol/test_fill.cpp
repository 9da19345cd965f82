// The fill: a regression case from `ets bench stability --seed 7` (run 1), where the settle's
// line search let every granule fall through the lower punch (a centre beyond a wall had a
// finite energy) and the bed came back with zero height.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ets/io/case_file.h"
#include "ets/mechanics/potential.h"
#include "ets/protocol/fill.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/load_stepping.h"
#include "ets/protocol/state_update.h"
#include "ets/solve/lbfgs.h"
#include "support/loading.h"

using namespace ets;

namespace {

// A fill of `count` granules (0.9–1.1 mm) in a die of radius `radius` (m), H̄ 50 MPa, κ 7 GPa.
std::string die_fill_case(const std::string& radius, int count) {
  return "[container]\nshape = \"cylinder\"\nradius = " + radius + "\n[particles]\ncount = " +
         std::to_string(count) +
         "\ndiameter_min = 0.9e-3\ndiameter_max = 1.1e-3\n[material]\nhardness = 50e6\n"
         "bulk_modulus = 7e9\n[loading]\ntarget_solid_fraction = 0.6\n";
}

// The upper punch's force at the bed's state (V_pl = V0), N.
double top_force(const InitialBed& b, const Material& material) {
  ParticleState s;
  REQUIRE(update_state(b.bed, b.container, material, starting_plastic_volumes(b.bed, {}, "V0"), s).ok);
  const PotentialData d{&b.container, &b.bed.R0, &s.R, &s.P, nullptr, nullptr, nullptr, 0.0};
  const PotentialResult r = evaluate_potential(d, b.bed.x);
  REQUIRE(r.valid);
  return r.wall_force[static_cast<int>(Wall::Top)];
}

}  // namespace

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

TEST_CASE("the settle's budget is particles.settle_iterations, apart from the passes'",
          "[protocol][fill]") {
  // 40 granules in a 3 mm die: settled within the default budget, not within 5.
  const std::string text = die_fill_case("1.5e-3", 40);
  const InitialBed settled = make_initial_bed(parse_case(text, "fill.toml", {}));
  REQUIRE(settled.fill);
  CHECK(settled.fill->settle.converged());
  CHECK(settled.fill->settle.evaluations > 5);

  // The passes' budget does not reach the settle: the same bed, bit for bit.
  const InitialBed few_passes = make_initial_bed(parse_case(text, "fill.toml", {"solver.max_iterations=5"}));
  REQUIRE(few_passes.fill);
  CHECK(few_passes.fill->settle.converged());
  CHECK(few_passes.bed.x == settled.bed.x);

  const InitialBed cut = make_initial_bed(parse_case(
      text, "fill.toml", {"particles.settle_iterations=5", "solver.max_iterations=1000000"}));
  REQUIRE(cut.fill);
  CHECK_FALSE(cut.fill->settle.converged());
  CHECK(cut.fill->settle.termination == Termination::MaxIterations);
  CHECK(cut.fill->settle.evaluations <= 5);
  // Only the budget differs: the same granules and the same first draws.
  CHECK(cut.bed.R0 == settled.bed.R0);
}

TEST_CASE("a levelled fill settles under the punch: a flat top, the punch balanced",
          "[protocol][fill]") {
  const std::string text = die_fill_case("2.5e-3", 120);
  std::ostringstream poured_line, levelled_line;
  const InitialBed poured = make_initial_bed(parse_case(text, "fill.toml", {}), &poured_line);
  const InitialBed levelled =
      make_initial_bed(parse_case(text, "fill.toml", {"particles.level=true"}), &levelled_line);
  REQUIRE(poured.fill);
  REQUIRE(levelled.fill);
  CHECK(poured.fill->settle.converged());
  CHECK(levelled.fill->settle.converged());  // its residual counts the punch's imbalance
  CHECK(levelled_line.str().find("ets: filled 120 granules, levelled, settled: converged") !=
        std::string::npos);
  CHECK(poured_line.str().find("levelled") == std::string::npos);
  CHECK(levelled.bed.R0 == poured.bed.R0);  // the same addition
  for (const Vec3& x : levelled.bed.x) CHECK(levelled.container.contains(x));
  // Granules whose top lies within 2 % of a radius of the bed's top.
  const auto at_top = [](const InitialBed& b) {
    int n = 0;
    for (int i = 0; i < b.bed.size(); ++i) n += b.bed.x[i].z() + b.bed.R0[i] >= b.container.hi.z() - 1e-5;
    return n;
  };
  const auto height = [](const InitialBed& b) { return b.container.hi.z(); };
  INFO("granules at the top: poured " << at_top(poured) << ", levelled " << at_top(levelled)
       << "; top " << height(poured) << " / " << height(levelled));
  CHECK(at_top(levelled) >= 3);
  CHECK(at_top(levelled) > at_top(poured));
  CHECK(height(levelled) < height(poured));

  // The levelled bed's punch stays where it settled, on the bed and under load; the poured
  // bed's sits on its highest granule's top, above its ball (R < R0 at P̄ = H̄).
  CHECK(levelled.may_start_loaded);
  CHECK_FALSE(poured.may_start_loaded);
  CHECK(height(levelled) < top_of(levelled.bed));
  CHECK(height(poured) == top_of(poured.bed));
  const Material material = parse_case(text, "fill.toml", {}).material;
  CHECK(top_force(levelled, material) > 0.0);
  CHECK(top_force(poured, material) == 0.0);
}

TEST_CASE("a levelled bed's first increment is loaded, a poured bed's loose", "[protocol][fill]") {
  const std::string text = die_fill_case("2.5e-3", 120);
  const CaseSpec spec = parse_case(text, "fill.toml", {});
  auto first_increment = [&](bool level) {
    InitialBed b = make_initial_bed(
        parse_case(text, "fill.toml", {level ? "particles.level=true" : "particles.level=false"}));
    double Vtrue = 0.0;
    for (double R0 : b.bed.R0) Vtrue += spec.material.true_solid_volume(initial_volume(R0));
    LoadSteppingOptions o;
    o.target_solid_fraction = Vtrue / b.container.volume() + 0.005;  // one small step
    o.increments = 1;
    o.may_start_loaded = b.may_start_loaded;
    test::QuietObserver quiet;
    ParticleState state;
    return compact(b.bed, b.container, state, spec.material, LbfgsMinimizer(LbfgsOptions{}), o, quiet);
  };
  const CompactionSummary levelled = first_increment(true), poured = first_increment(false);
  REQUIRE(levelled.completed);
  REQUIRE(poured.completed);
  // Only a loaded increment runs consistent Newton (load_stepping.cpp).
  CHECK(levelled.consistent_newton_runs >= 1);
  CHECK(poured.consistent_newton_runs == 0);
}

TEST_CASE("the Morton numbering: Z-order of cells, ties kept, a permutation that brings neighbours near",
          "[protocol][fill]") {
  // Eight cells of a 2×2×2 block, given in reverse: x is the lowest bit of the code, then y, z.
  Bed corners;
  for (int k = 7; k >= 0; --k) {
    corners.x.push_back(Vec3(0.5 + (k & 1), 0.5 + (k >> 1 & 1), 0.5 + (k >> 2 & 1)));
    corners.R0.push_back(k);  // a label
  }
  order_along_morton_curve(corners, 1.0);
  for (int k = 0; k < 8; ++k) CHECK(corners.R0[k] == k);

  // Two granules in one cell keep their order.
  Bed tie;
  tie.x = {Vec3(0.9, 0.9, 0.9), Vec3(0.1, 0.1, 0.1), Vec3(5.0, 0.0, 0.0)};
  tie.R0 = {1, 2, 3};
  order_along_morton_curve(tie, 1.0);
  CHECK(tie.R0 == std::vector<double>{1, 2, 3});

  // A random cloud: the same granules, and consecutive ones far nearer than before.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  Bed cloud;
  for (int i = 0; i < 4000; ++i) {
    cloud.x.push_back(Vec3(u(rng), u(rng), u(rng)));
    cloud.R0.push_back(i);
  }
  auto mean_step = [](const Bed& b) {
    double sum = 0.0;
    for (int i = 1; i < b.size(); ++i) sum += (b.x[i] - b.x[i - 1]).norm();
    return sum / (b.size() - 1);
  };
  const Bed before = cloud;
  order_along_morton_curve(cloud, 1.0);
  std::vector<double> labels = cloud.R0;
  std::sort(labels.begin(), labels.end());
  CHECK(labels == before.R0);  // a permutation
  for (int i = 0; i < cloud.size(); ++i)
    CHECK(cloud.x[i] == before.x[static_cast<int>(cloud.R0[i])]);  // each centre with its R0
  // Random order: a step of ~0.66 × 20 = 13 cells; along the curve about 1–2 cells.
  WARN("mean step between consecutive granules: " << mean_step(before) << " before, "
                                                  << mean_step(cloud) << " after");
  CHECK(mean_step(cloud) < 0.2 * mean_step(before));
}
