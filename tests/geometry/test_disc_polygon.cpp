// Disc ∩ convex polygon: areas, centroids and solid angles in the inside, crossing and
// covering cases, against closed forms and a fine quadrature.
#include <catch2/catch.hpp>

#include <cmath>

#include "ets/geometry/disc_polygon.h"
#include "support/approx.h"

using namespace ets;

namespace {

std::vector<Vec2> square(double half, Vec2 centre = Vec2::Zero()) {
  return {centre + Vec2(-half, -half), centre + Vec2(half, -half), centre + Vec2(half, half),
          centre + Vec2(-half, half)};
}

bool inside_polygon(const std::vector<Vec2>& poly, const Vec2& p) {
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec2 e = poly[(k + 1) % poly.size()] - poly[k], q = p - poly[k];
    if (e.x() * q.y() - e.y() * q.x() < 0) return false;
  }
  return true;
}

// Midpoint quadrature in polar coordinates over the disc: area, first moment and solid angle.
DiscPolygonResult quadrature(double rho, double h, const std::vector<Vec2>& poly) {
  const int nr = 1200, nt = 2400;
  DiscPolygonResult q;
  Vec2 moment = Vec2::Zero();
  for (int a = 0; a < nr; ++a) {
    const double r = (a + 0.5) * rho / nr, dr = rho / nr;
    for (int b = 0; b < nt; ++b) {
      const double t = (b + 0.5) * 2 * M_PI / nt, dt = 2 * M_PI / nt;
      const Vec2 p(r * std::cos(t), r * std::sin(t));
      if (!inside_polygon(poly, p)) continue;
      const double dA = r * dr * dt;
      q.area += dA;
      moment += p * dA;
      q.solid_angle += h / std::pow(r * r + h * h, 1.5) * dA;
    }
  }
  q.centroid = moment / q.area;
  return q;
}

}  // namespace

TEST_CASE("disc inside a polygon is the full disc", "[geometry][disc_polygon]") {
  const double rho = 0.8, h = 0.6;  // R = 1
  const auto r = disc_polygon(rho, h, square(1.0));
  CHECK(r.disc_inside);
  CHECK(r.area == Approx(M_PI * rho * rho).epsilon(1e-14));
  CHECK(r.centroid.norm() < 1e-15);
  CHECK(r.solid_angle == Approx(2 * M_PI * (1 - h / 1.0)).epsilon(1e-14));
}

TEST_CASE("polygon inside the disc is the polygon", "[geometry][disc_polygon]") {
  const double rho = 2.0, h = 0.5;
  const Vec2 c(0.3, -0.2);
  const auto r = disc_polygon(rho, h, square(0.5, c));
  CHECK(r.area == Approx(1.0).epsilon(1e-14));
  CHECK((r.centroid - c).norm() < 1e-14);
  // Solid angle of the square against quadrature of h/|p|³ (≈ 1e-6 relative at this grid).
  const auto q = quadrature(rho, h, square(0.5, c));
  CHECK(r.solid_angle == Approx(q.solid_angle).epsilon(1e-4));
}

TEST_CASE("disjoint polygon and disc give nothing", "[geometry][disc_polygon]") {
  const auto r = disc_polygon(1.0, 0.5, square(0.2, Vec2(3.0, 0.0)));
  CHECK(r.area == 0.0);
  CHECK(r.solid_angle == 0.0);
}

TEST_CASE("a half-plane cuts a disc into a circular segment", "[geometry][disc_polygon]") {
  // Polygon: the big square cut at x = a. Segment area ρ²acos(a/ρ) − a sqrt(ρ² − a²) on x > a.
  const double rho = 1.0, h = 0.3, a = 0.4;
  const std::vector<Vec2> poly = {{-5, -5}, {a, -5}, {a, 5}, {-5, 5}};
  const auto r = disc_polygon(rho, h, poly);
  const double segment = rho * rho * std::acos(a / rho) - a * std::sqrt(rho * rho - a * a);
  CHECK(r.area == Approx(M_PI * rho * rho - segment).epsilon(1e-13));
  // Centroid of the removed segment is at x = 2 (ρ² − a²)^{3/2} / (3 · segment).
  const double xs = 2.0 * std::pow(rho * rho - a * a, 1.5) / (3.0 * segment);
  CHECK(r.centroid.x() == Approx(-segment * xs / (M_PI - segment)).epsilon(1e-12));
  CHECK(std::abs(r.centroid.y()) < 1e-14);
}

