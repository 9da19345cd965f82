#include "ets/mechanics/contact_planes.h"

#include <algorithm>
#include <cmath>

#include "ets/geometry/cell.h"

namespace ets {
namespace {

double grid_cell(const std::vector<double>& cutoff) {
  const double c = cutoff.empty() ? 0.0 : *std::max_element(cutoff.begin(), cutoff.end());
  return c > 0.0 ? c : 1.0;
}

}  // namespace

double interaction_cutoff(double R, double R0, double R0_max) {
  return R + std::sqrt(std::max(0.0, R * R - R0 * R0 + R0_max * R0_max));
}

std::vector<double> interaction_cutoffs(const std::vector<double>& R0, const std::vector<double>& R) {
  const double R0_max = R0.empty() ? 0.0 : *std::max_element(R0.begin(), R0.end());
  std::vector<double> c(R.size());
  for (std::size_t i = 0; i < R.size(); ++i) c[i] = interaction_cutoff(R[i], R0[i], R0_max);
  return c;
}

ContactPlanes::ContactPlanes(const Container& container, const std::vector<double>& R0,
                             const std::vector<double>& R, const std::vector<Vec3>& x,
                             const NeighborList* list)
    : container_(container), R0_(R0), R_(R), x_(x), cutoff_(interaction_cutoffs(R0, R)),
      list_(list) {
  if (!list_) grid_.emplace(x, grid_cell(cutoff_));
}

namespace {

// Adds the radical plane of j to `out` when it lies closer than h_max; false when x_j = x_i.
bool add_plane(int i, int j, const std::vector<Vec3>& x, const std::vector<double>& R0,
               double h_max, std::vector<ClipPlane>& out) {
  if (x[j] == x[i]) return false;
  const ClipPlane p = radical_plane(x[i], R0[i], x[j], R0[j], j);
  if (p.h < h_max) out.push_back(p);
  return true;
}

}  // namespace

bool planes_within(int i, const std::vector<Vec3>& x, const std::vector<double>& R0,
                   const NeighborGrid& grid, double cutoff, double h_max,
                   const Container& container, std::vector<ClipPlane>& out) {
  out.clear();
  bool separate = true;
  grid.for_each_within(x[i], cutoff, [&](int j) {
    if (j != i) separate = add_plane(i, j, x, R0, h_max, out) && separate;
  });
  std::sort(out.begin(), out.end(), [](const ClipPlane& a, const ClipPlane& b) { return a.id < b.id; });
  container.wall_planes(x[i], h_max, out);
  return separate;
}

bool ContactPlanes::planes(int i, std::vector<ClipPlane>& out) const {
  if (!list_) return planes_within(i, x_, R0_, *grid_, cutoff_[i], R_[i], container_, out);
  // The grid's test, |x_j − x_i|² < cutoff_i², applied to the list's candidates: the same set
  // of particles as the grid, so the same planes (and cheaper than a radical plane).
  out.clear();
  const double r2 = cutoff_[i] * cutoff_[i];
  bool separate = true;
  for (const int* j = list_->begin(i); j != list_->end(i); ++j)
    if ((x_[*j] - x_[i]).squaredNorm() < r2) separate = add_plane(i, *j, x_, R0_, R_[i], out) && separate;
  container_.wall_planes(x_[i], R_[i], out);
  return separate;
}

}  // namespace ets
