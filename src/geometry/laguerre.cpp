// The CGAL adapter: the regular triangulation gives each cell's candidate neighbours (its
// Delaunay neighbours), and the cell itself is then clipped exactly in ConvexPolyhedron.
#include "ets/geometry/laguerre.h"

#include <Eigen/Geometry>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cassert>
#include <iterator>
#include <utility>

#include "ets/geometry/cell.h"
#include "ets/parallel.h"

namespace ets {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase =
    CGAL::Triangulation_vertex_base_with_info_3<int, Kernel,
                                                CGAL::Regular_triangulation_vertex_base_3<Kernel>>;
using CellBase =
    CGAL::Regular_triangulation_cell_base_3<Kernel, CGAL::Triangulation_cell_base_3<Kernel>,
                                            CGAL::Discard_hidden_points>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using Regular = CGAL::Regular_triangulation_3<Kernel, Tds>;
using WeightedPoint = Kernel::Weighted_point_3;

// candidates[i]: the particles whose radical plane may bound C_i, i.e. the vertices joined to i
// in the regular triangulation. A point that is no vertex (hidden) keeps no candidates and
// `present[i]` false. The triangulation of fewer than four affinely independent points has
// dimension < 3; its edges are still those of the lower-dimensional power diagram (all radical
// planes are then perpendicular to the points' line or plane), so the same rule holds.
void candidate_neighbours(const std::vector<Vec3>& x, const std::vector<double>& R0,
                          std::vector<std::vector<int>>& candidates, std::vector<char>& present) {
  std::vector<std::pair<WeightedPoint, int>> points;
  points.reserve(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    points.emplace_back(WeightedPoint(Kernel::Point_3(x[i].x(), x[i].y(), x[i].z()), R0[i] * R0[i]),
                        static_cast<int>(i));
  }
  const Regular rt(points.begin(), points.end());

  std::vector<Regular::Vertex_handle> adjacent;
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v) {
    present[v->info()] = 1;
    adjacent.clear();
    rt.finite_adjacent_vertices(v, std::back_inserter(adjacent));
    std::vector<int>& c = candidates[v->info()];
    c.reserve(adjacent.size());
    for (const Regular::Vertex_handle& a : adjacent) c.push_back(a->info());
  }
}

}  // namespace

LaguerreCells laguerre_cells(const std::vector<Vec3>& x, const std::vector<double>& R0,
                             const Container& container) {
  assert(x.size() == R0.size());
  const std::size_t n = x.size();
  LaguerreCells cells;
  cells.volume.assign(n, 0.0);
  cells.neighbors.assign(n, {});
  cells.circumradius.assign(n, 0.0);
  cells.faces.assign(n, {});
  cells.vertices.assign(n, {});

  std::vector<std::vector<int>> candidates(n);
  std::vector<char> present(n, 0);
  candidate_neighbours(x, R0, candidates, present);

  // Each cell is clipped on its own and written to its own slots: parallel, and the same bits
  // for every thread count (the triangulation above is built by one thread).
  const int count = static_cast<int>(n);
#pragma omp parallel for schedule(dynamic, 16) if (count >= kMinParallelParticles)
  for (int i = 0; i < count; ++i) {
    if (!present[i]) continue;
    const ConvexPolyhedron cell =
        cell_polyhedron(x[i], cell_planes(i, x, R0, candidates[i], container), container);
    CellGeometry g = cell_geometry(cell, x[i]);
    cells.volume[i] = g.volume;
    cells.circumradius[i] = g.circumradius;
    std::vector<int>& nb = cells.neighbors[i];
    for (const CellFace& f : g.faces) {
      if (f.id >= 0) nb.push_back(f.id);
    }
    std::sort(nb.begin(), nb.end());
    cells.faces[i] = std::move(g.faces);
    cells.vertices[i] = std::move(g.vertices);
  }
  return cells;
}

}  // namespace ets
