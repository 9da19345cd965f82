// Laguerre cells (radical planes, cell polyhedra, the CGAL tessellation) against lattices,
// brute-force clipping and the container's volume.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "ets/geometry/cell.h"
#include "ets/geometry/laguerre.h"

namespace {

using ets::ClipPlane;
using ets::Container;
using ets::ConvexPolyhedron;
using ets::LaguerreCells;
using ets::PolyFace;
using ets::Vec3;

// Cell volumes come from ~20 clips of O(1)-relative accuracy each, and the container volume
// from one product: their sums agree to a few hundred ulps.
constexpr double kVolumeSum = 1e-10;
// One cell against its exact (lattice) or independently clipped value: a few ulps per clip.
constexpr double kCell = 1e-12;

constexpr double kMm = 1e-3;  // particle sizes are ~1 mm (SI units throughout)

double face_area(const ConvexPolyhedron& p, const PolyFace& f) {
  Vec3 s = Vec3::Zero();
  for (int k = 1; k + 1 < f.size; ++k) {
    s += (p.vertex(f, k) - p.vertex(f, 0)).cross(p.vertex(f, k + 1) - p.vertex(f, 0));
  }
  return 0.5 * s.norm();
}

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double e : v) s += e;
  return s;
}

// The particles that bound a polyhedron with a face of positive area, ascending.
std::vector<int> particle_faces(const ConvexPolyhedron& cell) {
  std::vector<int> ids;
  for (const PolyFace& f : cell.faces()) {
    if (f.id >= 0 && face_area(cell, f) > 0.0) ids.push_back(f.id);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

// C_i with every other particle as a candidate: no triangulation involved.
ConvexPolyhedron brute_force_cell(int i, const std::vector<Vec3>& x, const std::vector<double>& R0,
                                  const Container& c) {
  std::vector<int> all;
  for (int j = 0; j < static_cast<int>(x.size()); ++j) {
    if (j != i) all.push_back(j);
  }
  return ets::cell_polyhedron(x[i], ets::cell_planes(i, x, R0, all, c), c);
}

struct Bed {
  std::vector<Vec3> x;
  std::vector<double> R0;
};

// n centres uniform in the box [lo, hi], radii uniform in [r, 3r] (size ratio 3).
Bed random_box_bed(int n, const Vec3& lo, const Vec3& hi, double r, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Bed bed;
  for (int i = 0; i < n; ++i) {
    bed.x.emplace_back(lo + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo));
    bed.R0.push_back(r * (1.0 + 2.0 * u(rng)));
  }
  return bed;
}

void check_symmetric(const LaguerreCells& cells) {
  for (std::size_t i = 0; i < cells.neighbors.size(); ++i) {
    const std::vector<int>& nb = cells.neighbors[i];
    CHECK(std::is_sorted(nb.begin(), nb.end()));
    for (int j : nb) {
      const std::vector<int>& back = cells.neighbors[j];
      INFO("i = " << i << ", j = " << j);
      CHECK(std::binary_search(back.begin(), back.end(), static_cast<int>(i)));
    }
  }
}

}  // namespace

TEST_CASE("radical plane: equal power on the plane", "[laguerre]") {
  const Vec3 xi(0.1, -0.3, 0.2);
  const Vec3 xj(0.9, 0.4, -0.5);
  const double Ri = 0.7;
  const double Rj = 0.4;
  const ClipPlane p = ets::radical_plane(xi, Ri, xj, Rj, 5);
  CHECK(p.id == 5);
  CHECK(p.n.norm() == Approx(1.0).epsilon(kCell));
  CHECK(p.n.dot(xj - xi) == Approx((xj - xi).norm()).epsilon(kCell));
  // Any point y of the plane has equal power |y − x|² − R0² with respect to both spheres.
  const Vec3 t = p.n.unitOrthogonal();
  for (double s : {0.0, 0.5, -2.0}) {
    const Vec3 y = xi + p.h * p.n + s * t;
    CHECK((y - xi).squaredNorm() - Ri * Ri ==
          Approx((y - xj).squaredNorm() - Rj * Rj).epsilon(kCell));
  }
  // Equal radii: the bisector.
  CHECK(ets::radical_plane(xi, Ri, xj, Ri, 0).h == Approx(0.5 * (xj - xi).norm()).epsilon(kCell));
}

