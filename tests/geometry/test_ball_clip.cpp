// Ball ∩ half-spaces: the single cap of §9, Monte Carlo volumes, and the derivative identities
// ∂vol/∂h_f = S_f, ∂vol/∂R = free area and ∂vol/∂n_f = −S_f c_f that the forces rest on.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/disc_polygon.h"
#include "ets/geometry/polyhedron.h"
#include "support/approx.h"

using namespace ets;
using ets::test::uniform;

namespace {

// Planes of a jittered cube (|h| = a) around the centre, cutting a ball of radius R.
std::vector<ClipPlane> jittered_cube(std::mt19937_64& rng, double a, double jitter) {
  std::vector<ClipPlane> planes;
  int id = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (double s : {-1.0, 1.0}) {
      Vec3 n = Vec3::Zero();
      n[axis] = s;
      n += jitter * ets::test::random_unit(rng);
      planes.push_back({n.normalized(), a * (1 + uniform(rng, -jitter, jitter)), id++});
    }
  return planes;
}

double monte_carlo_volume(double R, const std::vector<ClipPlane>& planes, int samples,
                          double& standard_error) {
  std::mt19937_64 rng(7);
  int hits = 0;
  for (int s = 0; s < samples; ++s) {
    const Vec3 y(uniform(rng, -R, R), uniform(rng, -R, R), uniform(rng, -R, R));
    if (y.squaredNorm() > R * R) continue;
    bool in = true;
    for (const auto& p : planes) in = in && y.dot(p.n) <= p.h;
    hits += in;
  }
  const double box = 8 * R * R * R, f = static_cast<double>(hits) / samples;
  standard_error = box * std::sqrt(f * (1 - f) / samples);
  return box * f;
}

// Γ_f areas by plane id and the clipped volume from a ConvexPolyhedron cut in 3D: the box
// [−2R, 2R]³ clipped by every plane, each face's polygon ∩ its disc. An independent
// construction of the shape clip_ball builds from 2D face polygons.
std::map<int, double> polyhedron_faces(double R, const std::vector<ClipPlane>& planes,
                                       double& volume) {
  ConvexPolyhedron poly = ConvexPolyhedron::box(Vec3::Constant(-2 * R), Vec3::Constant(2 * R));
  for (const ClipPlane& p : planes)
    if (p.h < R) poly.clip(p);
  std::map<int, double> area;
  double removed = 0;
  for (const PolyFace& f : poly.faces()) {
    if (f.id == kBoundingFaceId || f.h >= R) continue;
    const Vec3 e1 = f.n.unitOrthogonal(), e2 = f.n.cross(e1);
    std::vector<Vec2> loop;
    for (const Vec3& v : poly.loop(f)) loop.emplace_back(v.dot(e1), v.dot(e2));
    const DiscPolygonResult dp = disc_polygon(std::sqrt(R * R - f.h * f.h), f.h, loop);
    if (dp.area <= 0) continue;
    area[f.id] = dp.area;
    removed += (R * R * R * dp.solid_angle - f.h * dp.area) / 3;
  }
  volume = 4 * M_PI * R * R * R / 3 - removed;
  return area;
}

}  // namespace

TEST_CASE("single cap of §9", "[geometry][ball_clip]") {
  const auto b = clip_ball(1.0, {{Vec3::UnitZ(), 0.5, 0}});
  CHECK_FALSE(b.impinged);
  CHECK(b.volume == Approx(3.534292).epsilon(1e-6));
  REQUIRE(b.faces.size() == 1);
  CHECK(b.faces[0].area == Approx(2.356194).epsilon(1e-6));
  CHECK((b.faces[0].centroid - Vec3(0, 0, 0.5)).norm() < 1e-15);
}

TEST_CASE("planes beyond the ball are ignored; a centre outside is a cap or an exact shape",
          "[geometry][ball_clip]") {
  const auto b = clip_ball(1.0, {{Vec3::UnitX(), 1.0, 3}, {-Vec3::UnitX(), 2.0, 4}});
  CHECK(b.volume == Approx(4 * M_PI / 3).epsilon(1e-15));
  CHECK(b.faces.empty());
  // One plane behind the centre: the small side of the ball, a cap of height R + h, by the
  // closed form and by the exact path.
  const double cap = M_PI * 0.9 * 0.9 * (3 - 0.9) / 3;
  CHECK(clip_ball(1.0, {{Vec3::UnitX(), -0.1, 3}}).volume == Approx(cap).epsilon(1e-14));
  const auto exact_cap = clip_ball(1.0, {{Vec3::UnitX(), -0.1, 3}}, false);
  CHECK(exact_cap.impinged);
  CHECK(exact_cap.volume == Approx(cap).epsilon(1e-13));
  CHECK(exact_cap.free_area == Approx(2 * M_PI * 0.9).epsilon(1e-13));  // zone of height R + h
  CHECK(clip_ball(1.0, {{Vec3::UnitX(), -1.0, 3}}).volume == 0.0);
  // Two meeting caps, one behind the centre: the wedge between them (exact path), against the
  // closed form of a cap minus what the second plane cuts from it (Monte Carlo below).
  const auto wedge = clip_ball(1.0, {{Vec3::UnitX(), -0.1, 3}, {Vec3::UnitY(), 0.2, 4}});
  CHECK(wedge.impinged);
  CHECK(wedge.volume > 0.0);
  CHECK(wedge.volume < cap);
}

