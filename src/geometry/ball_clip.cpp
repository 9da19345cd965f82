#include "ets/geometry/ball_clip.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <vector>

#include "ets/geometry/disc_polygon.h"

namespace ets {
namespace {

// Two caps meet when the angle between their normals is below the sum of their half-angles:
// acos(n_f·n_g) < acos(h_f/R) + acos(h_g/R). Compared through cosines to avoid acos:
// cos(a + b) = cos a cos b − sin a sin b, and acos is decreasing.
// cf = h_f/R and sf = sqrt(1 − cf²) are the cosine and sine of f's half-angle.
bool caps_meet(const Vec3& nf, double cf, double sf, const Vec3& ng, double cg, double sg) {
  return nf.dot(ng) > cf * cg - sf * sg;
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
  double sum_h = 0.0;
  for (const ClipPlane* p : cut) {
    sum_h += p->h;
    out.removed_volume += cap_volume(R, p->h);
    out.free_area -= 2.0 * M_PI * R * (R - p->h);
    out.faces.push_back({p->id, p->n, p->h, M_PI * (R * R - p->h * p->h), p->h * p->n});
  }
  out.volume = ball_volume(R) - out.removed_volume;
  out.free_area_slope = 2.0 * out.free_area / R - 2.0 * M_PI * sum_h;
  return out;
}

// The face polygon of plane f in f's coordinates (y = h_f n_f + u e1 + v e2): a square around
// the disc of radius rho, cut by the half-plane a u + b v <= c of every other plane g, with
// a = n_g·e1, b = n_g·e2 and c = h_g − h_f n_f·n_g. This is the face of the polyhedron ∩ the
// disc's square, so disc ∩ polygon is the face Γ_f; lines that miss the disc are left out.
// Nothing but the square and that test depends on R: the polygon made for the disc of a ball
// of radius R serves every smaller ball (its disc lies inside, and a line that misses the
// larger disc misses the smaller one).
// Points closer than kOnLine·R to a line count as on it. Where a plane g coincides with f over
// the whole polygon (every vertex on its line), the face belongs to the plane listed first, as
// when the planes clip a polyhedron in turn. Sutherland–Hodgman on each line; a crossing is
// evaluated from its inside end.
void face_polygon(std::size_t f, const std::vector<const ClipPlane*>& cut, double R, double rho,
                  const Vec3& e1, const Vec3& e2, std::vector<Vec2>& loop,
                  std::vector<Vec2>& scratch, std::vector<double>& d) {
  constexpr double kOnLine = 1e-12;
  constexpr double kClear = 1.0 + 1e-9;  // clear by far more than rounding
  const double tol = kOnLine * R;
  const ClipPlane& pf = *cut[f];
  const double s = 2.0 * rho;  // the square's edges stay well clear of the disc's rim
  loop.assign({Vec2(-s, -s), Vec2(s, -s), Vec2(s, s), Vec2(-s, s)});
  for (std::size_t g = 0; g < cut.size() && !loop.empty(); ++g) {
    if (g == f) continue;
    const ClipPlane& pg = *cut[g];
    const double a = pg.n.dot(e1), b = pg.n.dot(e2), c = pg.h - pf.h * pf.n.dot(pg.n);
    // A line clear of the disc (distance c / |(a, b)| > rho, the disc on its inner side; c above
    // the tolerance, so never a coincident plane) cuts only the square's corners, outside the
    // disc: Γ_f is the same without it.
    if (c > tol && c * c > kClear * rho * rho * (a * a + b * b)) continue;
    bool any_in = false, any_out = false;
    d.resize(loop.size());
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const double e = a * loop[k].x() + b * loop[k].y() - c;
      d[k] = std::abs(e) <= tol ? 0.0 : e;
      any_in |= d[k] < 0.0;
      any_out |= d[k] > 0.0;
    }
    if (!any_out && (any_in || g > f)) continue;
    if (!any_in) {
      loop.clear();
      break;
    }
    scratch.clear();
    const std::size_t m = loop.size();
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t l = (k + 1) % m;
      if (d[k] <= 0.0) scratch.push_back(loop[k]);
      if ((d[k] < 0.0 && d[l] > 0.0) || (d[k] > 0.0 && d[l] < 0.0)) {
        const bool k_in = d[k] < 0.0;
        const Vec2& in = k_in ? loop[k] : loop[l];
        const Vec2& out = k_in ? loop[l] : loop[k];
        const double din = k_in ? d[k] : d[l], dout = k_in ? d[l] : d[k];
        scratch.push_back(in + (din / (din - dout)) * (out - in));
      }
    }
    loop.swap(scratch);
  }
}

}  // namespace

BallClipper::BallClipper(const std::vector<ClipPlane>& planes, double reach) : reach_(reach) {
  cut_.reserve(planes.size());
  for (const ClipPlane& p : planes) {
    lowest_h_ = std::min(lowest_h_, p.h);
    if (p.h < reach) cut_.push_back(&p);
  }
}

