#pragma once
// Load stepping (ets-model.md §7): move the walls (displacement control) or raise the punch
// force (force control: the punch is a variable of the minimisation), minimise Π with the state
// frozen, update the state, repeat until the stagger converges; cut the increment back and retry
// when a solve fails.
#include <ostream>
#include <string>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/io/case_spec.h"
#include "ets/io/results.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"
#include "ets/solve/minimizer.h"

namespace ets {

struct LoadSteppingOptions {
  Control control = Control::Displacement;
  double target_solid_fraction = 0.9;  ///< displacement: final D = Σ Vtrue / V, in (D_initial, 1)
  double target_pressure = 0.0;        ///< force: final upper punch pressure, Pa, > 0
  int increments = 50;                 ///< equal steps of the wall displacement or punch force, >= 1
  /// Adaptive increments: the step (in D, or Pa under force control) starts at the range over
  /// `increments`, clamped to [min_step, max_step], grows ×1.5 after an easy increment and halves
  /// after a hard one; cut-backs still halve a failing attempt.
  /// Start of a loaded increment: extrapolate the last two converged loaded increments (Newton
  /// rewards a close start), or map affinely to the new walls (robust for L-BFGS and FIRE: the
  /// extrapolation cost the demo 5× the passes at its first loaded increments).
  bool extrapolate = false;
  bool adaptive = false;
  double min_step = 0.0;               ///< > 0 when adaptive
  double max_step = 0.0;               ///< >= min_step when adaptive
  Vec3 strain_ratio = Vec3(0, 0, 1);   ///< box: relative shrink rates of x, y, z (>= 0)
  double tolerance = 1e-6;             ///< residual ratio of an accepted increment
  /// Converged: passes and updates until §7's test. Lagged: one pass with the state of the
  /// last increment's update, solved to the minimiser's tolerance (tolerance/2; no pass
  /// forcing, no volume feedback), then one update (ets-model.md §7 to the letter).
  Stagger stagger = Stagger::Converged;
  double stagger_tol = 1e-6;           ///< largest relative change of P̄ and R in the last pass
  int max_passes = 50;                 ///< stagger passes before an increment counts as failed
  int max_cutbacks = 5;                ///< halvings of a failing increment before stopping
  /// Wall-time bound of the compaction, s (0: none). Checked before every pass but the one
  /// that checks a converged consistent Newton solve; when it is exceeded the run stops at
  /// once (no cut-back) in the state of its last reported increment.
  double max_seconds = 0.0;
  /// The skin of the minimisers' Verlet list, in units of the mean initial radius (0: a
  /// neighbour grid per evaluation); neighbor_list.h.
  double neighbor_skin = 0.0;
  bool cap_fast_path = true;           ///< PotentialData::cap_fast_path of every pass
  /// Skip the cells whose volume cannot change the state (state_update.h, VolumeCache):
  /// linearised volumes between exact ones, CGAL only when many cells need recomputing.
  bool linearised_volumes = false;
  /// Clip each cell locally from the neighbours within the reach of its last circumradius
  /// instead of a CGAL tessellation, once the state has circumradii (state_update.h).
  bool local_cells = true;
  /// Rebuild each local cell from its topology at the last update when that provably gives
  /// the clipped cell (cell_topology.h), else clip it.
  bool cell_topology = true;
  /// Consistent Newton keeps the factorised frozen Hessian of its first step for the later
  /// steps while GMRES reaches its tolerance with it (NewtonKrylovOptions::reuse_preconditioner).
  bool reuse_preconditioner = true;
  /// The volume feedback in consistent Newton's preconditioner (ConsistentNewtonOptions).
  FeedbackCoupling preconditioner = FeedbackCoupling::exact;
  /// Once the updated state of a stagger pass has a residual ratio <= this (and it carries
  /// load, under displacement control), Newton on the consistent forces (consistent_newton.h)
  /// finishes the increment; the stagger's next pass and update then check §7's test as
  /// usual. 0: the stagger alone. Valid: [0, 1).
  double consistent_newton = 1e-3;
  /// When the stagger of a loaded increment under displacement control fails (max_passes, or
  /// no new lowest volume change in 20 passes), FIRE on the consistent forces
  /// (consistent_relaxation.h) gets up to this many steps from the stagger's last state; if it
  /// converges the stagger's next pass and update check §7's test as usual, else the attempt
  /// fails as before. Increments the stagger converges are unchanged. 0: off. Valid: >= 0.
  int consistent_relaxation = 5000;
  /// Inexact stagger passes: a pass is minimised to a residual ratio of
  /// max(the minimiser's tolerance, pass_forcing · min(1, the residual ratio it starts from)),
  /// not to the tolerance, since the state update that follows changes the forces by about as
  /// much (the forcing term of an inexact Newton method). The increment is still accepted only
  /// on §7's test of its updated state. 0: every pass to the minimiser's tolerance. Valid: [0, 1).
  /// Not for the lagged stagger, whose one pass is its answer.
  double pass_forcing = 0.01;
  /// The committed plastic volumes to start from, one per particle, m³ (a restart from a
  /// particle file with state columns, InitialBed::Vpl); empty: V0 for every particle.
  /// compact() throws std::invalid_argument when the size is not the bed's.
  std::vector<double> initial_Vpl;
  /// true (a restart, a levelled fill): the first increment is loaded (the affine predictor,
  /// the volume feedback, consistent Newton) if the upper punch carries load at the start;
  /// false (a poured bed): it starts loose whatever the walls touch.
  bool may_start_loaded = false;
  /// A minimisation that runs longer than kPassProgressSeconds writes a progress line here
  /// (ProgressObjective) every kPassProgressSeconds (null: none).
  std::ostream* progress = nullptr;
  /// Throws InputError (file "loading"/"solver", the key and its range) on a bad field.
  void validate() const;
};

inline constexpr double kPassProgressSeconds = 30.0;

/// Receives every converged increment.
class IncrementObserver {
 public:
  virtual ~IncrementObserver() = default;
  virtual void on_increment(const CurveRow& row, const Bed& bed, const ParticleState& state,
                            const Container& container) = 0;
  /// An attempt at increment `increment` failed for `reason` and is retried with a step
  /// 2^-cutbacks of the nominal one (cutbacks > max_cutbacks: the run stops).
  virtual void on_cutback(int increment, int cutbacks, const std::string& reason) {
    (void)increment, (void)cutbacks, (void)reason;
  }
};

struct CompactionSummary {
  bool completed = false;      ///< reached the target solid fraction
  std::string message;         ///< the reason when not completed
  bool timed_out = false;      ///< stopped by max_seconds
  int increments_done = 0;
  int increments_rejected = 0; ///< failed attempts that were cut back
  int polished_passes = 0;     ///< passes the polishing minimiser finished
  int consistent_newton_runs = 0;       ///< Newton solves of the consistent forces
  int consistent_newton_converged = 0;  ///< of them, those that reached the tolerance
  int consistent_newton_improved = 0;   ///< of the others, those that returned a point 10× better
  int consistent_newton_steps = 0;      ///< their accepted Newton steps, all
  int consistent_newton_factorizations = 0;  ///< their factorised frozen Hessians, all
  int consistent_relaxations = 0;           ///< FIRE relaxations of the consistent forces
  int consistent_relaxations_converged = 0; ///< of them, those that reached the tolerance
  int consistent_relaxation_steps = 0;      ///< their FIRE steps, all
  int fallback_passes = 0;     ///< passes where `auto` fell back from Newton to L-BFGS
  double seconds_tessellation = 0.0;
  double seconds_geometry = 0.0;      ///< in potential evaluations
  double seconds_minimisation = 0.0;  ///< in the minimisers, outside the evaluations
  double seconds_factorization = 0.0; ///< Newton's factorisations and solves (in minimisation)
  int evaluations = 0;                ///< potential evaluations of every attempt, rejected too
  int hessians = 0;                   ///< Hessians formed (Newton)
  int neighbor_builds = 0;            ///< Verlet lists built (one per pass at least; 0 without)
  int symbolic_analyses = 0;          ///< CHOLMOD symbolic analyses (Newton)
  int warm_starts = 0;                ///< converged (sub-)steps started from the WarmStart's state
  int cells_skipped = 0;   ///< particle updates from a linearised volume, without the cell
  int cells_exact = 0;     ///< particle updates from an exact cell
  int tessellations = 0;   ///< CGAL tessellations of the whole bed
  int local_updates = 0;   ///< state updates whose cells were clipped locally (no CGAL)
  int cells_rebuilt = 0;   ///< of the exact cells, those rebuilt from their topology (no clip)
};

class WarmStart;

/// Compacts `bed` in `container` from the bed's current positions. On return, bed, state and
/// container hold the last converged increment. `polish`, when given, finishes a pass that
/// `minimizer` leaves unconverged (FIRE after L-BFGS). Throws InputError when the target
/// solid fraction is not above the initial one (the bed's D and the target are named).
/// `warm_start`, when given, supplies the start of each attempt under displacement control
/// whose walls it knows (warm_start.h); the others start from the predictor as usual.
CompactionSummary compact(Bed& bed, Container& container, ParticleState& state,
                          const Material& material, const Minimizer& minimizer,
                          const LoadSteppingOptions& options, IncrementObserver& observer,
                          const Minimizer* polish = nullptr, const WarmStart* warm_start = nullptr);

}  // namespace ets
