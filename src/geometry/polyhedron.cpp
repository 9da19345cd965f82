#include "ets/geometry/polyhedron.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>

#include <Eigen/Geometry>

namespace ets {

namespace {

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

// A monotone stand-in for atan2(y, x) in [0, 4) (the "diamond angle"); 0 at the origin.
double pseudo_angle(double x, double y) {
  const double l1 = std::abs(x) + std::abs(y);
  if (l1 == 0.0) return 0.0;
  if (y >= 0.0) return x >= 0.0 ? y / l1 : 1.0 - x / l1;
  return x < 0.0 ? 2.0 - y / l1 : 3.0 + x / l1;
}

// Orders the points `loop` (indices into `points`) of a convex planar polygon
// counter-clockwise around n (seen from the side n points to), by angle about their centroid,
// which lies inside the polygon. `by_angle` is work space.
void sort_counter_clockwise(const Vec3& n, const std::vector<Vec3>& points, std::vector<int>& loop,
                            std::vector<std::pair<double, int>>& by_angle) {
  Vec3 centre = Vec3::Zero();
  for (int k : loop) centre += points[k];
  centre /= static_cast<double>(loop.size());
  const Vec3 u = n.unitOrthogonal();
  const Vec3 w = n.cross(u);
  by_angle.clear();
  for (int k : loop) {
    const Vec3 r = points[k] - centre;
    by_angle.emplace_back(pseudo_angle(r.dot(u), r.dot(w)), k);
  }
  std::sort(by_angle.begin(), by_angle.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t k = 0; k < loop.size(); ++k) loop[k] = by_angle[k].second;
}

}  // namespace

double ConvexPolyhedron::box_scale(const Vec3& lo, const Vec3& hi) {
  return std::max({lo.norm(), hi.norm(), (hi - lo).norm()});
}

ConvexPolyhedron ConvexPolyhedron::box(const Vec3& lo, const Vec3& hi) {
  ConvexPolyhedron p;
  p.scale_ = box_scale(lo, hi);
  if (!(hi.array() > lo.array()).all()) return p;
  // Room for a typical Laguerre cell (~30 vertices, ~15 faces), so a run of clips seldom
  // allocates.
  constexpr std::size_t kVertices = 64, kFaces = 32, kLoopEntries = 3 * kVertices;
  for (auto* v : {&p.vertices_, &p.next_vertices_}) v->reserve(kVertices);
  for (auto* l : {&p.loops_, &p.next_loops_}) l->reserve(kLoopEntries);
  p.faces_.reserve(kFaces);
  p.dist_.reserve(kVertices);
  p.remap_.reserve(kVertices);
  p.cap_.reserve(kFaces);
  p.by_angle_.reserve(kFaces);

  // Vertex 4·iz + 2·iy + ix picks lo (0) or hi (1) per axis.
  for (int k = 0; k < 8; ++k) {
    p.vertices_.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(),
                             k & 4 ? hi.z() : lo.z());
    p.max_r2_ = std::max(p.max_r2_, p.vertices_.back().squaredNorm());
  }
  auto face = [&](const Vec3& n, double h, std::initializer_list<int> loop) {
    p.faces_.push_back(PolyFace{kBoundingFaceId, n, h, static_cast<int>(p.loops_.size()), 4});
    p.loops_.insert(p.loops_.end(), loop);
  };
  // Each loop runs counter-clockwise seen from outside: (b − a) × (c − b) points along n.
  face(-Vec3::UnitX(), -lo.x(), {0, 4, 6, 2});
  face(Vec3::UnitX(), hi.x(), {1, 3, 7, 5});
  face(-Vec3::UnitY(), -lo.y(), {0, 1, 5, 4});
  face(Vec3::UnitY(), hi.y(), {2, 6, 7, 3});
  face(-Vec3::UnitZ(), -lo.z(), {0, 2, 3, 1});
  face(Vec3::UnitZ(), hi.z(), {4, 5, 7, 6});
  return p;
}

