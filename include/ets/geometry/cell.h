#pragma once
// One Laguerre cell as a polyhedron: the radical planes of its neighbours and the container
// walls, seen from its own centre (ets-model.md §4–5).
#include <utility>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/geometry/polyhedron.h"

namespace ets {

/// The radical plane between i and j seen from x_i: n = (x_j − x_i)/d,
/// h = (d² + R0_i² − R0_j²)/(2d), id = j.
ClipPlane radical_plane(const Vec3& xi, double R0i, const Vec3& xj, double R0j, int j);

/// The planes of C_i: radical planes of `neighbors`, then the container walls (all of them).
std::vector<ClipPlane> cell_planes(int i, const std::vector<Vec3>& x,
                                   const std::vector<double>& R0,
                                   const std::vector<int>& neighbors, const Container& container);

/// The box a cell is clipped from, relative to xi: the container's bounding box, twice as
/// wide as the die in a cylinder (see cell.cpp).
std::pair<Vec3, Vec3> cell_bounds(const Vec3& xi, const Container& container);

/// C_i relative to x_i: cell_bounds clipped by `planes`.
ConvexPolyhedron cell_polyhedron(const Vec3& xi, const std::vector<ClipPlane>& planes,
                                 const Container& container);

/// One face of positive area of a cell: what Frenning's volume derivative needs.
struct CellFace {
  int id = 0;                    ///< the ClipPlane id (a particle, a wall, or kBoundingFaceId)
  Vec3 n = Vec3::Zero();         ///< outward unit normal
  double area = 0.0;             ///< A_f, m²
  Vec3 centroid = Vec3::Zero();  ///< c_f, absolute coordinates, m
  double perimeter = 0.0;        ///< m (half of it bounds the face's diameter)
};

/// Volume, circumradius (seen from x_i) and faces of positive area of one cell.
struct CellGeometry {
  double volume = 0.0;        ///< m³; 0 when empty
  double circumradius = 0.0;  ///< m; 0 when empty
  std::vector<CellFace> faces;
  /// The vertices of the cell relative to x_i, each once, m.
  std::vector<Vec3> vertices;
};

/// Twice the area of face f of `cell` (a fan from its first vertex), and the fan's
/// area-weighted sum of triangle centroids (relative coordinates, times twice the area).
double twice_face_area(const ConvexPolyhedron& cell, const PolyFace& f, Vec3& moment);

/// The geometry of `cell` (coordinates relative to xi, as cell_polyhedron makes them).
CellGeometry cell_geometry(const ConvexPolyhedron& cell, const Vec3& xi);

}  // namespace ets