TEST_CASE("random bed in a box: the cells partition the box", "[laguerre]") {
  const Vec3 lo(-3.0 * kMm, -2.0 * kMm, 0.0);
  const Vec3 hi(3.0 * kMm, 2.0 * kMm, 5.0 * kMm);
  const Container box = Container::box(lo, hi);
  const Bed bed = random_box_bed(400, lo, hi, 0.25 * kMm, 11);
  const LaguerreCells cells = ets::laguerre_cells(bed.x, bed.R0, box);
  REQUIRE(cells.volume.size() == bed.x.size());
  REQUIRE(cells.neighbors.size() == bed.x.size());
  CHECK(sum(cells.volume) == Approx(box.volume()).epsilon(kVolumeSum));
  for (double v : cells.volume) CHECK(v >= 0.0);
  check_symmetric(cells);

  SECTION("translation leaves every cell unchanged") {
    const Vec3 shift(1.5 * kMm, -0.7 * kMm, 2.0 * kMm);
    std::vector<Vec3> moved = bed.x;
    for (Vec3& p : moved) p += shift;
    const LaguerreCells t =
        ets::laguerre_cells(moved, bed.R0, Container::box(lo + shift, hi + shift));
    for (std::size_t i = 0; i < moved.size(); ++i) {
      CHECK(t.volume[i] == Approx(cells.volume[i]).epsilon(kCell).margin(kCell * box.volume()));
      CHECK(t.neighbors[i] == cells.neighbors[i]);
    }
  }
}

TEST_CASE("weighted cells equal brute-force clipping by all other particles", "[laguerre]") {
  // The triangulation only supplies candidates; a missed neighbour would leave a cell too big.
  const Vec3 lo = Vec3::Zero();
  const Vec3 hi(4.0 * kMm, 3.0 * kMm, 3.0 * kMm);
  const Container box = Container::box(lo, hi);
  const Bed bed = random_box_bed(60, lo, hi, 0.3 * kMm, 5);
  const LaguerreCells cells = ets::laguerre_cells(bed.x, bed.R0, box);
  for (int i = 0; i < static_cast<int>(bed.x.size()); ++i) {
    const ConvexPolyhedron ref = brute_force_cell(i, bed.x, bed.R0, box);
    INFO("particle " << i);
    CHECK(cells.volume[i] == Approx(ref.volume()).epsilon(kCell).margin(kCell * box.volume()));
    CHECK(cells.neighbors[i] == particle_faces(ref));
  }
}

TEST_CASE("equal radii: Laguerre cells are Voronoi cells", "[laguerre]") {
  const Vec3 lo = Vec3::Zero();
  const Vec3 hi = Vec3::Constant(4.0 * kMm);
  const Container box = Container::box(lo, hi);
  Bed bed = random_box_bed(80, lo, hi, 0.5 * kMm, 3);
  std::fill(bed.R0.begin(), bed.R0.end(), 0.5 * kMm);
  const LaguerreCells cells = ets::laguerre_cells(bed.x, bed.R0, box);
  for (std::size_t i = 0; i < bed.x.size(); ++i) {
    // Voronoi cell by hand: perpendicular bisectors of all other points, then the box.
    ConvexPolyhedron ref = ConvexPolyhedron::box(lo - bed.x[i], hi - bed.x[i]);
    for (std::size_t j = 0; j < bed.x.size(); ++j) {
      if (j == i) continue;
      const Vec3 r = bed.x[j] - bed.x[i];
      ref.clip(ClipPlane{r.normalized(), 0.5 * r.norm(), static_cast<int>(j)});
    }
    INFO("particle " << i);
    CHECK(cells.volume[i] == Approx(ref.volume()).epsilon(kCell).margin(kCell * box.volume()));
    CHECK(cells.neighbors[i] == particle_faces(ref));
  }
  CHECK(sum(cells.volume) == Approx(box.volume()).epsilon(kVolumeSum));
}

