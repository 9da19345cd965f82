#pragma once
// One Laguerre cell as a polyhedron: the radical planes of its neighbours and the container
// walls, seen from its own centre (ets-model.md §4–5).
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

/// C_i relative to x_i: the container's bounding box clipped by `planes`.
ConvexPolyhedron cell_polyhedron(const Vec3& xi, const std::vector<ClipPlane>& planes,
                                 const Container& container);

}  // namespace ets
