#include "ets/geometry/neighbor_grid.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ets {

NeighborGrid::NeighborGrid(const std::vector<Vec3>& points, double cell_size) : points_(points) {
  assert(cell_size > 0.0);
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  if (!points.empty()) {
    lo = hi = points.front();
    for (const Vec3& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  origin_ = lo;
  // Cap the cell count near the point count so memory stays linear for sparse or scattered
  // points (a line-search trial may throw one point far away).
  const double limit = 8.0 * static_cast<double>(points.size()) + 64.0;
  const Vec3 extent = hi - lo;
  cell_ = cell_size;
  auto cells_along = [&](int a) { return std::floor(extent[a] / cell_) + 1.0; };
  while (cells_along(0) * cells_along(1) * cells_along(2) > limit) cell_ *= 2.0;
  long total = 1;
  for (int a = 0; a < 3; ++a) {
    dims_[a] = static_cast<int>(cells_along(a));
    total *= dims_[a];
  }
  std::vector<int> cell_of(points.size());
  start_.assign(total + 1, 0);
  for (std::size_t q = 0; q < points.size(); ++q) {
    int idx[3];
    for (int a = 0; a < 3; ++a) idx[a] = clamp_index(a, (points[q][a] - origin_[a]) / cell_);
    cell_of[q] = (idx[2] * dims_[1] + idx[1]) * dims_[0] + idx[0];
    ++start_[cell_of[q] + 1];
  }
  for (long c = 0; c < total; ++c) start_[c + 1] += start_[c];
  order_.resize(points.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (std::size_t q = 0; q < points.size(); ++q) order_[fill[cell_of[q]]++] = static_cast<int>(q);
}

int NeighborGrid::clamp_index(int axis, double t) const {
  if (!(t > 0.0)) return 0;  // also maps NaN to a valid cell
  return std::min(dims_[axis] - 1, static_cast<int>(t));
}

}  // namespace ets