TEST_CASE("simple cubic lattice: every cell is a cube", "[laguerre]") {
  constexpr int kSide = 4;
  const double a = 0.8 * kMm;
  const Container box = Container::box(Vec3::Zero(), Vec3::Constant(kSide * a));
  std::vector<Vec3> x;
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j)
      for (int k = 0; k < kSide; ++k) x.emplace_back(Vec3(i + 0.5, j + 0.5, k + 0.5) * a);
  const std::vector<double> R0(x.size(), 0.5 * a);
  const LaguerreCells cells = ets::laguerre_cells(x, R0, box);
  auto index = [](int i, int j, int k) { return (i * kSide + j) * kSide + k; };
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j)
      for (int k = 0; k < kSide; ++k) {
        const int p = index(i, j, k);
        std::vector<int> expected;
        if (i > 0) expected.push_back(index(i - 1, j, k));
        if (j > 0) expected.push_back(index(i, j - 1, k));
        if (k > 0) expected.push_back(index(i, j, k - 1));
        if (k + 1 < kSide) expected.push_back(index(i, j, k + 1));
        if (j + 1 < kSide) expected.push_back(index(i, j + 1, k));
        if (i + 1 < kSide) expected.push_back(index(i + 1, j, k));
        INFO("site " << i << ", " << j << ", " << k);
        CHECK(cells.volume[p] == Approx(a * a * a).epsilon(kCell));
        CHECK(cells.circumradius[p] == Approx(0.5 * std::sqrt(3.0) * a).epsilon(kCell));
        // The 8-fold degenerate Delaunay cubes: the diagonal neighbours only touch at edges
        // and corners and must not count.
        CHECK(cells.neighbors[p] == expected);
        CHECK(cells.neighbors[p].size() <= 6);

        // The cell itself: six square faces; those on the walls carry the wall's id.
        const ConvexPolyhedron cell =
            ets::cell_polyhedron(x[p], ets::cell_planes(p, x, R0, cells.neighbors[p], box), box);
        REQUIRE(cell.faces().size() == 6);
        for (const PolyFace& f : cell.faces()) {
          CHECK(f.size == 4);
          CHECK(face_area(cell, f) == Approx(a * a).epsilon(kCell));
          CHECK((f.id >= 0 || ets::is_wall_id(f.id)));
        }
        CHECK(cell.max_vertex_distance() == Approx(0.5 * std::sqrt(3.0) * a).epsilon(kCell));
      }
}

TEST_CASE("FCC lattice: interior cells are rhombic dodecahedra", "[laguerre]") {
  constexpr int kCells = 4;
  const double a = 1.0 * kMm;  // cubic lattice constant
  const Vec3 lo = Vec3::Constant(-0.25 * a);
  const Vec3 hi = Vec3::Constant((kCells - 0.25) * a);
  const Container box = Container::box(lo, hi);
  const std::vector<Vec3> basis = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5),
                                   Vec3(0, 0.5, 0.5)};
  std::vector<Vec3> x;
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j)
      for (int k = 0; k < kCells; ++k)
        for (const Vec3& b : basis) x.emplace_back((Vec3(i, j, k) + b) * a);
  const std::vector<double> R0(x.size(), a / std::sqrt(8.0));
  const LaguerreCells cells = ets::laguerre_cells(x, R0, box);
  CHECK(sum(cells.volume) == Approx(box.volume()).epsilon(kVolumeSum));

  int interior = 0;
  for (int p = 0; p < static_cast<int>(x.size()); ++p) {
    // A rhombic dodecahedron reaches a/2 from its centre: farther than a from every wall,
    // the walls cannot touch it (and all 12 nearest neighbours exist).
    const bool inside = ((x[p] - lo).minCoeff() > a) && ((hi - x[p]).minCoeff() > a);
    if (!inside) continue;
    ++interior;
    INFO("site " << p);
    CHECK(cells.volume[p] == Approx(0.25 * a * a * a).epsilon(kCell));
    REQUIRE(cells.neighbors[p].size() == 12);
    for (int j : cells.neighbors[p])
      CHECK((x[j] - x[p]).norm() == Approx(a / std::sqrt(2.0)).epsilon(kCell));
    const ConvexPolyhedron cell =
        ets::cell_polyhedron(x[p], ets::cell_planes(p, x, R0, cells.neighbors[p], box), box);
    REQUIRE(cell.faces().size() == 12);
    for (const PolyFace& f : cell.faces()) {
      CHECK(f.size == 4);
      // Rhombus with diagonals a/√2 and a/2.
      CHECK(face_area(cell, f) == Approx(a * a / (4.0 * std::sqrt(2.0))).epsilon(kCell));
    }
    CHECK(cell.max_vertex_distance() == Approx(0.5 * a).epsilon(kCell));
  }
  CHECK(interior == 32);  // the FCC sites of the 4×4×4 sub-grid x, y, z ∈ {1, 1.5, 2, 2.5}·a
}

