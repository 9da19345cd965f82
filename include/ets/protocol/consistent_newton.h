#pragma once
// Newton–Krylov on the consistent forces F(x) = f(x; S(x)) of one increment
// (consistent_forces.h), whose zero is the stagger's fixed point. The stagger converges
// linearly at best and, once granules near filling make R a steep function of x, not at all
// (docs/numerics.md, "Known limit"); Newton on F converges quadratically from close enough
// (measured: 5e-4 → 1e-9 in 2–4 steps).
//
// Inexact Newton–Krylov (newton_krylov.h): GMRES with J·v by forward differences of F (one
// state update and one force evaluation per Krylov vector) and the frozen Hessian of the pass
// with its volume feedback (stiffness.h; the feedback makes the frozen problem respond like the
// consistent one) factorised by CHOLMOD as the right preconditioner; a backtracking line search
// on ‖F‖ globalises it. It stops at the first state with residual ratio <= the target, or when
// a step cannot lower ‖F‖.
#include <ostream>
#include <string>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/mechanics/stiffness.h"
#include "ets/model/material.h"
#include "ets/solve/newton_krylov.h"

namespace ets {

struct ConsistentNewtonOptions {
  double target = 5e-7;  ///< residual ratio to reach (§7), > 0
  /// z = x / length: the step cap (0.05) and the difference step (1e-7) in units of length.
  /// The cap is how far the linear model of F is trusted (F has kinks where contacts open or
  /// close); 8 steps, 20 Krylov vectors to a relative residual of 1e-3; the factorised frozen
  /// Hessian kept from step to step while GMRES reaches that residual with it
  /// (solver.reuse_preconditioner).
  NewtonKrylovOptions newton{8, 20, 1e-3, 0.05, 1e-7, true};
  /// Once the solve has run longer than progress_seconds, each Newton step writes a line here
  /// (null: none). >= 0.
  std::ostream* progress = nullptr;
  double progress_seconds = 30.0;
  bool local_cells = true;  ///< update_state's local cells
  bool cell_topology = true;  ///< local cells rebuilt from their topology (StateUpdateOptions)
  /// The volume feedback in the preconditioner (solver.preconditioner): the frozen Hessian's
  /// own, or bounded on the contacts' pattern (a factor ~8× cheaper at 64 000 granules, for
  /// ~5× the Krylov vectors; numerics.md).
  FeedbackCoupling preconditioner = FeedbackCoupling::exact;
  /// Wall-time bound of the solve, s (0: none), >= 0: checked before each Newton step, so a
  /// solve overruns it by at most the step in progress (a factorisation and its GMRES).
  double max_seconds = 0.0;
};

struct ConsistentNewtonSummary {
  bool converged = false;
  std::string message;            ///< why not converged
  int steps = 0;                  ///< accepted Newton steps
  int factorizations = 0;         ///< frozen Hessians factorised (preconditioners built)
  int state_updates = 0;          ///< state updates, all uses
  int tessellations = 0;          ///< of them, CGAL tessellations (the others: local cells)
  int cells_rebuilt = 0;          ///< cells rebuilt from their topology, over all updates
  bool improved = false;          ///< not converged, but returned a point 10× better than the start
  double residual_ratio = 0.0;    ///< of the returned state (the start's, unless converged or improved)
  std::vector<double> history;    ///< residual ratio at the start and after every step
  double seconds_tessellation = 0.0, seconds_geometry = 0.0, seconds_factorization = 0.0;
};

/// From bed.x, solves F(x) = 0. `state` holds a state of the bed (the R guesses of the
/// updates). Converged: bed.x is the solution and `state` = S(bed.x); not converged: both are
/// as they were, unless a checked point has a residual ratio at most a tenth of the start's
/// (`improved`): then they are the best such point and its S. `length` scales positions (R̄0),
/// `force_floor` is
/// PotentialData::force_floor (N). Exact cells at every update (no VolumeCache: the
/// differences need F to be a function of x alone).
ConsistentNewtonSummary solve_consistent(Bed& bed, const Container& container,
                                         const Material& material,
                                         const std::vector<double>& Vpl_committed,
                                         ParticleState& state, double length, double force_floor,
                                         const ConsistentNewtonOptions& options);

}  // namespace ets
