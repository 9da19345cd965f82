#pragma once
// A Verlet list: for each particle, the others within its interaction cutoff plus a skin,
// kept while no displacement (or growth of a cutoff) since it was built can have brought a
// pair that it lacks within the cutoff. The contact planes then need no neighbour grid per
// evaluation (issue 4's reuse skip; solver.neighbor_skin in docs/case-format.md).
#include <vector>

#include "ets/geometry/plane.h"

namespace ets {

class NeighborList {
 public:
  /// `skin` (m) > 0: the margin added to every cutoff.
  explicit NeighborList(double skin);

  /// Makes the list valid for positions x and cutoffs (m, one per particle): rebuilds it (one
  /// neighbour grid) unless, since the last build, the two largest displacements plus the
  /// largest growth of a cutoff stay within the skin. Returns true when it rebuilt.
  bool update(const std::vector<Vec3>& x, const std::vector<double>& cutoff);

  /// The particles j != i with |x_j − x_i| < cutoff_i + skin at the last build, ascending. A
  /// superset of those within cutoff_i now (after update()).
  const int* begin(int i) const { return list_.data() + start_[i]; }
  const int* end(int i) const { return list_.data() + start_[i + 1]; }

  int builds() const { return builds_; }
  double skin() const { return skin_; }

 private:
  bool still_valid(const std::vector<Vec3>& x, const std::vector<double>& cutoff) const;
  void build(const std::vector<Vec3>& x, const std::vector<double>& cutoff);

  double skin_;
  std::vector<Vec3> x_built_;
  std::vector<double> cutoff_built_;
  std::vector<int> start_{0};  // particle i's neighbours: list_[start_[i] .. start_[i+1])
  std::vector<int> list_;
  int builds_ = 0;
};

}  // namespace ets