TEST_CASE("crossing and covering polygons against quadrature", "[geometry][disc_polygon]") {
  // Quadrature of 1200 x 2400 cells: its error is below 1e-4 relative on these shapes (boundary
  // cells are either in or out), so 5e-4 is a safe bound.
  constexpr double kQuadrature = 5e-4;
  const double rho = 1.0, h = 0.4;
  const std::vector<std::vector<Vec2>> polys = {
      square(0.8),                                       // corners outside, edges inside
      square(0.6, Vec2(0.7, 0.2)),                        // off-centre, crossing
      {{-0.9, -0.9}, {0.95, -0.3}, {0.1, 0.95}},          // triangle, vertices outside
      {{-0.2, -1.5}, {0.3, -1.5}, {0.3, 1.5}, {-0.2, 1.5}},  // strip through the disc
      {{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}},   // one corner inside
  };
  for (const auto& poly : polys) {
    const auto r = disc_polygon(rho, h, poly);
    const auto q = quadrature(rho, h, poly);
    CHECK(r.area == Approx(q.area).epsilon(kQuadrature));
    CHECK((r.centroid - q.centroid).norm() < kQuadrature);
    CHECK(r.solid_angle == Approx(q.solid_angle).epsilon(kQuadrature));
  }
}

TEST_CASE("a polygon vertex exactly on the circle is no special case", "[geometry][disc_polygon]") {
  // Square of half-diagonal ρ: its corners lie on the circle; the intersection is the square.
  const double rho = 1.0;
  const double half = rho / std::sqrt(2.0);
  const auto r = disc_polygon(rho, 0.5, square(half));
  CHECK(r.area == Approx(2.0).epsilon(1e-12));
  // A square slightly bigger: area continuous.
  const auto r2 = disc_polygon(rho, 0.5, square(half * (1 + 1e-13)));
  CHECK(r2.area == Approx(2.0).epsilon(1e-11));
  const auto r3 = disc_polygon(rho, 0.5, square(half * (1 - 1e-13)));
  CHECK(r3.area == Approx(2.0).epsilon(1e-11));
}

TEST_CASE("the arcs' angle, from one arc of nearly a full turn to four tiny ones",
          "[geometry][disc_polygon]") {
  // arc_angle is the angle the region's boundary runs along the circle (∂A_free/∂R of the R
  // solve); area and solid angle hold it as the sectors' share. Closed forms; 1e-12 covers
  // the rounding of a few dozen operations on O(1) values.
  constexpr double kRounding = 1e-12;
  const double rho = 1.0, h = 0.3, R = std::sqrt(rho * rho + h * h);
  SECTION("a half-plane that cuts off a sliver: one arc of 2π − 2 acos(a/ρ)") {
    for (const double a : {0.4, 0.999999, -0.7}) {
      const std::vector<Vec2> poly = {{-5, -5}, {a, -5}, {a, 5}, {-5, 5}};
      const auto r = disc_polygon(rho, h, poly);
      const double half = std::acos(a / rho);
      CHECK(r.arc_angle == Approx(2.0 * M_PI - 2.0 * half).epsilon(kRounding));
      CHECK(r.area == Approx(rho * rho * (M_PI - half) + a * std::sqrt(rho * rho - a * a))
                          .epsilon(kRounding));
    }
  }
  SECTION("a square whose corners stick out: four arcs of π/2 − 2 acos(w/ρ)") {
    for (const double w : {0.8, 0.7072, 0.999}) {
      const auto r = disc_polygon(rho, h, square(w));
      const double corner = std::acos(w / rho);
      CHECK(r.arc_angle == Approx(2.0 * M_PI - 8.0 * corner).epsilon(kRounding));
      const double area = rho * rho * (M_PI - 4.0 * corner) + 4.0 * w * std::sqrt(rho * rho - w * w);
      CHECK(r.area == Approx(area).epsilon(kRounding));
      // The solid angle: each arc's sector gives θ(1 − h/R), the rest the quadrature's.
      const auto q = quadrature(rho, h, square(w));
      CHECK(r.solid_angle == Approx(q.solid_angle).epsilon(5e-4));
      CHECK(r.solid_angle > r.arc_angle * (1.0 - h / R));
    }
  }
  SECTION("a square just past its circumscribed size: four arcs of 2ε, not full turns") {
    for (const double eps : {1e-8, 1e-12}) {
      const double w = rho / std::sqrt(2.0) * (1.0 + eps);
      const auto r = disc_polygon(rho, h, square(w));
      CHECK(r.arc_angle >= 0.0);
      CHECK(r.arc_angle == Approx(2.0 * M_PI - 8.0 * std::acos(w / rho)).margin(1e-14));
      CHECK(r.arc_angle < 10.0 * eps);
      const double corner = std::acos(w / rho);
      CHECK(r.area == Approx(rho * rho * (M_PI - 4.0 * corner) +
                             4.0 * w * std::sqrt(rho * rho - w * w)).epsilon(kRounding));
    }
  }
}