bool ConvexPolyhedron::clip(const ClipPlane& plane) {
  if (faces_.empty()) return false;
  // Rounding in y·n − h is a few ulps of the coordinates (≈ 1e-16·scale), so the on-plane
  // tolerance is far above noise, and far below any geometric feature a cell can have.
  const double tol = kOnPlaneTolerance * scale_;

  // Signed distances of the vertices, each computed once, so every face that shares a vertex
  // sees it on the same side; 0 for a vertex on the plane.
  const std::size_t nv = vertices_.size();
  dist_.resize(nv);
  bool any_in = false;
  bool any_out = false;
  for (std::size_t v = 0; v < nv; ++v) {
    const double d = vertices_[v].dot(plane.n) - plane.h;
    const Side s = classify(d, tol);
    any_in |= s == Side::In;
    any_out |= s == Side::Out;
    dist_[v] = s == Side::On ? 0.0 : d;
  }
  auto loop_dist = [&](const PolyFace& f, int k) { return dist_[loops_[f.first + k]]; };
  if (!any_out) {
    // A bounding-box face in the plane (same orientation) takes the plane's name.
    for (PolyFace& f : faces_) {
      if (f.id != kBoundingFaceId || f.n.dot(plane.n) <= 0.0) continue;
      bool in_plane = true;
      for (int k = 0; k < f.size; ++k) in_plane = in_plane && loop_dist(f, k) == 0.0;
      if (in_plane) {
        f.id = plane.id;
        f.n = plane.n;
        f.h = plane.h;
        break;
      }
    }
    return false;
  }
  if (!any_in) {
    vertices_.clear();
    loops_.clear();
    faces_.clear();
    max_r2_ = 0.0;
    return true;
  }

  // The new vertex list holds only what a new loop uses, in the order of first use.
  next_vertices_.clear();
  next_loops_.clear();
  remap_.assign(nv, -1);
  cap_.clear();
  double max_r2 = 0.0;
  auto add = [&](const Vec3& p) {
    next_vertices_.push_back(p);
    max_r2 = std::max(max_r2, p.squaredNorm());
    return static_cast<int>(next_vertices_.size()) - 1;
  };
  // A point on the plane (a kept vertex on it, or an edge crossing) is merged with a cap point
  // within `tol`, so the side faces and the cap share their vertices.
  auto on_plane = [&](const Vec3& p) {
    for (int c : cap_) {
      if ((next_vertices_[c] - p).squaredNorm() <= tol * tol) return c;
    }
    cap_.push_back(add(p));
    return cap_.back();
  };
  auto kept = [&](int v) {
    if (remap_[v] < 0) remap_[v] = dist_[v] < 0.0 ? add(vertices_[v]) : on_plane(vertices_[v]);
    return remap_[v];
  };

  // Sutherland–Hodgman on each face loop.
  std::size_t faces_kept = 0;
  for (std::size_t fi = 0; fi < faces_.size(); ++fi) {
    PolyFace f = faces_[fi];
    bool face_in = false;
    bool face_cut = false;
    for (int k = 0; k < f.size; ++k) {
      face_in |= loop_dist(f, k) < 0.0;
      face_cut |= loop_dist(f, k) >= 0.0;
    }
    // A face with no vertex strictly inside lies outside or in the cutting plane: the cap
    // replaces it. A face strictly inside is kept as it is.
    if (!face_in) continue;
    const int first = static_cast<int>(next_loops_.size());
    auto emit = [&](int v) {
      if (static_cast<int>(next_loops_.size()) == first || next_loops_.back() != v)
        next_loops_.push_back(v);
    };
    for (int k = 0; k < f.size; ++k) {
      const int a = loops_[f.first + k];
      const double da = dist_[a];
      if (da <= 0.0) emit(kept(a));
      if (!face_cut) continue;
      const int b = loops_[f.first + (k + 1) % f.size];
      const double db = dist_[b];
      // The crossing is always evaluated from the inside end, so both faces that share the
      // edge get the same bits.
      if (da < 0.0 && db > 0.0) emit(on_plane(crossing(vertices_[a], da, vertices_[b], db)));
      if (da > 0.0 && db < 0.0) emit(on_plane(crossing(vertices_[b], db, vertices_[a], da)));
    }
    int size = static_cast<int>(next_loops_.size()) - first;
    if (size > 1 && next_loops_[first] == next_loops_.back()) {
      next_loops_.pop_back();
      --size;
    }
    if (size < 3) {
      next_loops_.resize(first);
      continue;
    }
    f.first = first;
    f.size = size;
    faces_[faces_kept++] = f;
  }
  faces_.resize(faces_kept);

  if (cap_.size() >= 3) {
    sort_counter_clockwise(plane.n, next_vertices_, cap_, by_angle_);
    faces_.push_back(PolyFace{plane.id, plane.n, plane.h, static_cast<int>(next_loops_.size()),
                              static_cast<int>(cap_.size())});
    next_loops_.insert(next_loops_.end(), cap_.begin(), cap_.end());
  }
  vertices_.swap(next_vertices_);
  loops_.swap(next_loops_);
  max_r2_ = max_r2;
  return true;
}

ConvexPolyhedron ConvexPolyhedron::from_parts(std::vector<Vec3> vertices, std::vector<int> loops,
                                              std::vector<PolyFace> faces, double scale) {
  ConvexPolyhedron p;
  p.scale_ = scale;
  for (const Vec3& v : vertices) p.max_r2_ = std::max(p.max_r2_, v.squaredNorm());
  p.vertices_ = std::move(vertices);
  p.loops_ = std::move(loops);
  p.faces_ = std::move(faces);
  return p;
}

std::vector<Vec3> ConvexPolyhedron::loop(const PolyFace& f) const {
  std::vector<Vec3> points;
  points.reserve(f.size);
  for (int k = 0; k < f.size; ++k) points.push_back(vertex(f, k));
  return points;
}

double ConvexPolyhedron::volume() const {
  // Divergence theorem with a fan of tetrahedra from the origin over each face loop. It uses
  // only the loops (not the stored n, h), and on a closed surface the result does not depend
  // on the origin.
  // Edges are taken from the fan's first vertex, so a small face far from the origin keeps its
  // relative accuracy (a·(b × c) = a·((b − a) × (c − a))).
  double six_v = 0.0;
  for (const PolyFace& f : faces_) {
    const Vec3& a = vertex(f, 0);
    Vec3 twice_area_vector = Vec3::Zero();
    for (int k = 1; k + 1 < f.size; ++k) {
      twice_area_vector += (vertex(f, k) - a).cross(vertex(f, k + 1) - a);
    }
    six_v += a.dot(twice_area_vector);
  }
  return six_v / 6.0;
}

double ConvexPolyhedron::max_vertex_distance() const { return std::sqrt(max_r2_); }

}  // namespace ets