TEST_CASE("a centre outside its cell: volumes against Monte Carlo, derivatives, and no jump at h = 0",
          "[geometry][ball_clip]") {
  std::mt19937_64 rng(17);
  // A nearly filled jittered cube whose +x face has passed the centre (h < 0): the centre is
  // outside the cell, as a trial point of a minimiser can put it beyond a wall.
  for (double hx : {-0.05, -0.3, -0.6}) {
    auto planes = jittered_cube(rng, 0.7, 0.08);
    planes[1].h = hx;
    const auto b = clip_ball(1.0, planes);
    REQUIRE(b.impinged);
    double se = 0;
    const double mc = monte_carlo_volume(1.0, planes, 4'000'000, se);
    CHECK(std::abs(b.volume - mc) < 5 * se);  // as in the Monte Carlo test above
    // dV/dR = free area and dV/dh_f = S_f (central differences, as in the derivative test).
    constexpr double kStep = 1e-6, kFD = 1e-6;
    const double dR = (clip_ball(1.0 + kStep, planes).volume - clip_ball(1.0 - kStep, planes).volume) /
                      (2 * kStep);
    CHECK(dR == Approx(b.free_area).epsilon(kFD));
    for (const auto& face : b.faces) {
      auto p = planes, m = planes;
      p[face.id].h += kStep;
      m[face.id].h -= kStep;
      const double dh = (clip_ball(1.0, p).volume - clip_ball(1.0, m).volume) / (2 * kStep);
      CHECK(dh == Approx(face.area).epsilon(kFD));
    }
  }
  // Across h = 0 the shape is continuous: χ and the sign of Ω_f switch together.
  auto planes = jittered_cube(rng, 0.7, 0.08);
  planes[1].h = 1e-12;
  const auto in = clip_ball(1.0, planes);
  planes[1].h = -1e-12;
  const auto out = clip_ball(1.0, planes);
  planes[1].h = 0.0;
  const auto on = clip_ball(1.0, planes);
  CHECK(in.volume == Approx(out.volume).epsilon(1e-11));
  CHECK(in.free_area == Approx(out.free_area).epsilon(1e-11));
  CHECK(on.volume == Approx(in.volume).epsilon(1e-11));
  CHECK(on.free_area == Approx(in.free_area).epsilon(1e-11));
}

TEST_CASE("ball ∩ polyhedron volume against Monte Carlo", "[geometry][ball_clip]") {
  // 4e6 samples: standard error about 4e-4 of the box volume; 5 standard errors is a bound
  // that a correct volume fails with probability < 1e-6.
  std::mt19937_64 rng(11);
  for (double a : {0.95, 0.8, 0.62}) {  // before impingement, impinged, nearly filled
    const auto planes = jittered_cube(rng, a, 0.08);
    const auto b = clip_ball(1.0, planes);
    double se = 0;
    const double mc = monte_carlo_volume(1.0, planes, 4'000'000, se);
    CHECK(std::abs(b.volume - mc) < 5 * se);
  }
}

TEST_CASE("closed-form and exact paths agree where both apply", "[geometry][ball_clip]") {
  // Two planes whose caps nearly touch: the closed form is used; tilting one a hair makes the
  // caps meet and the exact path is used. The volumes must be continuous across the switch.
  const double R = 1.0, h = 0.75;
  const double half_angle = std::acos(h / R);
  auto pair_at = [&](double angle) {
    return std::vector<ClipPlane>{{Vec3::UnitZ(), h, 0},
                                  {Vec3(std::sin(angle), 0, std::cos(angle)), h, 1}};
  };
  const auto apart = clip_ball(R, pair_at(2 * half_angle + 1e-7));
  const auto touching = clip_ball(R, pair_at(2 * half_angle - 1e-7));
  CHECK_FALSE(apart.impinged);
  CHECK(touching.impinged);
  CHECK(apart.volume == Approx(touching.volume).epsilon(1e-9));
  CHECK(apart.free_area == Approx(touching.free_area).epsilon(1e-6));
  REQUIRE(touching.faces.size() == 2);
  CHECK(touching.faces[0].area == Approx(M_PI * (R * R - h * h)).epsilon(1e-6));
}

