#include "ets/geometry/cell_topology.h"

#include <cmath>

namespace ets {

namespace {

// Three planes whose normals span less than this triple product meet at a point that moves
// by up to 1/det times their own motion; such a vertex is left to the clip, whose rounding
// there is no better, so that the two never disagree by more than ~1e-13 of the scale.
constexpr double kMinDeterminant = 1e-3;

}  // namespace

CellTopology cell_topology(const ConvexPolyhedron& cell) {
  CellTopology t;
  const std::size_t nv = cell.vertices().size();
  std::vector<int> count(nv, 0);
  t.vertex_faces.resize(nv);
  t.faces.reserve(cell.faces().size());
  for (const PolyFace& f : cell.faces()) {
    if (f.id == kBoundingFaceId) return {};
    const int fi = static_cast<int>(t.faces.size());
    t.faces.push_back({f.id, f.first, f.size});
    for (int k = 0; k < f.size; ++k) {
      const int v = cell.loops()[f.first + k];
      if (count[v] == 3) return {};
      t.vertex_faces[v][count[v]++] = fi;
    }
  }
  for (int c : count)
    if (c != 3) return {};
  t.loops = cell.loops();
  return t;
}

bool rebuild_cell(const CellTopology& t, const std::vector<ClipPlane>& planes, const Vec3& lo,
                  const Vec3& hi, ConvexPolyhedron& out) {
  if (t.empty()) return false;
  const double scale = ConvexPolyhedron::box_scale(lo, hi);
  const double tol = ConvexPolyhedron::kOnPlaneTolerance * scale;

  // Each face's plane, found by id; face_of marks the planes that bound a face.
  const int nf = static_cast<int>(t.faces.size());
  std::vector<const ClipPlane*> plane_of(nf, nullptr);
  std::vector<int> face_of(planes.size(), -1);
  for (int f = 0; f < nf; ++f) {
    for (std::size_t p = 0; p < planes.size(); ++p) {
      if (planes[p].id != t.faces[f].id) continue;
      plane_of[f] = &planes[p];
      face_of[p] = f;
      break;
    }
    if (!plane_of[f]) return false;
  }

  // Each vertex where its three planes meet (Cramer's rule), inside the box.
  std::vector<Vec3> vertices(t.vertex_faces.size());
  double max_r2 = 0.0;
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    const ClipPlane& a = *plane_of[t.vertex_faces[v][0]];
    const ClipPlane& b = *plane_of[t.vertex_faces[v][1]];
    const ClipPlane& c = *plane_of[t.vertex_faces[v][2]];
    const Vec3 bc = b.n.cross(c.n);
    const double det = a.n.dot(bc);
    if (!(std::abs(det) >= kMinDeterminant)) return false;
    const Vec3 y = (a.h * bc + b.h * c.n.cross(a.n) + c.h * a.n.cross(b.n)) / det;
    if (!((y.array() >= lo.array() - tol).all() && (y.array() <= hi.array() + tol).all()))
      return false;
    vertices[v] = y;
    max_r2 = std::max(max_r2, y.squaredNorm());
  }

  // Every other plane that can reach a vertex leaves it strictly inside: then each vertex is a
  // vertex of the clipped polyhedron where exactly its three faces meet, and each of its
  // three edges ends at the neighbour the loops give it (a vertex on the segment between
  // them would be a vertex lying on an edge), so no vertex and no edge is missing.
  const double reach = std::sqrt(max_r2);
  for (std::size_t p = 0; p < planes.size(); ++p) {
    const ClipPlane& plane = planes[p];
    if (plane.h > reach * (1.0 + ConvexPolyhedron::kReachMargin)) continue;
    const int f = face_of[p];
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      const std::array<int, 3>& on = t.vertex_faces[v];
      if (f >= 0 && (on[0] == f || on[1] == f || on[2] == f)) continue;
      if (!(vertices[v].dot(plane.n) - plane.h < -tol)) return false;
    }
  }

  // Each loop still turns counter-clockwise about its outward normal.
  std::vector<PolyFace> faces(nf);
  for (int f = 0; f < nf; ++f) {
    const CellTopology::Face& tf = t.faces[f];
    const Vec3& a = vertices[t.loops[tf.first]];
    Vec3 twice_area = Vec3::Zero();
    for (int k = 1; k + 1 < tf.size; ++k) {
      twice_area += (vertices[t.loops[tf.first + k]] - a)
                        .cross(vertices[t.loops[tf.first + k + 1]] - a);
    }
    if (!(twice_area.dot(plane_of[f]->n) > 0.0)) return false;
    faces[f] = PolyFace{tf.id, plane_of[f]->n, plane_of[f]->h, tf.first, tf.size};
  }
  out = ConvexPolyhedron::from_parts(std::move(vertices), t.loops, std::move(faces), scale);
  return true;
}

}  // namespace ets