TEST_CASE("a hidden particle gets no cell", "[laguerre]") {
  // A tiny sphere inside a big one, amid a 3×3×3 lattice: its power cell is empty (the big
  // sphere's radical plane puts it beyond x = 9.1 mm, the neighbour at x = 2 mm below
  // x = 1.39 mm), so CGAL hides it.
  std::vector<Vec3> x;
  std::vector<double> R0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        x.emplace_back(Vec3(i, j, k) * kMm);
        R0.push_back((i == 1 && j == 1 && k == 1 ? 0.9 : 0.5) * kMm);
      }
  x.emplace_back(Vec3(1.05, 1.0, 1.0) * kMm);
  R0.push_back(0.01 * kMm);
  const int hidden = static_cast<int>(x.size()) - 1;
  const Container box = Container::box(Vec3::Constant(-0.5 * kMm), Vec3::Constant(2.5 * kMm));
  const LaguerreCells cells = ets::laguerre_cells(x, R0, box);
  CHECK(cells.volume[hidden] == 0.0);
  CHECK(cells.neighbors[hidden].empty());
  CHECK(brute_force_cell(hidden, x, R0, box).empty());
  for (const std::vector<int>& nb : cells.neighbors) {
    CHECK_FALSE(std::binary_search(nb.begin(), nb.end(), hidden));
  }
  CHECK(sum(cells.volume) == Approx(box.volume()).epsilon(kVolumeSum));
  check_symmetric(cells);
}

TEST_CASE("tiny and flat beds", "[laguerre]") {
  const Vec3 lo = Vec3::Zero();
  const Vec3 hi(2.0 * kMm, 1.0 * kMm, 1.0 * kMm);
  const Container box = Container::box(lo, hi);

  SECTION("one particle fills the box") {
    const LaguerreCells cells = ets::laguerre_cells({Vec3(0.3, 0.4, 0.5) * kMm}, {0.2 * kMm}, box);
    CHECK(cells.volume[0] == Approx(box.volume()).epsilon(kCell));
    CHECK(cells.neighbors[0].empty());
  }
  SECTION("two particles split the box at their radical plane") {
    const std::vector<Vec3> x = {Vec3(0.5, 0.5, 0.5) * kMm, Vec3(1.5, 0.5, 0.5) * kMm};
    const std::vector<double> R0 = {0.6 * kMm, 0.4 * kMm};
    const LaguerreCells cells = ets::laguerre_cells(x, R0, box);
    // h = (d² + R0₀² − R0₁²)/(2d) = 0.6 mm from x₀: the plane x = 1.1 mm.
    CHECK(cells.volume[0] == Approx(1.1 * kMm * kMm * kMm).epsilon(kCell));
    CHECK(cells.volume[1] == Approx(0.9 * kMm * kMm * kMm).epsilon(kCell));
    CHECK(cells.neighbors[0] == std::vector<int>{1});
    CHECK(cells.neighbors[1] == std::vector<int>{0});
  }
  // Fewer than four affinely independent points: a triangulation of dimension 1 or 2.
  auto check_against_brute_force = [&](const Bed& bed) {
    const LaguerreCells cells = ets::laguerre_cells(bed.x, bed.R0, box);
    CHECK(sum(cells.volume) == Approx(box.volume()).epsilon(kVolumeSum));
    for (int i = 0; i < static_cast<int>(bed.x.size()); ++i) {
      const ConvexPolyhedron ref = brute_force_cell(i, bed.x, bed.R0, box);
      INFO("particle " << i);
      CHECK(cells.volume[i] == Approx(ref.volume()).epsilon(kCell).margin(kCell * box.volume()));
      CHECK(cells.neighbors[i] == particle_faces(ref));
    }
    check_symmetric(cells);
  };
  SECTION("collinear points") {
    Bed bed = random_box_bed(8, lo, hi, 0.1 * kMm, 21);
    for (Vec3& p : bed.x) p = Vec3(p.x(), 0.4 * kMm, 0.6 * kMm);
    check_against_brute_force(bed);
  }
  SECTION("three and four points in a plane") {
    for (int n : {3, 4, 30}) {
      Bed bed = random_box_bed(n, lo, hi, 0.1 * kMm, 30 + n);
      for (Vec3& p : bed.x) p.z() = 0.5 * kMm;
      check_against_brute_force(bed);
    }
  }
  SECTION("four points in general position") {
    check_against_brute_force(random_box_bed(4, lo, hi, 0.1 * kMm, 4));
  }
}