TEST_CASE("derivatives of the volume: dV/dh = S, dV/dR = free area, dV/dn = -S c",
          "[geometry][ball_clip]") {
  // Central differences with step 1e-6 have truncation error ~1e-12 and rounding ~1e-10 on
  // these O(1) volumes; 1e-6 relative is a safe bound.
  constexpr double kStep = 1e-6, kFD = 1e-6;
  std::mt19937_64 rng(5);
  for (double a : {0.9, 0.72, 0.6}) {
    const auto planes = jittered_cube(rng, a, 0.1);
    const double R = 1.0;
    const auto base = clip_ball(R, planes);
    // dV/dR
    const double dR = (clip_ball(R + kStep, planes).volume - clip_ball(R - kStep, planes).volume) /
                      (2 * kStep);
    CHECK(dR == Approx(base.free_area).epsilon(kFD));
    for (const auto& face : base.faces) {
      const int f = face.id;
      auto shifted = [&](double dh, const Vec3& dn) {
        auto p = planes;
        p[f].h += dh;
        p[f].n = (p[f].n + dn);  // first order: the normal stays unit up to O(step²)
        return clip_ball(R, p).volume;
      };
      const double dh = (shifted(kStep, Vec3::Zero()) - shifted(-kStep, Vec3::Zero())) / (2 * kStep);
      CHECK(dh == Approx(face.area).epsilon(kFD));
      // Rotate the normal in a direction t ⟂ n: dV = −S (c · t) per unit rotation.
      Vec3 t = face.n.unitOrthogonal();
      const double dn = (shifted(0, kStep * t) - shifted(0, -kStep * t)) / (2 * kStep);
      CHECK(dn == Approx(-face.area * face.centroid.dot(t)).margin(kFD * face.area));
    }
  }
}

TEST_CASE("the free area's slope: dA/dR against central differences, caps and impinged balls",
          "[geometry][ball_clip]") {
  // A_free is smooth in R away from the radii where a plane starts to cut (h = R) or two discs
  // start to meet; the random cells below sit far from those. Step 1e-6 as above: truncation
  // ~1e-12, rounding ~1e-10 of O(1) areas.
  constexpr double kStep = 1e-6, kFD = 1e-6;
  std::mt19937_64 rng(41);
  int impinged = 0, caps = 0;
  for (int cell = 0; cell < 60; ++cell) {
    std::vector<ClipPlane> planes;
    // The first cells: two or three shallow caps, mostly apart (the closed form).
    const bool shallow = cell < 15;
    const int m = shallow ? 2 + static_cast<int>(rng() % 2) : 4 + static_cast<int>(rng() % 10);
    for (int k = 0; k < m; ++k)
      planes.push_back({ets::test::random_unit(rng), uniform(rng, shallow ? 0.9 : 0.5, 0.97), k});
    if (cell % 7 == 0) planes.push_back({ets::test::random_unit(rng), -0.2, m});  // centre outside
    const double R = 1.0;
    const auto base = clip_ball(R, planes);
    (base.impinged ? impinged : caps) += 1;
    const double slope = (clip_ball(R + kStep, planes).free_area -
                          clip_ball(R - kStep, planes).free_area) / (2 * kStep);
    INFO("cell " << cell << (base.impinged ? " (impinged)" : " (caps)"));
    CHECK(base.free_area_slope == Approx(slope).epsilon(kFD).margin(kFD));
  }
  CHECK(impinged > 20);
  CHECK(caps > 3);
  // The bare sphere and one cap in closed form: 8πR, and 4πR + 2πh.
  CHECK(clip_ball(2.0, {}).free_area_slope == Approx(16 * M_PI).epsilon(1e-15));
  CHECK(clip_ball(1.0, {{Vec3::UnitZ(), 0.3, 0}}).free_area_slope ==
        Approx(4 * M_PI + 0.6 * M_PI).epsilon(1e-15));
}

TEST_CASE("a filled cell: the ball at the circumradius is the polyhedron", "[geometry][ball_clip]") {
  // Cube of half-side a: circumradius a√3. Volume (2a)³, six faces of area (2a)².
  const double a = 0.7;
  std::vector<ClipPlane> cube;
  for (int axis = 0; axis < 3; ++axis)
    for (double s : {-1.0, 1.0}) {
      Vec3 n = Vec3::Zero();
      n[axis] = s;
      cube.push_back({n, a, static_cast<int>(cube.size())});
    }
  const auto b = clip_ball(a * std::sqrt(3.0), cube);
  CHECK(b.volume == Approx(8 * a * a * a).epsilon(1e-12));
  CHECK(std::abs(b.free_area) < 1e-10);
  REQUIRE(b.faces.size() == 6);
  for (const auto& f : b.faces) {
    CHECK(f.area == Approx(4 * a * a).epsilon(1e-12));
    CHECK((f.centroid - a * f.n).norm() < 1e-12);
  }
}

