// The OpenMP kernels give the same bits with 1 and 2 threads (issue 4: "with several threads,
// forces and Hessians match the single-threaded results bit for bit"): cell volumes and the
// state update, the Verlet list, the potential (energy, forces, wall forces, F̄) and the
// Hessian, on a poured die bed squeezed until its contacts impinge, and on a compressed lattice
// in a box. The comparison is exact (==), not to a tolerance: every kernel writes per-particle
// slots that are summed serially in index order, so a kernel that summed across threads in
// another order (an OpenMP reduction on doubles) or raced on a shared slot would fail here.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "ets/geometry/laguerre.h"
#include "ets/io/case_file.h"
#include "ets/mechanics/contact_planes.h"
#include "ets/mechanics/neighbor_list.h"
#include "ets/mechanics/potential.h"
#include "ets/mechanics/stiffness.h"
#include "ets/parallel.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/state_update.h"
#include "support/scenes.h"

using namespace ets;

namespace {

// Restores the thread count of the other tests.
struct ThreadCount {
  int saved = thread_count();
  ~ThreadCount() { set_thread_count(saved); }
};

void same(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  INFO(what);
  REQUIRE(a.size() == b.size());
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += !(a[i] == b[i]);
  CHECK(differ == 0);
}

void same(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const char* what) {
  INFO(what);
  REQUIRE(a.size() == b.size());
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += !(a[i] == b[i]);
  CHECK(differ == 0);
}

void same(const PotentialResult& a, const PotentialResult& b) {
  CHECK(a.valid == b.valid);
  CHECK(a.energy == b.energy);
  same(a.force, b.force, "forces");
  for (int w = 0; w < kWallCount; ++w) CHECK(a.wall_force[w] == b.wall_force[w]);
  CHECK(a.mean_force == b.mean_force);
  CHECK(a.max_force == b.max_force);
  CHECK(a.residual_ratio == b.residual_ratio);
  CHECK(a.contacts == b.contacts);
  CHECK(a.impinged == b.impinged);
}

void same(const StiffnessResult& a, const StiffnessResult& b) {
  REQUIRE(a.valid == b.valid);
  CHECK(a.differenced == b.differenced);
  REQUIRE(a.K.nonZeros() == b.K.nonZeros());
  REQUIRE(a.K.outerSize() == b.K.outerSize());
  int differ = 0;
  for (int c = 0; c <= a.K.outerSize(); ++c) differ += a.K.outerIndexPtr()[c] != b.K.outerIndexPtr()[c];
  for (Eigen::Index k = 0; k < a.K.nonZeros(); ++k)
    differ += a.K.innerIndexPtr()[k] != b.K.innerIndexPtr()[k] || !(a.K.valuePtr()[k] == b.K.valuePtr()[k]);
  CHECK(differ == 0);
}

// Potential and Hessian with 1 and with 2 threads at x.
void check_mechanics(const PotentialData& data, const std::vector<Vec3>& x, int min_impinged) {
  ThreadCount restore;
  set_thread_count(1);
  const PotentialResult p1 = evaluate_potential(data, x);
  const StiffnessResult k1 = stiffness_matrix(data, x);
  set_thread_count(2);
  REQUIRE(thread_count() == 2);
  const PotentialResult p2 = evaluate_potential(data, x);
  const StiffnessResult k2 = stiffness_matrix(data, x);
  // Three threads split the cells into uneven blocks for the potential's counting sort of
  // the incoming faces (oversubscribed on two cores, which changes nothing but the time).
  set_thread_count(3);
  const PotentialResult p3 = evaluate_potential(data, x);
  REQUIRE(p1.valid);
  REQUIRE(k1.valid);
  CHECK(p1.impinged >= min_impinged);
  CHECK(k1.differenced >= min_impinged);
  same(p1, p2);
  same(p1, p3);
  same(k1, k2);
}

}  // namespace

