#include "ets/geometry/cell.h"

#include <algorithm>
#include <cassert>
#include <limits>

namespace ets {

ClipPlane radical_plane(const Vec3& xi, double R0i, const Vec3& xj, double R0j, int j) {
  const Vec3 r = xj - xi;
  const double d = r.norm();
  assert(d > 0.0 && "radical plane of coincident centres");
  return ClipPlane{r / d, (d * d + R0i * R0i - R0j * R0j) / (2.0 * d), j};
}

std::vector<ClipPlane> cell_planes(int i, const std::vector<Vec3>& x, const std::vector<double>& R0,
                                   const std::vector<int>& neighbors, const Container& container) {
  std::vector<ClipPlane> planes;
  planes.reserve(neighbors.size() + kWallCount);
  for (int j : neighbors) planes.push_back(radical_plane(x[i], R0[i], x[j], R0[j], j));
  container.wall_planes(x[i], std::numeric_limits<double>::infinity(), planes);
  return planes;
}

std::pair<Vec3, Vec3> cell_bounds(const Vec3& xi, const Container& container) {
  // The container's bounding box: its faces coincide with the punches (and, in a box, with
  // every wall), so those walls cut nothing and only name their faces. In the die it is twice
  // as wide as the die: a wall cell bounded by its own tangent plane (§5) reaches past x = ±Rd
  // or y = ±Rd near the axes, and a box of the die's width would clip it there, a clip that
  // the particle's shape (ball ∩ planes) does not see. Only cells the planes leave open (all
  // neighbours on the inner side) still end at the wide box.
  Vec3 lo = container.lo, hi = container.hi;
  if (container.shape == ContainerShape::Cylinder) {
    lo.head<2>() *= 2.0;
    hi.head<2>() *= 2.0;
  }
  return {lo - xi, hi - xi};
}

ConvexPolyhedron cell_polyhedron(const Vec3& xi, const std::vector<ClipPlane>& planes,
                                 const Container& container) {
  const auto [lo, hi] = cell_bounds(xi, container);
  ConvexPolyhedron cell = ConvexPolyhedron::box(lo, hi);
  // The intersection does not depend on the order, so clip by the nearest planes first: they
  // cut the most, and once a plane lies beyond every vertex so do all the remaining ones.
  std::vector<const ClipPlane*> by_distance;
  by_distance.reserve(planes.size());
  for (const ClipPlane& p : planes) by_distance.push_back(&p);
  std::sort(by_distance.begin(), by_distance.end(),
            [](const ClipPlane* a, const ClipPlane* b) { return a->h < b->h; });
  double reach = cell.max_vertex_distance();
  for (const ClipPlane* p : by_distance) {
    if (p->h > reach * (1.0 + ConvexPolyhedron::kReachMargin)) break;
    if (cell.clip(*p)) reach = cell.max_vertex_distance();
    if (cell.empty()) break;
  }
  return cell;
}

double twice_face_area(const ConvexPolyhedron& cell, const PolyFace& f, Vec3& moment) {
  const Vec3& a = cell.vertex(f, 0);
  double twice_area = 0.0;
  moment = Vec3::Zero();
  for (int k = 1; k + 1 < f.size; ++k) {
    const Vec3& b = cell.vertex(f, k);
    const Vec3& c = cell.vertex(f, k + 1);
    const double t = (b - a).cross(c - a).norm();
    twice_area += t;
    moment += t * (a + b + c) / 3.0;
  }
  return twice_area;
}

CellGeometry cell_geometry(const ConvexPolyhedron& cell, const Vec3& xi) {
  CellGeometry g;
  g.volume = cell.volume();
  g.circumradius = cell.max_vertex_distance();
  g.vertices = cell.vertices();
  for (const PolyFace& f : cell.faces()) {
    Vec3 moment;
    const double twice_area = twice_face_area(cell, f, moment);
    if (!(twice_area > 0.0)) continue;
    double perimeter = 0.0;
    for (int k = 0; k < f.size; ++k)
      perimeter += (cell.vertex(f, (k + 1) % f.size) - cell.vertex(f, k)).norm();
    g.faces.push_back({f.id, f.n, 0.5 * twice_area, xi + moment / twice_area, perimeter});
  }
  return g;
}

}  // namespace ets
