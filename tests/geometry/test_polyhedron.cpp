// ConvexPolyhedron: box, half-space clipping, volume, face loops.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "ets/geometry/polyhedron.h"

namespace {

using ets::ClipPlane;
using ets::ConvexPolyhedron;
using ets::PolyFace;
using ets::Vec3;

// Volumes and areas of O(1) shapes built by a few clips: rounding is a few ulps per clip.
constexpr double kExact = 1e-13;

// 2·area·(unit normal) of a face loop that runs counter-clockwise seen from the side its
// normal points to (a triangle fan from the first vertex, accurate for small faces too).
Vec3 newell(const ConvexPolyhedron& p, const PolyFace& f) {
  Vec3 s = Vec3::Zero();
  const Vec3& a = p.vertex(f, 0);
  for (int k = 1; k + 1 < f.size; ++k) {
    s += (p.vertex(f, k) - a).cross(p.vertex(f, k + 1) - a);
  }
  return s;
}

double area(const ConvexPolyhedron& p, const PolyFace& f) { return 0.5 * newell(p, f).norm(); }

double surface_area(const ConvexPolyhedron& p) {
  double s = 0.0;
  for (const PolyFace& f : p.faces()) s += area(p, f);
  return s;
}

// Structural invariants of a non-empty result: each loop has >= 3 vertices, runs
// counter-clockwise about its stored normal, lies in its plane y·n = h, and the surface is
// closed (Σ area_f n_f = 0).
void check_well_formed(const ConvexPolyhedron& p, double tol) {
  REQUIRE_FALSE(p.empty());
  Vec3 closure = Vec3::Zero();
  for (const PolyFace& f : p.faces()) {
    REQUIRE(f.size >= 3);
    const Vec3 nw = newell(p, f);
    CHECK(nw.normalized().dot(f.n) == Approx(1.0).margin(tol));
    for (const Vec3& v : p.loop(f)) CHECK(v.dot(f.n) == Approx(f.h).margin(tol));
    closure += nw;
  }
  CHECK(closure.norm() <= tol);
  // vertices() lists each point of the loops once, and nothing else.
  auto less = [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::vector<Vec3> from_loops;
  for (const PolyFace& f : p.faces())
    for (const Vec3& v : p.loop(f)) from_loops.push_back(v);
  std::sort(from_loops.begin(), from_loops.end(), less);
  from_loops.erase(std::unique(from_loops.begin(), from_loops.end()), from_loops.end());
  std::vector<Vec3> listed = p.vertices();
  std::sort(listed.begin(), listed.end(), less);
  CHECK(listed == from_loops);
}

ClipPlane plane(const Vec3& n, double h, int id = 0) { return ClipPlane{n.normalized(), h, id}; }

}  // namespace

TEST_CASE("box: volume, faces and circumradius", "[polyhedron]") {
  const Vec3 lo(-1.0, -0.5, -2.0);
  const Vec3 hi(2.0, 1.5, 1.0);
  const ConvexPolyhedron box = ConvexPolyhedron::box(lo, hi);
  REQUIRE(box.faces().size() == 6);
  CHECK(box.vertices().size() == 8);
  CHECK(box.volume() == Approx(3.0 * 2.0 * 3.0).epsilon(kExact));
  CHECK(surface_area(box) == Approx(2.0 * (6.0 + 9.0 + 6.0)).epsilon(kExact));
  for (const PolyFace& f : box.faces()) CHECK(f.id == ets::kBoundingFaceId);
  check_well_formed(box, kExact);
  CHECK(box.max_vertex_distance() == Approx(Vec3(2.0, 1.5, 2.0).norm()).epsilon(kExact));

  CHECK(ConvexPolyhedron::box(hi, lo).empty());
  CHECK(ConvexPolyhedron::box(lo, hi).volume() > 0.0);
}

TEST_CASE("a plane through the centre of a cube halves it", "[polyhedron]") {
  // A cube is centrally symmetric, so every plane through its centre halves it.
  const Vec3 centre(0.3, -0.2, 0.1);
  const std::vector<Vec3> normals = {Vec3::UnitX(), Vec3(1, 1, 0), Vec3(1, 1, 1),
                                     Vec3(0.3, -0.7, 0.2), Vec3(-1, 2, 3)};
  for (const Vec3& n : normals) {
    ConvexPolyhedron cube =
        ConvexPolyhedron::box(centre - Vec3::Constant(1.0), centre + Vec3::Constant(1.0));
    const ClipPlane p = plane(n, centre.dot(n.normalized()), 7);
    REQUIRE(cube.clip(p));
    CHECK(cube.volume() == Approx(4.0).epsilon(kExact));
    check_well_formed(cube, kExact);
    int caps = 0;
    for (const PolyFace& f : cube.faces()) caps += f.id == 7;
    CHECK(caps == 1);
  }
}

TEST_CASE("clipping a corner of the unit cube gives the tetrahedron", "[polyhedron]") {
  ConvexPolyhedron p = ConvexPolyhedron::box(Vec3::Zero(), Vec3::Ones());
  // x + y + z <= 1 passes exactly through three cube vertices: they count as on the plane.
  REQUIRE(p.clip(plane(Vec3(1, 1, 1), 1.0 / std::sqrt(3.0), 3)));
  CHECK(p.volume() == Approx(1.0 / 6.0).epsilon(kExact));
  REQUIRE(p.faces().size() == 4);
  CHECK(p.vertices().size() == 4);  // each once, none of the cut-off corners
  for (const PolyFace& f : p.faces()) CHECK(f.size == 3);
  check_well_formed(p, kExact);
  CHECK(surface_area(p) == Approx(1.5 + std::sqrt(3.0) / 2.0).epsilon(kExact));
  CHECK(p.max_vertex_distance() == Approx(1.0).epsilon(kExact));
}

TEST_CASE("a plane that cuts nothing leaves the polyhedron unchanged", "[polyhedron]") {
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3::Zero(), Vec3::Ones());
  const std::vector<ClipPlane> misses = {
      plane(Vec3::UnitX(), 2.0),                           // far away
      plane(Vec3(1, 1, 1), std::sqrt(3.0)),                // touches the vertex (1, 1, 1)
      plane(Vec3(1, 1, 0), std::sqrt(2.0)),                // touches the edge x = y = 1
      plane(Vec3(1, 1, 1), std::sqrt(3.0) * (1 - 1e-15)),  // within the tolerance of a vertex
  };
  for (const ClipPlane& m : misses) {
    ConvexPolyhedron p = cube;
    CHECK_FALSE(p.clip(m));
    REQUIRE(p.faces().size() == cube.faces().size());
    for (std::size_t f = 0; f < p.faces().size(); ++f) {
      CHECK(p.faces()[f].id == cube.faces()[f].id);
      CHECK(p.loop(p.faces()[f]) == cube.loop(cube.faces()[f]));
    }
  }
}

