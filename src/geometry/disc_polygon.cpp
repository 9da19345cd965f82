#include "ets/geometry/disc_polygon.h"

#include <algorithm>
#include <cmath>

// The region is integrated along its boundary (Green's theorem, and a fan of triangles and
// sectors about the disc centre for the solid angle). The boundary is the polygon's edges where
// they run inside the disc, joined by counter-clockwise arcs of the circle from each exit point
// to the next entry point.

namespace ets {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// The solid angle of the triangle (origin, a, b) of the plane seen from height h > 0, as the
// complex number whose argument is half of it (Van Oosterom & Strackee 1983, divided by h):
// positive when a → b turns counter-clockwise about the origin. Its real part
// |a'||b'| + a·b + h(|a'| + |b'| + h), with |a'| = sqrt(|a|² + h²) >= |a|, is positive, so each
// half-angle lies in (−π/2, π/2).
Vec2 triangle_turn(const Vec2& a, const Vec2& b, double h) {
  const double la = std::sqrt(a.squaredNorm() + h * h);
  const double lb = std::sqrt(b.squaredNorm() + h * h);
  return Vec2(la * lb + a.dot(b) + h * (la + lb + h), cross(a, b));
}

// Accumulates ∮ contributions of boundary pieces.
struct BoundaryIntegrals {
  double rho, h, R;
  double area = 0.0;
  Vec2 moment = Vec2::Zero();
  double solid_angle = 0.0;
  double arc_angle = 0.0;
  // The segments' solid angles, summed as the product of their turns (one atan2 at the end
  // instead of one per segment): `turn` is the product scaled to |re| + |im| = 1, `wraps` the
  // times its argument crossed the negative real axis (each factor turns by less than π/2, so a
  // crossing is a change of half-plane in the direction of the turn).
  Vec2 turn = Vec2(1.0, 0.0);
  int wraps = 0;

  void segment(const Vec2& a, const Vec2& b) {
    const double twice = cross(a, b);
    area += 0.5 * twice;
    moment += (a + b) * (twice / 6.0);
    const Vec2 w = triangle_turn(a, b, h);
    const bool upper = turn.y() >= 0.0;
    Vec2 next(turn.x() * w.x() - turn.y() * w.y(), turn.x() * w.y() + turn.y() * w.x());
    next /= std::abs(next.x()) + std::abs(next.y());
    const bool next_upper = next.y() >= 0.0;
    if (w.y() > 0.0 && upper && !next_upper) ++wraps;
    if (w.y() < 0.0 && !upper && next_upper) --wraps;
    turn = next;
  }
  // The segments' total (−0 taken as +0, the upper half-plane, as in the wrap test).
  double segments_solid_angle() const {
    return 2.0 * (std::atan2(turn.y() + 0.0, turn.x()) + 2.0 * M_PI * wraps);
  }
  void arc(const Vec2& from, const Vec2& to) {
    // Counter-clockwise angle from `from` to `to`, in [0, 2π). A tiny negative value is the
    // rounding of coincident points (a vertex on the circle), not a full turn.
    double dtheta = std::atan2(cross(from, to), from.dot(to));
    if (dtheta < 0.0) dtheta = dtheta > -1e-10 ? 0.0 : dtheta + 2.0 * M_PI;
    area += 0.5 * rho * rho * dtheta;
    arc_angle += dtheta;
    // ∫ over the arc of (x, y) dA = (ρ³/3)(sin θb − sin θa, cos θa − cos θb), and both ends lie
    // on the circle: (cos θ, sin θ) = p/ρ.
    const double c = rho * rho / 3.0;
    moment += Vec2(c * (to.y() - from.y()), c * (from.x() - to.x()));
    solid_angle += dtheta * (1.0 - h / R);
  }
};

struct Crossing {
  double t_in, t_out;  // parameters of entry and exit along the edge, t_in < t_out
  bool hits;
};

// Where the segment a + t(b − a), t in [0, 1], is inside the circle |p| = rho.
Crossing circle_crossing(const Vec2& a, const Vec2& b, double rho) {
  const Vec2 d = b - a;
  const double A = d.squaredNorm();
  const double B = 2.0 * a.dot(d);
  const double C = a.squaredNorm() - rho * rho;
  const double disc = B * B - 4.0 * A * C;
  if (A <= 0.0 || disc <= 0.0) return {0.0, 0.0, false};
  const double s = std::sqrt(disc);
  // Numerically stable roots.
  const double q = -0.5 * (B + std::copysign(s, B));
  double t0 = q / A, t1 = (q != 0.0) ? C / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  return {std::clamp(t0, 0.0, 1.0), std::clamp(t1, 0.0, 1.0), true};
}

}  // namespace

