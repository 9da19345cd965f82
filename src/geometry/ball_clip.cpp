#include "ets/geometry/ball_clip.h"

#include <cmath>

#include "ets/geometry/disc_polygon.h"
#include "ets/geometry/polyhedron.h"

namespace ets {
namespace {

// Two caps meet when the angle between their normals is below the sum of their half-angles:
// acos(n_f·n_g) < acos(h_f/R) + acos(h_g/R). Compared through cosines to avoid acos:
// cos(a + b) = cos a cos b − sin a sin b, and acos is decreasing.
bool caps_meet(const ClipPlane& f, const ClipPlane& g, double R) {
  const double cf = f.h / R, cg = g.h / R;
  const double sf = std::sqrt(std::max(0.0, 1.0 - cf * cf));
  const double sg = std::sqrt(std::max(0.0, 1.0 - cg * cg));
  return f.n.dot(g.n) > cf * cg - sf * sg;
}

// An orthonormal basis (e1, e2) of the plane with e1 × e2 = n.
void plane_basis(const Vec3& n, Vec3& e1, Vec3& e2) {
  const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  e1 = (a - a.dot(n) * n).normalized();
  e2 = n.cross(e1);
}

double ball_volume(double R) { return 4.0 * M_PI * R * R * R / 3.0; }

ClippedBall closed_form(double R, const std::vector<const ClipPlane*>& cut) {
  ClippedBall out;
  out.free_area = 4.0 * M_PI * R * R;
  out.faces.reserve(cut.size());
  for (const ClipPlane* p : cut) {
    out.removed_volume += cap_volume(R, p->h);
    out.free_area -= 2.0 * M_PI * R * (R - p->h);
    out.faces.push_back({p->id, p->n, p->h, M_PI * (R * R - p->h * p->h), p->h * p->n});
  }
  out.volume = ball_volume(R) - out.removed_volume;
  return out;
}

ClippedBall exact(double R, const std::vector<const ClipPlane*>& cut) {
  ClippedBall out;
  out.impinged = true;
  // The ball lies inside the cube [−2R, 2R]³; its faces (tagged kBoundingFaceId) never touch it.
  ConvexPolyhedron poly = ConvexPolyhedron::box(Vec3::Constant(-2.0 * R), Vec3::Constant(2.0 * R));
  for (const ClipPlane* p : cut) poly.clip(*p);

  double sum_solid = 0.0;
  std::vector<Vec2> loop;
  for (const PolyFace& face : poly.faces()) {
    if (face.id == kBoundingFaceId) continue;
    const double rho2 = R * R - face.h * face.h;
    if (rho2 <= 0.0) continue;
    Vec3 e1, e2;
    plane_basis(face.n, e1, e2);
    loop.clear();
    for (const Vec3& v : face.vertices) loop.emplace_back(v.dot(e1), v.dot(e2));
    const DiscPolygonResult dp = disc_polygon(std::sqrt(rho2), face.h, loop);
    if (dp.area <= 0.0) continue;
    // The cone over Γ_f, removed from the ball's sector of the same solid angle.
    out.removed_volume += (R * R * R * dp.solid_angle - face.h * dp.area) / 3.0;
    sum_solid += dp.solid_angle;
    out.faces.push_back({face.id, face.n, face.h, dp.area,
                         face.h * face.n + dp.centroid.x() * e1 + dp.centroid.y() * e2});
  }
  out.free_area = R * R * (4.0 * M_PI - sum_solid);
  out.volume = ball_volume(R) - out.removed_volume;
  return out;
}

}  // namespace

double cap_volume(double R, double h) {
  const double t = R - h;
  return M_PI * t * t * (2.0 * R + h) / 3.0;
}

ClippedBall clip_ball(double R, const std::vector<ClipPlane>& planes, bool closed_form_caps) {
  std::vector<const ClipPlane*> cut;
  cut.reserve(planes.size());
  bool centre_outside = false;
  for (const ClipPlane& p : planes) {
    if (p.h <= -R) return ClippedBall{true, false, 0.0, ball_volume(R), 0.0, {}};
    if (p.h >= R) continue;
    cut.push_back(&p);
    centre_outside = centre_outside || p.h <= 0.0;
  }
  if (!closed_form_caps && !centre_outside && !cut.empty()) return exact(R, cut);
  for (std::size_t a = 0; a < cut.size(); ++a)
    for (std::size_t b = a + 1; b < cut.size(); ++b)
      if (caps_meet(*cut[a], *cut[b], R)) {
        if (!centre_outside) return exact(R, cut);
        ClippedBall invalid;
        invalid.valid = false;
        return invalid;
      }
  return closed_form(R, cut);
}

}  // namespace ets