TEST_CASE("a plane that coincides with a box face names that face", "[polyhedron]") {
  ConvexPolyhedron p = ConvexPolyhedron::box(Vec3::Zero(), Vec3::Ones());
  CHECK_FALSE(p.clip(plane(Vec3::UnitZ(), 1.0, -6)));
  CHECK_FALSE(p.clip(plane(-Vec3::UnitX(), 0.0, -1)));
  int named = 0;
  for (const PolyFace& f : p.faces()) {
    if (f.id == -6) CHECK(f.n.isApprox(Vec3::UnitZ()));
    if (f.id == -1) CHECK(f.n.isApprox(-Vec3::UnitX()));
    named += f.id != ets::kBoundingFaceId;
  }
  CHECK(named == 2);
  CHECK(p.volume() == Approx(1.0).epsilon(kExact));
}

TEST_CASE("a plane that keeps nothing empties the polyhedron", "[polyhedron]") {
  const std::vector<ClipPlane> removes_all = {
      plane(Vec3::UnitX(), -0.5),  // the whole cube is beyond it
      plane(Vec3(1, 1, 1), 0.0),   // keeps only the vertex at the origin
      plane(Vec3::UnitZ(), 0.0),   // keeps only the face z = 0
  };
  for (const ClipPlane& c : removes_all) {
    ConvexPolyhedron p = ConvexPolyhedron::box(Vec3::Zero(), Vec3::Ones());
    CHECK(p.clip(c));
    CHECK(p.empty());
    CHECK(p.volume() == 0.0);
    CHECK(p.max_vertex_distance() == 0.0);
    CHECK_FALSE(p.clip(plane(Vec3::UnitY(), 0.5)));
  }
}

TEST_CASE("face areas of a clipped cube", "[polyhedron]") {
  // Unit cube cut by x + y <= 1: a triangular prism with legs 1, hypotenuse sqrt(2), height 1.
  ConvexPolyhedron p = ConvexPolyhedron::box(Vec3::Zero(), Vec3::Ones());
  REQUIRE(p.clip(plane(Vec3(1, 1, 0), 1.0 / std::sqrt(2.0), 4)));
  CHECK(p.volume() == Approx(0.5).epsilon(kExact));
  REQUIRE(p.faces().size() == 5);
  CHECK(p.vertices().size() == 6);
  for (const PolyFace& f : p.faces()) {
    if (f.id == 4)
      CHECK(area(p, f) == Approx(std::sqrt(2.0)).epsilon(kExact));
    else if (std::abs(f.n.z()) > 0.5)
      CHECK(area(p, f) == Approx(0.5).epsilon(kExact));
    else
      CHECK(area(p, f) == Approx(1.0).epsilon(kExact));
  }
  CHECK(surface_area(p) == Approx(3.0 + std::sqrt(2.0)).epsilon(kExact));
  check_well_formed(p, kExact);
}