DiscPolygonResult disc_polygon(double rho, double h, const std::vector<Vec2>& polygon) {
  DiscPolygonResult out;
  const int n = static_cast<int>(polygon.size());
  if (n < 3 || rho <= 0.0) return out;
  const double rho2 = rho * rho;
  // A vertex within rounding of the circle counts as inside, so a polygon inscribed in the
  // circle (a filled cell at its circumradius) is the polygon, not a tie.
  constexpr double kOnCircle = 1e-12;
  const double inside2 = rho2 * (1.0 + kOnCircle);
  BoundaryIntegrals acc{rho, h, std::sqrt(rho2 + h * h)};

  // Boundary pieces in order; each exit point waits for the next entry point to close an arc.
  bool have_exit = false, any_piece = false;
  Vec2 pending_exit, first_entry;
  bool first_is_entry = false, first_seen = false;
  auto enter = [&](const Vec2& p) {
    if (have_exit) {
      acc.arc(pending_exit, p);
      have_exit = false;
    } else if (!first_seen) {
      first_entry = p;
      first_is_entry = true;
    }
    first_seen = true;
  };
  auto leave = [&](const Vec2& p) {
    first_seen = true;
    pending_exit = p;
    have_exit = true;
  };

  // A crossing shorter than this fraction of its edge is a tangency, not a chord.
  constexpr double kTangentChord = 1e-12;
  for (int k = 0; k < n; ++k) {
    const Vec2& a = polygon[k];
    const Vec2& b = polygon[(k + 1) % n];
    const bool in_a = a.squaredNorm() <= inside2, in_b = b.squaredNorm() <= inside2;
    if (in_a && in_b) {
      if (!first_seen) first_seen = true;
      acc.segment(a, b);
      any_piece = true;
      continue;
    }
    const Crossing c = circle_crossing(a, b, rho);
    if (in_a) {  // leaves the disc
      const Vec2 p = a + c.t_out * (b - a);
      acc.segment(a, p);
      leave(p);
      any_piece = true;
    } else if (in_b) {  // enters the disc
      const Vec2 p = a + c.t_in * (b - a);
      enter(p);
      acc.segment(p, b);
      any_piece = true;
    } else if (c.hits && c.t_out - c.t_in > kTangentChord && c.t_in > 0.0 && c.t_out < 1.0) {
      const Vec2 p = a + c.t_in * (b - a), q = a + c.t_out * (b - a);
      enter(p);
      acc.segment(p, q);
      leave(q);
      any_piece = true;
    }
  }
  if (have_exit && first_is_entry) acc.arc(pending_exit, first_entry);

  if (!any_piece) {
    // No edge meets the disc: the disc is inside the polygon, or they are disjoint.
    for (int k = 0; k < n; ++k)
      if (cross(polygon[(k + 1) % n] - polygon[k], -polygon[k]) < 0.0) return out;
    out.area = M_PI * rho2;
    out.solid_angle = 2.0 * M_PI * (1.0 - h / acc.R);
    out.disc_inside = true;
    out.arc_angle = 2.0 * M_PI;
    return out;
  }
  out.area = acc.area;
  out.centroid = acc.area > 0.0 ? Vec2(acc.moment / acc.area) : Vec2::Zero();
  out.solid_angle = acc.solid_angle + acc.segments_solid_angle();
  out.arc_angle = acc.arc_angle;
  return out;
}

}  // namespace ets
