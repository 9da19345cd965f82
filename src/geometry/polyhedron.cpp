#include "ets/geometry/polyhedron.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Geometry>

namespace ets {

namespace {

// Vertices closer than kRelativeTolerance·scale to a cutting plane count as on it. Rounding
// in y·n − h is a few ulps of the coordinates (≈ 1e-16·scale), so this is far above noise,
// and far below any geometric feature a cell can meaningfully have.
constexpr double kRelativeTolerance = 1e-12;

enum class Side { In, On, Out };

Side classify(double d, double tol) {
  if (d > tol) return Side::Out;
  if (d < -tol) return Side::In;
  return Side::On;
}

// The point where the edge (in, out) crosses the plane. Always evaluated from the inside end,
// so both faces that share the edge get bit-identical points and the surface stays closed.
Vec3 crossing(const Vec3& in, double d_in, const Vec3& out, double d_out) {
  const double t = d_in / (d_in - d_out);
  return in + t * (out - in);
}

// Returns the representative of p among the cap points (a point within `tol`), adding p if it
// is new. Merging here, before the cap is assembled, keeps the side faces and the cap on the
// same vertices.
const Vec3& snap(const Vec3& p, double tol, std::vector<Vec3>& cap) {
  for (const Vec3& q : cap) {
    if ((q - p).squaredNorm() <= tol * tol) return q;
  }
  cap.push_back(p);
  return cap.back();
}

// Gives a bounding-box face that lies in `plane` (same orientation) the plane's id, n and h.
void adopt_coincident_bounding_face(const ClipPlane& plane, double tol,
                                    std::vector<PolyFace>& faces) {
  for (PolyFace& f : faces) {
    if (f.id != kBoundingFaceId || f.n.dot(plane.n) <= 0.0) continue;
    const bool in_plane = std::all_of(f.vertices.begin(), f.vertices.end(), [&](const Vec3& v) {
      return classify(v.dot(plane.n) - plane.h, tol) == Side::On;
    });
    if (in_plane) {
      f.id = plane.id;
      f.n = plane.n;
      f.h = plane.h;
      return;
    }
  }
}

// A monotone stand-in for atan2(y, x) in [0, 4) (the "diamond angle"); 0 at the origin.
double pseudo_angle(double x, double y) {
  const double l1 = std::abs(x) + std::abs(y);
  if (l1 == 0.0) return 0.0;
  if (y >= 0.0) return x >= 0.0 ? y / l1 : 1.0 - x / l1;
  return x < 0.0 ? 2.0 - y / l1 : 3.0 + x / l1;
}

// Orders the points of a convex planar polygon counter-clockwise around n (seen from the side
// n points to), by angle about their centroid, which lies inside the polygon.
void sort_counter_clockwise(const Vec3& n, std::vector<Vec3>& points) {
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  const Vec3 u = n.unitOrthogonal();
  const Vec3 w = n.cross(u);
  std::vector<std::pair<double, Vec3>> by_angle;
  by_angle.reserve(points.size());
  for (const Vec3& p : points) {
    const Vec3 r = p - centre;
    by_angle.emplace_back(pseudo_angle(r.dot(u), r.dot(w)), p);
  }
  std::sort(by_angle.begin(), by_angle.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t k = 0; k < points.size(); ++k) points[k] = by_angle[k].second;
}

}  // namespace

ConvexPolyhedron ConvexPolyhedron::box(const Vec3& lo, const Vec3& hi) {
  ConvexPolyhedron p;
  p.scale_ = std::max({lo.norm(), hi.norm(), (hi - lo).norm()});
  if (!(hi.array() > lo.array()).all()) return p;

  // corner(ix, iy, iz) picks lo (0) or hi (1) per axis.
  auto corner = [&](int ix, int iy, int iz) {
    return Vec3(ix ? hi.x() : lo.x(), iy ? hi.y() : lo.y(), iz ? hi.z() : lo.z());
  };
  auto face = [&](const Vec3& n, double h, const Vec3& a, const Vec3& b, const Vec3& c,
                  const Vec3& d) {
    p.faces_.push_back(PolyFace{kBoundingFaceId, n, h, {a, b, c, d}});
  };
  // Each loop runs counter-clockwise seen from outside: (b − a) × (c − b) points along n.
  face(-Vec3::UnitX(), -lo.x(), corner(0, 0, 0), corner(0, 0, 1), corner(0, 1, 1), corner(0, 1, 0));
  face(Vec3::UnitX(), hi.x(), corner(1, 0, 0), corner(1, 1, 0), corner(1, 1, 1), corner(1, 0, 1));
  face(-Vec3::UnitY(), -lo.y(), corner(0, 0, 0), corner(1, 0, 0), corner(1, 0, 1), corner(0, 0, 1));
  face(Vec3::UnitY(), hi.y(), corner(0, 1, 0), corner(0, 1, 1), corner(1, 1, 1), corner(1, 1, 0));
  face(-Vec3::UnitZ(), -lo.z(), corner(0, 0, 0), corner(0, 1, 0), corner(1, 1, 0), corner(1, 0, 0));
  face(Vec3::UnitZ(), hi.z(), corner(0, 0, 1), corner(1, 0, 1), corner(1, 1, 1), corner(0, 1, 1));
  return p;
}

bool ConvexPolyhedron::clip(const ClipPlane& plane) {
  if (faces_.empty()) return false;
  const double tol = kRelativeTolerance * scale_;

  // Signed distances of the loop vertices, face after face; 0 for a vertex on the plane.
  // Equal coordinates give equal distances, so a vertex shared by several faces is
  // classified the same way in all of them.
  std::size_t loop_points = 0;
  for (const PolyFace& f : faces_) loop_points += f.vertices.size();
  std::vector<double> dist;
  dist.reserve(loop_points);
  bool any_in = false;
  bool any_out = false;
  for (const PolyFace& f : faces_) {
    for (const Vec3& v : f.vertices) {
      const double d = v.dot(plane.n) - plane.h;
      const Side s = classify(d, tol);
      any_in |= s == Side::In;
      any_out |= s == Side::Out;
      dist.push_back(s == Side::On ? 0.0 : d);
    }
  }
  if (!any_out) {
    adopt_coincident_bounding_face(plane, tol, faces_);
    return false;
  }
  if (!any_in) {
    faces_.clear();
    return true;
  }

  // Sutherland–Hodgman on each face loop, in place. Points on the plane (kept vertices that
  // lie on it, and edge crossings) are snapped to the cap's vertex list.
  PolyFace cap{plane.id, plane.n, plane.h, {}};
  cap.vertices.reserve(8);
  std::vector<Vec3> loop;
  std::size_t offset = 0;
  std::size_t kept = 0;
  for (std::size_t fi = 0; fi < faces_.size(); ++fi) {
    PolyFace& f = faces_[fi];
    const std::size_t m = f.vertices.size();
    const double* d = dist.data() + offset;
    offset += m;
    const bool face_in = std::any_of(d, d + m, [](double e) { return e < 0.0; });
    const bool face_cut = std::any_of(d, d + m, [](double e) { return e >= 0.0; });
    // A face with no vertex strictly inside lies outside or in the cutting plane: the cap
    // replaces it. A face strictly inside is kept as it is.
    if (!face_in) continue;
    if (face_cut) {
      loop.clear();
      loop.reserve(m + 1);
      auto emit = [&](const Vec3& p) {
        if (loop.empty() || loop.back() != p) loop.push_back(p);
      };
      for (std::size_t k = 0; k < m; ++k) {
        const std::size_t l = (k + 1) % m;
        if (d[k] < 0.0) emit(f.vertices[k]);
        if (d[k] == 0.0) emit(snap(f.vertices[k], tol, cap.vertices));
        if ((d[k] < 0.0 && d[l] > 0.0) || (d[k] > 0.0 && d[l] < 0.0)) {
          const Vec3 c = d[k] < 0.0 ? crossing(f.vertices[k], d[k], f.vertices[l], d[l])
                                    : crossing(f.vertices[l], d[l], f.vertices[k], d[k]);
          emit(snap(c, tol, cap.vertices));
        }
      }
      if (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
      if (loop.size() < 3) continue;
      f.vertices.swap(loop);
    }
    if (kept != fi) faces_[kept] = std::move(f);
    ++kept;
  }
  faces_.erase(faces_.begin() + static_cast<std::ptrdiff_t>(kept), faces_.end());

  if (cap.vertices.size() >= 3) {
    sort_counter_clockwise(plane.n, cap.vertices);
    faces_.push_back(std::move(cap));
  }
  return true;
}

double ConvexPolyhedron::volume() const {
  // Divergence theorem with a fan of tetrahedra from the origin over each face loop. It uses
  // only the loops (not the stored n, h), and on a closed surface the result does not depend
  // on the origin.
  // Edges are taken from the fan's first vertex, so a small face far from the origin keeps its
  // relative accuracy (a·(b × c) = a·((b − a) × (c − a))).
  double six_v = 0.0;
  for (const PolyFace& f : faces_) {
    const Vec3& a = f.vertices[0];
    Vec3 twice_area_vector = Vec3::Zero();
    for (std::size_t k = 1; k + 1 < f.vertices.size(); ++k) {
      twice_area_vector += (f.vertices[k] - a).cross(f.vertices[k + 1] - a);
    }
    six_v += a.dot(twice_area_vector);
  }
  return six_v / 6.0;
}

double ConvexPolyhedron::max_vertex_distance() const {
  double r2 = 0.0;
  for (const PolyFace& f : faces_) {
    for (const Vec3& v : f.vertices) r2 = std::max(r2, v.squaredNorm());
  }
  return std::sqrt(r2);
}

}  // namespace ets