TEST_CASE("clipping is order-independent and idempotent", "[polyhedron]") {
  std::mt19937 rng(2024);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> depth(0.2, 0.9);
  std::vector<ClipPlane> planes;
  for (int k = 0; k < 40; ++k) {
    planes.push_back(plane(Vec3(gauss(rng), gauss(rng), gauss(rng)), depth(rng), k));
  }
  auto clip_all = [](const std::vector<ClipPlane>& ps) {
    ConvexPolyhedron p = ConvexPolyhedron::box(-Vec3::Ones(), Vec3::Ones());
    for (const ClipPlane& q : ps) p.clip(q);
    return p;
  };
  const ConvexPolyhedron forward = clip_all(planes);
  const ConvexPolyhedron backward = clip_all({planes.rbegin(), planes.rend()});
  check_well_formed(forward, kExact);
  CHECK(backward.volume() == Approx(forward.volume()).epsilon(kExact));
  CHECK(surface_area(backward) == Approx(surface_area(forward)).epsilon(kExact));
  ConvexPolyhedron again = forward;
  for (const ClipPlane& q : planes) CHECK_FALSE(again.clip(q));
}

TEST_CASE("nearly degenerate cuts keep a closed surface", "[polyhedron]") {
  // The 1e-11 offset below changes the exact volume by O(1e-11).
  constexpr double kOffsetEffect = 1e-10;
  ConvexPolyhedron p = ConvexPolyhedron::box(Vec3::Zero(), Vec3::Ones());
  const double s3 = std::sqrt(3.0);
  // Shave 1e-9 off the vertex (1, 1, 1): a real cut, far above the 1e-12 tolerance.
  REQUIRE(p.clip(plane(Vec3(1, 1, 1), s3 - 1e-9, 1)));
  REQUIRE(p.faces().size() == 7);
  check_well_formed(p, kExact);
  // x + y <= 1 + 1e-11 passes 7e-12 beside the edges x = 1, y = 0 and x = 0, y = 1.
  REQUIRE(p.clip(plane(Vec3(1, 1, 0), std::sqrt(0.5) * (1.0 + 1e-11), 2)));
  check_well_formed(p, kExact);
  // x + y + z <= 1.5 removes ∫_{1/2}^{1} (s − 1/2) s ds = 5/48 of the prism (s = x + y).
  REQUIRE(p.clip(plane(Vec3(1, 1, 1), 0.5 * s3, 3)));
  check_well_formed(p, kExact);
  CHECK(p.volume() == Approx(0.5 - 5.0 / 48.0).epsilon(kOffsetEffect));
}

TEST_CASE("random convex polytopes: volume matches Monte Carlo", "[polyhedron]") {
  // The Monte-Carlo estimate V̂ = |box|·k/N has standard error |box|·sqrt(p(1-p)/N); a correct
  // volume lies within 4 standard errors with probability 1 − 6e-5 per polytope, and the
  // seeds are fixed, so the test is deterministic. A wrong cap or a lost face changes the
  // volume by far more than 4 standard errors (≈ 0.4 % here).
  constexpr int kSamples = 200000;
  constexpr double kStandardErrors = 4.0;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(0.1, 1.0);
  for (int shape = 0; shape < 5; ++shape) {
    std::vector<ClipPlane> planes;
    const Vec3 offset(0.2 * unit(rng), 0.2 * unit(rng), 0.2 * unit(rng));
    for (int k = 0; k < 4 + 6 * shape; ++k) {
      const Vec3 n = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      planes.push_back(plane(n, depth(rng) + offset.dot(n), k));
    }
    ConvexPolyhedron p = ConvexPolyhedron::box(-Vec3::Ones(), Vec3::Ones());
    for (const ClipPlane& q : planes) p.clip(q);
    check_well_formed(p, kExact);

    int inside = 0;
    for (int s = 0; s < kSamples; ++s) {
      const Vec3 y(unit(rng), unit(rng), unit(rng));
      bool in = true;
      for (const ClipPlane& q : planes) in = in && y.dot(q.n) <= q.h;
      inside += in;
    }
    const double frac = static_cast<double>(inside) / kSamples;
    const double estimate = 8.0 * frac;
    const double standard_error = 8.0 * std::sqrt(frac * (1.0 - frac) / kSamples);
    INFO("shape " << shape << ": V = " << p.volume() << ", MC = " << estimate << " ± "
                  << standard_error);
    CHECK(std::abs(p.volume() - estimate) <= kStandardErrors * standard_error);
  }
}