TEST_CASE("parallel kernels: a squeezed die bed gives the same bits with 1 and 2 threads",
          "[parallel]") {
  // The demo's granules, 150 of them in a die scaled to keep the demo's aspect ratio, poured,
  // then squeezed affinely to 70 % of the bed height (D ≈ 0.77) so that the state update makes contacts impinge.
  constexpr int kGranules = 150;
  static_assert(kGranules >= kMinParallelParticles, "a smaller bed runs on one thread");
  const double radius = 5.0e-3 * std::cbrt(kGranules / 1000.0);
  const CaseSpec spec = read_case(std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml",
                                  {"particles.count=" + std::to_string(kGranules),
                                   "container.radius=" + std::to_string(radius)});
  InitialBed initial = make_initial_bed(spec);
  Bed& bed = initial.bed;
  Container container = initial.container;
  constexpr double kSqueeze = 0.7;
  container.hi.z() *= kSqueeze;
  for (Vec3& p : bed.x) p.z() *= kSqueeze;
  std::vector<double> Vpl(bed.size());
  for (int i = 0; i < bed.size(); ++i) Vpl[i] = initial_volume(bed.R0[i]);

  ThreadCount restore;
  set_thread_count(1);
  const LaguerreCells c1 = laguerre_cells(bed.x, bed.R0, container);
  ParticleState s1;
  const StateUpdateSummary u1 = update_state(bed, container, spec.material, Vpl, s1);
  set_thread_count(2);
  const LaguerreCells c2 = laguerre_cells(bed.x, bed.R0, container);
  ParticleState s2;
  const StateUpdateSummary u2 = update_state(bed, container, spec.material, Vpl, s2);
  REQUIRE(u1.ok);
  REQUIRE(u2.ok);

  SECTION("cell volumes and the state update") {
    same(c1.volume, c2.volume, "cell volumes");
    same(c1.circumradius, c2.circumradius, "circumradii");
    CHECK(c1.neighbors == c2.neighbors);
    same(s1.V, s2.V, "V");
    same(s1.P, s2.P, "P");
    same(s1.Vpl, s2.Vpl, "Vpl");
    same(s1.R, s2.R, "R");
    same(s1.Vt, s2.Vt, "Vt");
    same(s1.feedback, s2.feedback, "feedback");
    CHECK(s1.filled == s2.filled);
    CHECK(u1.change == u2.change);
    CHECK(u1.volume_change == u2.volume_change);
    // A second update (finite changes, warm-started R solves) as in a stagger pass.
    for (Vec3& p : bed.x) p.z() *= 0.999;
    container.hi.z() *= 0.999;
    // It clips local cells (seeded by the first update's circumradii) and hands its shapes on.
    std::vector<ClippedBall> shapes1, shapes2;
    StateUpdateOptions o1, o2;
    o1.shapes = &shapes1;
    o2.shapes = &shapes2;
    std::vector<CellTopology> topologies1, topologies2;  // left by these clips, for the next
    o1.topologies = &topologies1;
    o2.topologies = &topologies2;
    set_thread_count(1);
    const StateUpdateSummary v1 = update_state(bed, container, spec.material, Vpl, s1, o1);
    set_thread_count(2);
    const StateUpdateSummary v2 = update_state(bed, container, spec.material, Vpl, s2, o2);
    REQUIRE(v1.ok);
    CHECK_FALSE(v1.tessellated);
    CHECK(v1.change > 0.0);
    CHECK(v1.change == v2.change);
    CHECK(v1.volume_change == v2.volume_change);
    same(s1.R, s2.R, "R after a second update");
    same(s1.V, s2.V, "V of local cells");
    same(s1.circumradius, s2.circumradius, "circumradii of local cells");
    REQUIRE(shapes1.size() == shapes2.size());
    for (std::size_t i = 0; i < shapes1.size(); ++i) {
      CHECK(shapes1[i].volume == shapes2[i].volume);
      CHECK(shapes1[i].free_area == shapes2[i].free_area);
      CHECK(shapes1[i].faces.size() == shapes2[i].faces.size());
    }
    PotentialData given{&container, &bed.R0, &s1.R, &s1.P, nullptr, nullptr, nullptr, 0.0};
    given.shapes = &shapes1;
    set_thread_count(1);
    const PotentialResult f1 = evaluate_potential(given, bed.x);
    set_thread_count(2);
    const PotentialResult f2 = evaluate_potential(given, bed.x);
    REQUIRE(f1.valid);
    CHECK(f1.energy == f2.energy);
    for (int i = 0; i < bed.size(); ++i) CHECK(f1.force[i] == f2.force[i]);

    // A third update rebuilds most cells from the topologies of the second.
    for (Vec3& p : bed.x) p.z() *= 0.9995;
    container.hi.z() *= 0.9995;
    set_thread_count(1);
    const StateUpdateSummary w1 = update_state(bed, container, spec.material, Vpl, s1, o1);
    set_thread_count(2);
    const StateUpdateSummary w2 = update_state(bed, container, spec.material, Vpl, s2, o2);
    REQUIRE(w1.ok);
    CHECK(v1.cells_rebuilt == 0);
    CHECK(w1.cells_rebuilt > bed.size() / 2);
    CHECK(w1.cells_rebuilt == w2.cells_rebuilt);
    same(s1.V, s2.V, "V of rebuilt cells");
    same(s1.R, s2.R, "R of rebuilt cells");
  }

  SECTION("potential and Hessian, with the volume feedback") {
    double mean_R0 = 0.0;
    for (double r : bed.R0) mean_R0 += r / bed.size();
    const PotentialData data{&container, &bed.R0, &s1.R, &s1.P, nullptr, &s1.Vt, &s1.feedback,
                             force_floor(spec.solver.tolerance) * spec.material.hardness * mean_R0 * mean_R0};
    check_mechanics(data, bed.x, kGranules / 10);
  }

  SECTION("the Verlet list: the same lists with 1, 2 and 3 threads") {
    const std::vector<double> cutoff = interaction_cutoffs(bed.R0, s1.R);
    const double skin = 0.3 * bed.R0[0];
    std::vector<std::vector<int>> lists;
    for (int threads : {1, 2, 3}) {
      set_thread_count(threads);
      NeighborList list(skin);
      REQUIRE(list.update(bed.x, cutoff));
      std::vector<int> flat;
      for (int i = 0; i < bed.size(); ++i) {
        flat.push_back(-1);  // separates the particles' lists
        flat.insert(flat.end(), list.begin(i), list.end(i));
      }
      lists.push_back(flat);
    }
    CHECK(lists[0].size() > static_cast<std::size_t>(10 * kGranules));  // ~10+ neighbours each
    CHECK(lists[0] == lists[1]);
    CHECK(lists[0] == lists[2]);
  }

  SECTION("an invalid configuration is invalid for every thread count") {
    const PotentialData data{&container, &bed.R0, &s1.R, &s1.P};
    std::vector<Vec3> x = bed.x;
    x[kGranules / 2].z() = container.hi.z() * 1.01;  // a centre above the punch
    set_thread_count(1);
    const PotentialResult p1 = evaluate_potential(data, x);
    const StiffnessResult k1 = stiffness_matrix(data, x);
    set_thread_count(2);
    const PotentialResult p2 = evaluate_potential(data, x);
    CHECK_FALSE(p1.valid);
    same(p1, p2);
    CHECK_FALSE(k1.valid);
    CHECK_FALSE(stiffness_matrix(data, x).valid);
  }
}

TEST_CASE("parallel kernels: a compressed lattice in a box gives the same bits", "[parallel]") {
  // 6³ = 216 particles, R up to 1.3 R0 (impinged caps), P̄ varying per particle.
  test::Scene s;
  s.bed = test::jittered_lattice(6, 1.0, 0.08, 0.9, 1.1, 5, s.container);
  std::mt19937_64 rng(6);
  for (int i = 0; i < s.bed.size(); ++i) {
    s.R.push_back(s.bed.R0[i] * 1.3 * test::uniform(rng, 0.97, 1.03));
    s.P.push_back(test::uniform(rng, 0.8, 1.5));
  }
  REQUIRE(s.bed.size() >= kMinParallelParticles);  // a smaller bed runs on one thread
  check_mechanics(s.data(), s.bed.x, s.bed.size() / 4);
}
