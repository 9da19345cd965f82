#pragma once
// Step 3 of a load increment (ets-model.md §7): tessellate (CGAL), then per particle
// V_i → P̄_i (§2) → Vpl_i (§3) → Vt_i → R_i (§4).
#include <string>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"

namespace ets {

struct StateUpdateSummary {
  bool ok = true;
  std::string message;        ///< why not ok (an empty cell: V <= 0 is an error, §2)
  double change = 0.0;        ///< max_i of the relative changes of P̄_i and R_i
  /// max_i of the relative change of P̄_i and of A_free,i·|ΔR_i|/Vt_i, the change of R as the
  /// volume the ball gains or loses (0 for a filled cell). Well conditioned near filling, where
  /// R is a cube root of the cell's excess over Vt and A_free → 0.
  double volume_change = 0.0;
  double seconds_tessellation = 0.0;
  double seconds_radius = 0.0;
};

/// Updates `state` in place from the positions of `bed`. `Vpl_committed` holds the plastic
/// volumes of the last converged increment. An empty `state` is initialised (change = +inf).
StateUpdateSummary update_state(const Bed& bed, const Container& container,
                                const Material& material,
                                const std::vector<double>& Vpl_committed, ParticleState& state);

/// V0_i = (4/3)π R0_i³.
double initial_volume(double R0);

}  // namespace ets