TEST_CASE("the exact path's face polygons agree with a polyhedron clipped in 3D",
          "[geometry][ball_clip]") {
  // Random cells of 8–16 planes at 0.55–1.05 R (first contact to nearly filled). Both
  // constructions are exact up to rounding in O(1) coordinates, and the vertices closer than
  // 1e-12·size to a plane snap onto it in both: areas and volumes agree to 1e-10 relative.
  constexpr double kAgree = 1e-10;
  std::mt19937_64 rng(23);
  int impinged = 0;
  for (int cell = 0; cell < 200; ++cell) {
    std::vector<ClipPlane> planes;
    const int m = 8 + static_cast<int>(rng() % 9);
    for (int k = 0; k < m; ++k)
      planes.push_back({ets::test::random_unit(rng), uniform(rng, 0.55, 1.05), k});
    const auto b = clip_ball(1.0, planes);
    if (!b.impinged) continue;
    ++impinged;
    double volume = 0;
    const auto reference = polyhedron_faces(1.0, planes, volume);
    CHECK(b.volume == Approx(volume).epsilon(kAgree));
    REQUIRE(b.faces.size() == reference.size());
    for (const FaceContact& f : b.faces) {
      REQUIRE(reference.count(f.id) == 1);
      CHECK(f.area == Approx(reference.at(f.id)).epsilon(kAgree));
    }
  }
  CHECK(impinged > 150);  // the sample does exercise the exact path
}

TEST_CASE("a plane given twice makes one face", "[geometry][ball_clip]") {
  std::mt19937_64 rng(3);
  auto planes = jittered_cube(rng, 0.7, 0.05);
  const auto once = clip_ball(1.0, planes);
  planes.push_back({planes[2].n, planes[2].h, 99});
  const auto twice = clip_ball(1.0, planes);
  CHECK(twice.volume == Approx(once.volume).epsilon(1e-14));
  CHECK(twice.faces.size() == once.faces.size());
  for (const FaceContact& f : twice.faces) CHECK(f.id != 99);  // the plane listed first keeps it
}

TEST_CASE("a clipper made for a larger radius gives clip_ball's shape at each radius",
          "[geometry][ball_clip]") {
  // The R solve's clipper: face polygons made once at `reach` (wider squares, more lines kept,
  // planes with R <= h < reach listed), then cut to each smaller ball's discs. The same shape;
  // its rounding differs only in the polygons' vertices, a few ulps of O(1) coordinates (R = 1),
  // so areas and moments S·c agree to ~1e-15 absolute.
  constexpr double kSameShape = 1e-13;
  std::mt19937_64 rng(29);
  int exact = 0, caps = 0;
  for (int cell = 0; cell < 200; ++cell) {
    std::vector<ClipPlane> planes;
    const int m = 8 + static_cast<int>(rng() % 9);
    for (int k = 0; k < m; ++k)
      planes.push_back({ets::test::random_unit(rng), uniform(rng, 0.55, 1.05), k});
    BallClipper clipper(planes, 1.02);
    for (const double R : {1.0, 0.99, 1.015, 0.9}) {
      const ClippedBall a = clipper.clip(R);
      const ClippedBall b = clip_ball(R, planes);
      (b.impinged ? exact : caps) += 1;
      INFO("cell " << cell << ", R " << R);
      CHECK(a.impinged == b.impinged);
      CHECK(a.volume == Approx(b.volume).epsilon(kSameShape));
      CHECK(a.removed_volume == Approx(b.removed_volume).epsilon(kSameShape));
      CHECK(a.free_area == Approx(b.free_area).epsilon(kSameShape).margin(kSameShape));
      REQUIRE(a.faces.size() == b.faces.size());
      for (std::size_t f = 0; f < a.faces.size(); ++f) {
        CHECK(a.faces[f].id == b.faces[f].id);
        // Absolute in R² and R³: a sliver face keeps its area to ~1e-16 R², not relative.
        CHECK(a.faces[f].area == Approx(b.faces[f].area).epsilon(kSameShape).margin(kSameShape));
        CHECK((a.faces[f].area * a.faces[f].centroid - b.faces[f].area * b.faces[f].centroid)
                  .norm() <= kSameShape);
      }
    }
  }
  CHECK(exact > 400);  // most balls take the exact path, whose polygons are reused
  CHECK(caps > 0);
  // At its own radius the clipper is clip_ball, bit for bit.
  std::vector<ClipPlane> planes;
  for (int k = 0; k < 12; ++k) planes.push_back({ets::test::random_unit(rng), uniform(rng, 0.6, 1.0), k});
  CHECK(BallClipper(planes, 1.0).clip(1.0).volume == clip_ball(1.0, planes).volume);
}
