#pragma once
// A uniform cell list over a set of points, for "which points lie within r of p" queries.
#include <vector>

#include "ets/geometry/plane.h"

namespace ets {

class NeighborGrid {
 public:
  /// Bins `points` into cubic cells of edge >= `cell_size` (m) over their bounding box.
  NeighborGrid(const std::vector<Vec3>& points, double cell_size);

  /// Calls f(j) for every point j with |x_j − p| < r (r <= cell_size visits 27 cells at most;
  /// larger r visits more). Order is deterministic.
  template <class F>
  void for_each_within(const Vec3& p, double r, F&& f) const {
    const double r2 = r * r;
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = clamp_index(a, (p[a] - r - origin_[a]) / cell_);
      hi[a] = clamp_index(a, (p[a] + r - origin_[a]) / cell_);
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) {
          const int c = (k * dims_[1] + j) * dims_[0] + i;
          for (int s = start_[c]; s < start_[c + 1]; ++s) {
            const int q = order_[s];
            if ((points_[q] - p).squaredNorm() < r2) f(q);
          }
        }
  }

 private:
  int clamp_index(int axis, double t) const;

  const std::vector<Vec3>& points_;
  Vec3 origin_;
  double cell_ = 1.0;
  int dims_[3] = {1, 1, 1};
  std::vector<int> start_;  // cell c holds order_[start_[c] .. start_[c+1])
  std::vector<int> order_;
};

}  // namespace ets
