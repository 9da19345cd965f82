#pragma once
// The consistent forces of one increment: F(x) = f(x; S(x)), the forces of ets-model.md §6 with
// the state S(x) (cells → P̄ → Vpl → Vt → R, §7 step 3) updated at x. F(x) = 0 is the fixed
// point the stagger iterates towards (x is then the frozen-state equilibrium of its own state).
// F is no gradient: the R rule couples every particle's shape to its cell, so F has no
// potential, and only methods that use forces alone (Newton–Krylov, FIRE) can solve F = 0.
#include <vector>

#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/mechanics/potential.h"
#include "ets/model/material.h"
#include "ets/protocol/state_update.h"

namespace ets {

struct ConsistentForces {
  /// false: a centre outside the container, an empty cell, or a centre outside its own cell;
  /// the other fields are then meaningless.
  bool valid = false;
  bool updated = false;       ///< the state update ran (one CGAL tessellation)
  PotentialResult potential;  ///< forces and residual ratio of x with its state S(x)
  double seconds_tessellation = 0.0, seconds_geometry = 0.0;
};

/// F at positions `x` of `bed`'s granules. `state` holds the R guesses of the update on entry
/// and S(x) on a valid return (unchanged otherwise). `Vpl_committed` is the last converged
/// increment's Vpl (§3), `force_floor` PotentialData::force_floor (N). Exact cells (no
/// VolumeCache): F must be a function of x alone.
ConsistentForces consistent_forces(const Bed& bed, const std::vector<Vec3>& x,
                                   const Container& container, const Material& material,
                                   const std::vector<double>& Vpl_committed, double force_floor,
                                   ParticleState& state);

}  // namespace ets
