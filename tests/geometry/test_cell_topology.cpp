// Cells rebuilt from their topology against cells clipped afresh: the same cells after small
// moves, refused when the combinatorics changed or a vertex is degenerate.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "ets/geometry/cell.h"
#include "ets/geometry/cell_topology.h"

namespace {

using ets::CellTopology;
using ets::ClipPlane;
using ets::Container;
using ets::ConvexPolyhedron;
using ets::PolyFace;
using ets::Vec3;

constexpr double kMm = 1e-3;
// A rebuilt cell's vertices meet their planes by Cramer's rule, a clipped cell's by ~20 edge
// crossings: each is a few ulps of the cell's size, so volumes agree to ~1e-14 relative.
constexpr double kCell = 1e-12;

struct Scene {
  std::vector<Vec3> x;
  std::vector<double> R0;
};

// n granules of radii 0.4–0.6 mm at random in a die of radius 2.5 mm and height 6 mm: generic
// positions, so every cell is simple.
Scene die_scene(int n, unsigned seed, const Container& die) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene s;
  for (int i = 0; i < n; ++i) {
    const double r = (die.radius - 0.5 * kMm) * std::sqrt(u(rng));
    const double phi = 2.0 * M_PI * u(rng);
    s.x.emplace_back(r * std::cos(phi), r * std::sin(phi),
                     0.5 * kMm + (die.hi.z() - kMm) * u(rng));
    s.R0.push_back((0.4 + 0.2 * u(rng)) * kMm);
  }
  return s;
}

std::vector<ClipPlane> all_planes(int i, const Scene& s, const Container& c) {
  std::vector<int> others;
  for (int j = 0; j < static_cast<int>(s.x.size()); ++j)
    if (j != i) others.push_back(j);
  return ets::cell_planes(i, s.x, s.R0, others, c);
}

// The faces by id, with their vertex counts: what a change of combinatorics changes.
std::vector<std::pair<int, int>> faces_of(const ConvexPolyhedron& p) {
  std::vector<std::pair<int, int>> faces;
  for (const PolyFace& f : p.faces()) faces.emplace_back(f.id, f.size);
  std::sort(faces.begin(), faces.end());
  return faces;
}

bool rebuild(const CellTopology& t, int i, const Scene& s, const Container& c,
             ConvexPolyhedron& out) {
  const auto [lo, hi] = ets::cell_bounds(s.x[i], c);
  return ets::rebuild_cell(t, all_planes(i, s, c), lo, hi, out);
}

}  // namespace

TEST_CASE("cell topology: rebuilt cells are the clipped cells, changed ones are refused",
          "[cell_topology]") {
  const Container die = Container::cylinder(2.5 * kMm, 0.0, 6.0 * kMm);
  const int n = 150;
  const Scene before = die_scene(n, 7, die);
  std::vector<CellTopology> topology(n);
  std::vector<std::vector<std::pair<int, int>>> faces(n);
  int hidden = 0;
  for (int i = 0; i < n; ++i) {
    const ConvexPolyhedron cell = ets::cell_polyhedron(before.x[i], all_planes(i, before, die), die);
    topology[i] = ets::cell_topology(cell);
    faces[i] = faces_of(cell);
    INFO("particle " << i);
    // Generic positions: every vertex where 3 faces meet (a few random centres lie so close
    // to a larger neighbour that their power cells are empty, with no topology).
    CHECK(topology[i].empty() == cell.empty());
    hidden += cell.empty();
  }
  REQUIRE(hidden < n / 10);

  // Moves of 1e-4 R0 change no combinatorics here; moves of 0.03 R0 change many.
  for (const double move : {1e-4, 0.03}) {
    std::mt19937 rng(3);
    std::normal_distribution<double> g(0.0, 1.0);
    Scene after = before;
    for (int i = 0; i < n; ++i)
      after.x[i] += move * before.R0[i] * Vec3(g(rng), g(rng), g(rng));
    int rebuilt = 0, changed = 0;
    for (int i = 0; i < n; ++i) {
      const ConvexPolyhedron clipped = ets::cell_polyhedron(after.x[i], all_planes(i, after, die), die);
      const bool same = faces_of(clipped) == faces[i];
      changed += !same;
      ConvexPolyhedron cell;
      INFO("move " << move << " R0, particle " << i);
      if (!rebuild(topology[i], i, after, die, cell)) continue;
      ++rebuilt;
      CHECK(same);  // accepted only where the clip finds the same combinatorics
      CHECK(faces_of(cell) == faces_of(clipped));
      CHECK(cell.volume() == Approx(clipped.volume()).epsilon(kCell));
      CHECK(cell.max_vertex_distance() ==
            Approx(clipped.max_vertex_distance()).epsilon(kCell));
    }
    WARN("moves of " << move << " R0: " << rebuilt << " of " << n << " cells rebuilt, "
                     << changed << " changed their topology");
    if (move < 1e-3) {
      CHECK(changed == 0);
      CHECK(rebuilt == n - hidden);
    } else {  // exercised both ways: some cells rebuilt, some refused (each checked above)
      CHECK(changed > n / 10);
      CHECK(rebuilt > n / 10);
    }
  }
}

TEST_CASE("cell topology: a lattice's degenerate corners and an unnamed box face are refused",
          "[cell_topology]") {
  SECTION("a box polyhedron has unnamed faces: no topology") {
    CHECK(ets::cell_topology(ConvexPolyhedron::box(-Vec3::Ones(), Vec3::Ones())).empty());
  }
  SECTION("simple cubic lattice: each corner lies on a diagonal neighbour's plane") {
    // The cube's corners meet three faces, so the topology exists, but the plane of the
    // neighbour across each corner passes through it: the rebuild must leave that to the clip.
    const double a = 0.8 * kMm;
    const Container box = Container::box(Vec3::Zero(), Vec3::Constant(3 * a));
    Scene s;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) {
          s.x.emplace_back(Vec3(i + 0.5, j + 0.5, k + 0.5) * a);
          s.R0.push_back(0.5 * a);
        }
    const int centre = 13;
    const ConvexPolyhedron cube = ets::cell_polyhedron(s.x[centre], all_planes(centre, s, box), box);
    REQUIRE(cube.faces().size() == 6);
    REQUIRE(cube.volume() == Approx(a * a * a).epsilon(kCell));
    const CellTopology t = ets::cell_topology(cube);
    REQUIRE_FALSE(t.empty());
    ConvexPolyhedron out;
    CHECK_FALSE(rebuild(t, centre, s, box, out));
  }
}