TEST_CASE("die: the cells cover the die and exceed it by a bounded sliver", "[laguerre]") {
  // 200 particles of diameter d = 1 mm in a die of diameter 5 mm.
  //
  // Cover: every point of the die lies in some Laguerre cell and on the inner side of that
  // particle's tangent plane, so Σ V_i >= V_die, and the excess is the union of the cells'
  // parts beyond the die surface (disjoint, since the Laguerre cells are).
  //
  // Bound: a wall cell of tangential width w spans 2α = w/Rd of the circle. Between the circle
  // and a tangent plane touching at angle β from the cell's edge lies Rd²(tan β − β)/2 on each
  // side; the worst placement, β = 2α on one side, gives (Rd²/2)(8α³/3). Summed over the ring
  // of 2πRd/w cells per unit height, relative to πRd²: at most w²/(3 Rd²) = 5.3 % for w = d.
  // (Cells clipped by the bounding box alone would exceed the die by up to 4/π − 1 = 27 %.)
  //
  // Measurement: the excess is also estimated independently by Monte Carlo over the cells'
  // bounding box: a point beyond the die surface belongs to the particle of least power distance, and
  // is in its cell when it is inside that particle's tangent plane. The two agree within 4
  // standard errors (a correct result fails with probability 6e-5; the seed is fixed).
  constexpr double kFlatBound = 0.053;
  constexpr double kStandardErrors = 4.0;
  constexpr int kSamples = 800000;
  constexpr int kParticles = 200;
  const double Rd = 2.5 * kMm;
  const double R = 0.5 * kMm;
  const double height = 9.0 * kMm;
  const Container die = Container::cylinder(Rd, 0.0, height);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Bed bed;
  for (int i = 0; i < kParticles; ++i) {
    const double r = (Rd - R) * std::sqrt(u(rng));
    const double phi = 2.0 * M_PI * u(rng);
    bed.x.emplace_back(r * std::cos(phi), r * std::sin(phi), R + (height - 2.0 * R) * u(rng));
    bed.R0.push_back(R);
  }
  const LaguerreCells cells = ets::laguerre_cells(bed.x, bed.R0, die);
  const double excess = sum(cells.volume) - die.volume();

  // Cells are clipped by a box twice the die's width (cell.cpp): sample that box.
  const Vec3 lo(-2 * Rd, -2 * Rd, 0.0), hi(2 * Rd, 2 * Rd, height);
  int hits = 0;
  for (int s = 0; s < kSamples; ++s) {
    const Vec3 y = lo + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo);
    const double ry = std::hypot(y.x(), y.y());
    if (ry <= Rd) continue;
    int owner = 0;
    double least = std::numeric_limits<double>::infinity();
    for (int i = 0; i < kParticles; ++i) {
      const double power = (y - bed.x[i]).squaredNorm() - bed.R0[i] * bed.R0[i];
      if (power < least) {
        least = power;
        owner = i;
      }
    }
    const Vec3& xo = bed.x[owner];
    const double ro = std::hypot(xo.x(), xo.y());
    hits += (y.x() * xo.x() + y.y() * xo.y()) / ro <= Rd;
  }
  const double box_volume = (hi - lo).prod();
  const double frac = static_cast<double>(hits) / kSamples;
  const double estimate = box_volume * frac;
  const double standard_error = box_volume * std::sqrt(frac * (1.0 - frac) / kSamples);

  INFO("excess " << excess / die.volume() << ", Monte Carlo " << estimate / die.volume() << " ± "
                 << standard_error / die.volume() << " of V_die");
  CHECK(excess > 0.0);
  CHECK(excess <= kFlatBound * die.volume());
  CHECK(std::abs(excess - estimate) <= kStandardErrors * standard_error);
}
