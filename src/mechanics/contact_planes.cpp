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

bool ContactPlanes::planes(int i, std::vector<ClipPlane>& out) const {
  out.clear();
  const Vec3& xi = x_[i];
  bool coincident = false;
  // The grid's test, |x_j − x_i|² < cutoff_i², applied to the list's candidates too: the same
  // set of particles, so the same planes (and it is cheaper than a radical plane).
  const double r2 = cutoff_[i] * cutoff_[i];
  const auto add = [&](int j) {
    if (x_[j] == xi) {
      coincident = true;
      return;
    }
    const ClipPlane p = radical_plane(xi, R0_[i], x_[j], R0_[j], j);
    if (p.h < R_[i]) out.push_back(p);
  };
  if (list_) {
    for (const int* j = list_->begin(i); j != list_->end(i); ++j)
      if ((x_[*j] - xi).squaredNorm() < r2) add(*j);
  } else {
    grid_->for_each_within(xi, cutoff_[i], [&](int j) {
      if (j != i) add(j);
    });
    std::sort(out.begin(), out.end(),
              [](const ClipPlane& a, const ClipPlane& b) { return a.id < b.id; });
  }
  container_.wall_planes(xi, R_[i], out);
  return !coincident;
}

}  // namespace ets
