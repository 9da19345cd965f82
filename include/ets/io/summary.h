#pragma once
// summary.json: how a run ended, what it ran on and what it reached.
#include <string>

#include "ets/geometry/container.h"
#include "ets/io/results.h"
#include "ets/model/material.h"

namespace ets {

struct RunSummary {
  std::string status;            ///< the run's termination status, e.g. "converged"
  std::string message;           ///< one line for a human
  Container container;           ///< the final container
  Material material;
  bool has_final = false;        ///< false when no increment converged
  CurveRow final;                ///< the last converged increment (when has_final)
  int increments_done = 0;
  int increments_rejected = 0;   ///< cut back or failed
  int polished_passes = 0;       ///< L-BFGS passes that FIRE finished
  int consistent_newton_runs = 0;       ///< Newton solves of the consistent forces
  int consistent_newton_converged = 0;  ///< of them, those that reached the tolerance
  int consistent_newton_improved = 0;   ///< of the others, those that returned a point 10× better
  int consistent_newton_steps = 0;      ///< their accepted Newton steps, all
  int consistent_newton_factorizations = 0;  ///< their factorised frozen Hessians, all
  int consistent_relaxations = 0;           ///< FIRE relaxations of the consistent forces
  int consistent_relaxations_converged = 0; ///< of them, those that reached the tolerance
  int consistent_relaxation_steps = 0;      ///< their FIRE steps, all
  int fallback_passes = 0;       ///< passes where `auto` fell back from Newton to L-BFGS
  int particles = 0;
  std::string method;            ///< "fire" | "lbfgs" | "newton" | "auto"
  double tolerance = 0.0;        ///< residual ratio
  std::string stagger;           ///< "converged" | "lagged"
  int evaluations = 0;           ///< potential evaluations of every attempt
  int hessians = 0;              ///< Hessians formed (Newton)
  int neighbor_builds = 0;       ///< Verlet lists built (solver.neighbor_skin > 0)
  int symbolic_analyses = 0;     ///< CHOLMOD symbolic analyses (Newton)
  int warm_starts = 0;           ///< increments started from another run's state (scans, sensitivities, fits)
  int cells_skipped = 0;         ///< particle state updates from a linearised volume (no cell)
  int cells_exact = 0;           ///< particle state updates from an exact cell
  int tessellations = 0;         ///< CGAL tessellations of the whole bed
  int local_updates = 0;         ///< state updates whose cells were clipped locally (no CGAL)
  int cells_rebuilt = 0;         ///< of the exact cells, those rebuilt from their topology
  struct Seconds {
    double total = 0.0, fill = 0.0, tessellation = 0.0, geometry = 0.0, minimisation = 0.0,
           factorization = 0.0, output = 0.0;
  } seconds;                     ///< wall time by stage, s (factorization: part of minimisation)
  std::string case_path;         ///< the case file as given
  std::string case_text;         ///< its effective text (CaseSpec::text)
};

/// The JSON document: keys status, message, container, material, final (null when !has_final),
/// increments, particles, solver, seconds, case. Non-finite numbers are written as null.
std::string summary_json(const RunSummary& s);

}  // namespace ets
