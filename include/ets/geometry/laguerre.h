#pragma once
// Laguerre (radical, power) cells of weighted points, clipped by the container
// (ets-model.md §4 [choice]). The only file that sees CGAL is src/geometry/laguerre.cpp.
#include <vector>

#include "ets/geometry/cell.h"
#include "ets/geometry/container.h"

namespace ets {

struct LaguerreCells {
  /// vol(C_i), m³. 0 for a point whose cell is empty (hidden by its neighbours' weights).
  std::vector<double> volume;
  /// Largest distance from x_i to a vertex of C_i (its circumradius seen from x_i), m; 0 when
  /// the cell is empty.
  std::vector<double> circumradius;
  /// Indices j of the particles sharing a face (of positive area) with C_i, ascending.
  std::vector<std::vector<int>> neighbors;
  /// The faces of positive area of C_i (particles, walls, and in the die the bounding box's
  /// side faces), in the polyhedron's order.
  std::vector<std::vector<CellFace>> faces;
  /// The vertices of C_i relative to x_i (CellGeometry::vertices).
  std::vector<std::vector<Vec3>> vertices;
};

/// The cell of x_i has weight R0_i² (for equal radii: the Voronoi cell). Each cell is clipped
/// by the walls of `container` as seen from its own centre (Container::wall_planes), so in the
/// die every particle uses its own tangent plane and Σ V_i slightly exceeds the die volume.
LaguerreCells laguerre_cells(const std::vector<Vec3>& x, const std::vector<double>& R0,
                             const Container& container);

}  // namespace ets
