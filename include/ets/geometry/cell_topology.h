#pragma once
// A cell's combinatorics kept from one clip to the next: which planes meet at each vertex and
// the face loops. When the particles have moved a little, the cell at the new positions is
// rebuilt from them (each vertex the meeting point of its three planes) and accepted only when
// the result is provably the clipped cell (docs/numerics.md, "Cell topology").
#include <array>
#include <vector>

#include "ets/geometry/polyhedron.h"

namespace ets {

/// The faces (their plane ids and loops) and, per vertex, the three faces that meet there.
/// Empty when the polyhedron it was taken from had a vertex where more than three faces meet,
/// or a face of the bounding box that no plane names.
struct CellTopology {
  struct Face {
    int id = 0;     ///< the ClipPlane id
    int first = 0;  ///< where its loop starts in `loops`
    int size = 0;
  };
  std::vector<Face> faces;
  std::vector<int> loops;                      ///< vertex indices, face after face
  std::vector<std::array<int, 3>> vertex_faces;  ///< indices into `faces`, per vertex

  bool empty() const { return faces.empty(); }
};

/// The topology of `cell` (empty when it is not simple, see above).
CellTopology cell_topology(const ConvexPolyhedron& cell);

/// The polyhedron {y : y·n_p <= h_p for every p in `planes`} ∩ `bounds` (relative coordinates,
/// `scale` its tolerance length as in ConvexPolyhedron::box) when it has `topology`: each
/// vertex is the meeting point of its three faces' planes, found by id in `planes`. Returns
/// false (and leaves `out` alone) unless every face's plane is there, each vertex lies inside
/// every other plane that can reach it and the box by more than the polyhedron's on-plane
/// tolerance, and every face keeps its orientation. Such vertices are vertices of the clipped
/// polyhedron, each with its three edges, so the two are the same (docs/numerics.md).
bool rebuild_cell(const CellTopology& topology, const std::vector<ClipPlane>& planes,
                  const Vec3& lo, const Vec3& hi, ConvexPolyhedron& out);

}  // namespace ets
