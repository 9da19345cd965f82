#pragma once
// The clipping planes of each particle's ball at positions x with frozen radii: radical planes
// of the neighbours closer than R_i, then the walls closer than R_i (ets-model.md §4). Shared
// by the potential and its Hessian so that both see the same contacts.
#include <optional>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/geometry/neighbor_grid.h"
#include "ets/mechanics/neighbor_list.h"

namespace ets {

class ContactPlanes {
 public:
  /// R0, R: initial and current radii (m), one per particle of x. `list`, when given, is valid
  /// for x and the cutoffs of R (NeighborList::update); otherwise a neighbour grid is built
  /// here. The references must outlive this object.
  ContactPlanes(const Container& container, const std::vector<double>& R0,
                const std::vector<double>& R, const std::vector<Vec3>& x,
                const NeighborList* list = nullptr);

  /// The planes with h < R_i of particle i (out is overwritten): the particles' in ascending
  /// index, then the walls' (the same planes in the same order from the list or the grid).
  /// Returns false when another centre coincides with x_i (no plane exists between them).
  bool planes(int i, std::vector<ClipPlane>& out) const;

 private:
  const Container& container_;
  const std::vector<double>& R0_;
  const std::vector<double>& R_;
  const std::vector<Vec3>& x_;
  std::vector<double> cutoff_;
  const NeighborList* list_;
  std::optional<NeighborGrid> grid_;
};

/// The planes with h < h_max of particle i among the particles `grid` (over x) finds closer
/// than `cutoff` to x_i, in ascending index, then the walls closer than h_max (out is
/// overwritten). Returns false when another centre coincides with x_i. ContactPlanes without a
/// list is this with cutoff_i and R_i; the state update's skip test uses it with an estimated
/// circumradius.
bool planes_within(int i, const std::vector<Vec3>& x, const std::vector<double>& R0,
                   const NeighborGrid& grid, double cutoff, double h_max,
                   const Container& container, std::vector<ClipPlane>& out);

/// interaction_cutoff of every particle, with R0_max over the bed.
std::vector<double> interaction_cutoffs(const std::vector<double>& R0, const std::vector<double>& R);

/// The largest distance at which particle j's radical plane can cut ball i:
/// h_ij < R_i ⇔ d < R_i + sqrt(R_i² − R0_i² + R0_j²), taken with R0_j = R0_max.
double interaction_cutoff(double R, double R0, double R0_max);

}  // namespace ets
