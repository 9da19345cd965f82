// The Verlet list of the reuse skip: always a superset of the pairs within the cutoffs, rebuilt
// only when a displacement or a growing cutoff could have brought in a pair it lacks, and the
// contact planes it gives are the grid's, in the same order (the potential and Hessian with
// it have the same bits).
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "ets/mechanics/contact_planes.h"
#include "ets/mechanics/neighbor_list.h"
#include "ets/mechanics/stiffness.h"
#include "support/approx.h"
#include "support/scenes.h"

using namespace ets;

namespace {

// Every pair within cutoff_i (brute force) is in i's list.
int missing_pairs(const NeighborList& list, const std::vector<Vec3>& x, const std::vector<double>& cutoff) {
  int missing = 0;
  for (int i = 0; i < static_cast<int>(x.size()); ++i)
    for (int j = 0; j < static_cast<int>(x.size()); ++j) {
      if (j == i || !((x[j] - x[i]).norm() < cutoff[i])) continue;
      missing += !std::binary_search(list.begin(i), list.end(i), j);
    }
  return missing;
}

}  // namespace

TEST_CASE("the Verlet list holds every pair within the cutoffs and rebuilds only when it must",
          "[mechanics][neighbor_list]") {
  std::mt19937_64 rng(11);
  constexpr int kPoints = 300;
  std::vector<Vec3> x(kPoints);
  std::vector<double> cutoff(kPoints);
  for (int i = 0; i < kPoints; ++i) {
    x[i] = Vec3(test::uniform(rng, 0, 10), test::uniform(rng, 0, 10), test::uniform(rng, 0, 10));
    cutoff[i] = test::uniform(rng, 0.8, 1.2);
  }
  constexpr double kSkin = 0.3;
  NeighborList list(kSkin);
  CHECK(list.update(x, cutoff));
  CHECK(missing_pairs(list, x, cutoff) == 0);
  for (int i = 0; i < kPoints; ++i) CHECK(std::is_sorted(list.begin(i), list.end(i)));

  // Random walks of 0.02 per step: the list is kept while the two largest displacements stay
  // within the skin, and holds every pair at every step either way.
  int rebuilds = 0;
  for (int step = 0; step < 60; ++step) {
    for (Vec3& p : x)
      p += 0.02 * Vec3(test::uniform(rng, -1, 1), test::uniform(rng, -1, 1), test::uniform(rng, -1, 1)).normalized();
    rebuilds += list.update(x, cutoff);
    CHECK(missing_pairs(list, x, cutoff) == 0);
  }
  // Two walkers at 0.02 per step need >= 8 steps to use up a 0.3 skin: <= 60/8 rebuilds.
  CHECK(rebuilds >= 1);
  CHECK(rebuilds <= 8);

  // A cutoff that grows by more than the skin is a rebuild at once.
  CHECK_FALSE(list.update(x, cutoff));
  cutoff[7] += 1.01 * kSkin;
  CHECK(list.update(x, cutoff));
  CHECK(missing_pairs(list, x, cutoff) == 0);
}

TEST_CASE("contact planes, forces and Hessians from the Verlet list have the grid's bits",
          "[mechanics][neighbor_list]") {
  const test::Scene s = test::lattice_scene(1.2, 17);  // impinged and lone caps: both paths
  const std::vector<double> cutoff = interaction_cutoffs(s.bed.R0, s.R);
  NeighborList list(0.3 * s.bed.R0[0]);
  list.update(s.bed.x, cutoff);

  PotentialData grid = s.data();
  PotentialData verlet = s.data();
  verlet.neighbors = &list;
  const ContactPlanes a(s.container, s.bed.R0, s.R, s.bed.x), b(s.container, s.bed.R0, s.R, s.bed.x, &list);
  std::vector<ClipPlane> pa, pb;
  for (int i = 0; i < s.bed.size(); ++i) {
    a.planes(i, pa);
    b.planes(i, pb);
    REQUIRE(pa.size() == pb.size());
    for (std::size_t k = 0; k < pa.size(); ++k) {
      CHECK(pa[k].id == pb[k].id);
      CHECK(pa[k].h == pb[k].h);
    }
  }
  const PotentialResult ga = evaluate_potential(grid, s.bed.x), va = evaluate_potential(verlet, s.bed.x);
  REQUIRE(ga.valid);
  CHECK(ga.impinged > 0);
  CHECK(ga.impinged < s.bed.size());
  CHECK(ga.energy == va.energy);
  for (int i = 0; i < s.bed.size(); ++i) CHECK(ga.force[i] == va.force[i]);
  CHECK(ga.mean_force == va.mean_force);
  const StiffnessResult gk = stiffness_matrix(grid, s.bed.x), vk = stiffness_matrix(verlet, s.bed.x);
  REQUIRE(gk.valid);
  REQUIRE(gk.K.nonZeros() == vk.K.nonZeros());
  const Eigen::SparseMatrix<double> diff = gk.K - vk.K;
  CHECK(diff.norm() == 0.0);
}
