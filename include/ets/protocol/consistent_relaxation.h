#pragma once
// FIRE on the consistent forces of one increment (consistent_forces.h): the damped dynamics a
// DEM code runs, with the state updated at every step, but with FIRE's adaptive step instead of
// a physical time and masses (fire.h). It solves the stagger's equation F(x) = 0 where the
// stagger and Newton on F do not: at the densification wall (docs/numerics.md, "Where the
// stagger and Newton stop"), where a granule that fills or unfills makes R a cube root of its
// cell's excess over Vt, and F has a cusp there. A frozen-state pass cannot see that cusp and
// Newton's linear model holds only within ~5e-3 R̄0 of it; a relaxation that updates the state
// at every step of at most that length follows F across it. Each step costs one state update
// (one CGAL tessellation) and one force evaluation.
#include <ostream>
#include <string>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"

namespace ets {

struct ConsistentRelaxationOptions {
  double target = 5e-7;  ///< residual ratio to reach (§7), > 0
  int max_steps = 5000;  ///< FIRE steps (one state update each), >= 1
  /// Wall-time bound, s (0: none): the relaxation stops unconverged at the first step after it.
  double max_seconds = 0.0;
  /// Once the relaxation has run this long (s), a progress line every as many seconds (null
  /// stream: none).
  std::ostream* progress = nullptr;
  double progress_seconds = 30.0;
  bool local_cells = true;  ///< update_state's local cells
  bool cell_topology = true;  ///< local cells rebuilt from their topology (StateUpdateOptions)
};

struct ConsistentRelaxationSummary {
  bool converged = false;
  std::string message;                ///< FIRE's termination
  int steps = 0;                      ///< FIRE steps
  int state_updates = 0;              ///< state updates
  int tessellations = 0;              ///< of them, CGAL tessellations (the others: local cells)
  int cells_rebuilt = 0;              ///< cells rebuilt from their topology, over all updates
  double start_residual_ratio = 0.0;  ///< of the start (infinite when F does not exist there)
  double residual_ratio = 0.0;        ///< of the last point FIRE reached
  double seconds_tessellation = 0.0, seconds_geometry = 0.0;
};

/// From bed.x with `state` (the R guesses of the first update), relaxes F(x) to `target`.
/// Converged: bed.x is the solution and `state` = S(bed.x); not converged: both are as they
/// were. `length` scales positions (R̄0), `force_floor` is PotentialData::force_floor (N).
ConsistentRelaxationSummary relax_consistent(Bed& bed, const Container& container,
                                             const Material& material,
                                             const std::vector<double>& Vpl_committed,
                                             ParticleState& state, double length,
                                             double force_floor,
                                             const ConsistentRelaxationOptions& options);

}  // namespace ets