// The polygons of every plane of cut_ that meets the ball of radius reach, made once.
void BallClipper::make_polygons() {
  polygons_made_ = true;
  const std::size_t n = cut_.size();
  bases_.resize(n);
  polygons_.resize(n);
  std::vector<Vec2> scratch;
  std::vector<double> d;
  for (std::size_t f = 0; f < n; ++f) {
    const ClipPlane& p = *cut_[f];
    plane_basis(p.n, bases_[f].first, bases_[f].second);
    const double rho2 = reach_ * reach_ - p.h * p.h;
    if (rho2 > 0.0) {
      face_polygon(f, cut_, reach_, std::sqrt(rho2), bases_[f].first, bases_[f].second,
                   polygons_[f], scratch, d);
    }
  }
}

// vol(Ω) by the divergence theorem about the centre, ∮ y·ν dA / 3 = (R·A_free + Σ h_f S_f)/3,
// and A_free by Gauss's theorem on ∂Ω: its solid angle seen from the centre, 4π when the centre
// is inside Ω and 0 when it is not, is A_free/R² plus the signed solid angles Ω_f of the faces
// (negative for a face with h_f < 0, seen from behind). So A_free = R²(4π χ − Σ Ω_f), with χ = 1
// when every h_f >= 0, and the shape is exact for a centre outside its cell or its container.
ClippedBall BallClipper::exact(double R) {
  // A face within this of the centre is seen from this height, on its inner side: the limit of
  // its solid angle as h → 0+ (at h = 0 the fan of triangles about the centre's foot degenerates).
  constexpr double kOnPlane = 1e-14;
  if (!polygons_made_) make_polygons();
  ClippedBall out;
  out.impinged = true;
  out.faces.reserve(cut_.size());
  double sum_solid = 0.0, sum_h_arc = 0.0;
  bool centre_inside = true;
  for (std::size_t f = 0; f < cut_.size(); ++f) {
    const ClipPlane& p = *cut_[f];
    centre_inside = centre_inside && p.h >= 0.0;
    const double rho2 = R * R - p.h * p.h;
    if (rho2 <= 0.0) continue;
    const double rho = std::sqrt(rho2);
    const Vec3& e1 = bases_[f].first;
    const Vec3& e2 = bases_[f].second;
    const std::vector<Vec2>& loop = polygons_[f];
    if (loop.size() < 3) continue;
    // The solid angle of Γ_f seen from −h is minus that seen from h (a mirror image).
    const DiscPolygonResult dp = disc_polygon(rho, std::max(std::abs(p.h), kOnPlane * R), loop);
    if (dp.area <= 0.0) continue;
    const double solid_angle = p.h < 0.0 ? -dp.solid_angle : dp.solid_angle;
    // The cone over Γ_f, removed from the ball's sector of the same solid angle.
    out.removed_volume += (R * R * R * solid_angle - p.h * dp.area) / 3.0;
    sum_solid += solid_angle;
    sum_h_arc += p.h * dp.arc_angle;
    out.faces.push_back({p.id, p.n, p.h, dp.area,
                         p.h * p.n + dp.centroid.x() * e1 + dp.centroid.y() * e2});
  }
  if (!centre_inside) out.removed_volume += ball_volume(R);
  out.free_area = R * R * ((centre_inside ? 4.0 * M_PI : 0.0) - sum_solid);
  out.free_area_slope = 2.0 * out.free_area / R - sum_h_arc;
  out.volume = ball_volume(R) - out.removed_volume;
  return out;
}

ClippedBall BallClipper::clip(double R, bool closed_form_caps) {
  assert(R <= reach_);
  if (lowest_h_ <= -R) {  // nothing left
    ClippedBall none;
    none.removed_volume = ball_volume(R);
    return none;
  }
  // The planes that cut this ball: all of cut_ when R is the reach (clip_ball), else those
  // with h < R.
  std::vector<const ClipPlane*> below;
  const bool all_cut =
      std::all_of(cut_.begin(), cut_.end(), [R](const ClipPlane* p) { return p->h < R; });
  if (!all_cut) {
    below.reserve(cut_.size());
    for (const ClipPlane* p : cut_)
      if (p->h < R) below.push_back(p);
  }
  const std::vector<const ClipPlane*>& cut = all_cut ? cut_ : below;
  if (cut.empty()) return closed_form(R, cut);
  if (!closed_form_caps) return exact(R);
  // The angle test of every pair, with each cap's cosine and sine made once.
  constexpr std::size_t kOnStack = 32;
  std::array<double, 2 * kOnStack> stack;
  std::vector<double> heap;
  double* cs = stack.data();
  if (cut.size() > kOnStack) {
    heap.resize(2 * cut.size());
    cs = heap.data();
  }
  for (std::size_t a = 0; a < cut.size(); ++a) {
    const double c = cut[a]->h / R;
    cs[2 * a] = c;
    cs[2 * a + 1] = std::sqrt(std::max(0.0, 1.0 - c * c));
  }
  for (std::size_t a = 0; a < cut.size(); ++a)
    for (std::size_t b = a + 1; b < cut.size(); ++b)
      if (caps_meet(cut[a]->n, cs[2 * a], cs[2 * a + 1], cut[b]->n, cs[2 * b], cs[2 * b + 1]))
        return exact(R);
  return closed_form(R, cut);
}

double cap_volume(double R, double h) {
  const double t = R - h;
  return M_PI * t * t * (2.0 * R + h) / 3.0;
}

ClippedBall clip_ball(double R, const std::vector<ClipPlane>& planes, bool closed_form_caps) {
  return BallClipper(planes, R).clip(R, closed_form_caps);
}

}  // namespace ets
