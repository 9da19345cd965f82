#include "ets/mechanics/neighbor_list.h"

#include <algorithm>
#include <cassert>

#include "ets/geometry/neighbor_grid.h"
#include "ets/parallel.h"

namespace ets {

NeighborList::NeighborList(double skin) : skin_(skin) { assert(skin > 0.0); }

bool NeighborList::update(const std::vector<Vec3>& x, const std::vector<double>& cutoff) {
  assert(x.size() == cutoff.size());
  if (still_valid(x, cutoff)) return false;
  build(x, cutoff);
  return true;
}

// A pair (i, j) needed now has |x_j − x_i| < cutoff_i; at the build its distance was at most
// that plus |Δx_i| + |Δx_j| <= d1 + d2 (the two largest displacements), so it is listed while
// cutoff_i + d1 + d2 <= cutoff_i(built) + skin.
bool NeighborList::still_valid(const std::vector<Vec3>& x, const std::vector<double>& cutoff) const {
  if (x.size() != x_built_.size()) return false;
  double d1 = 0.0, d2 = 0.0, growth = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = (x[i] - x_built_[i]).norm();
    if (d > d1) {
      d2 = d1;
      d1 = d;
    } else if (d > d2) {
      d2 = d;
    }
    growth = std::max(growth, cutoff[i] - cutoff_built_[i]);
  }
  return d1 + d2 + growth <= skin_;
}

void NeighborList::build(const std::vector<Vec3>& x, const std::vector<double>& cutoff) {
  const double widest = cutoff.empty() ? 0.0 : *std::max_element(cutoff.begin(), cutoff.end());
  const NeighborGrid grid(x, widest + skin_);
  const int n = static_cast<int>(x.size());
  start_.assign(n + 1, 0);
  // Each thread lists one contiguous block of particles into its own buffer (a particle's list
  // does not depend on the thread), then copies it to its place: the same list for any thread
  // count.
  std::vector<ThreadBuffer<std::vector<int>>> block;
#pragma omp parallel if (n >= kMinParallelParticles)
  {
    const Block own = thread_block(n);
#pragma omp single
    block.resize(team_size());
    std::vector<int>& mine = block[thread_index()].value;
    for (int i = own.begin; i < own.end; ++i) {
      const std::size_t first = mine.size();
      grid.for_each_within(x[i], cutoff[i] + skin_, [&](int j) {
        if (j != i) mine.push_back(j);
      });
      std::sort(mine.begin() + static_cast<std::ptrdiff_t>(first), mine.end());
      start_[i + 1] = static_cast<int>(mine.size() - first);
    }
#pragma omp barrier
#pragma omp single
    {
      for (int i = 0; i < n; ++i) start_[i + 1] += start_[i];
      list_.resize(start_[n]);
    }
    std::copy(mine.begin(), mine.end(), list_.begin() + start_[own.begin]);
  }
  x_built_ = x;
  cutoff_built_ = cutoff;
  ++builds_;
}

}  // namespace ets
