#pragma once
// The incremental potential Π(x) = −Σ_i P̄_i·vol(Ω_i(x)) with P̄ and R frozen, its exact
// gradient (the contact forces of ets-model.md §6), the punch and wall forces, and the
// residual ratio of §7. SI units: m, N, J, Pa.
#include <algorithm>
#include <array>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/mechanics/neighbor_list.h"
#include "ets/mechanics/particle_forces.h"

namespace ets {

/// Everything one evaluation at positions x gives.
struct PotentialResult {
  /// false when a centre left its cell or the container; the forces, wall forces and F̄ are
  /// then not computed (zero), and `impinged` counts the particles before the first invalid one.
  bool valid = true;
  /// Π + Σ_i P̄_i·4πR_i³/3 = Σ_i P̄_i (4πR_i³/3 − vol Ω_i), J (+inf when not valid): Π up to
  /// a constant of the pass, computed from the removed volumes so that the small energy
  /// differences a line search compares are not lost to the large constant.
  double energy = 0.0;
  std::vector<Vec3> force;      ///< f_i = −∂Π/∂x_i, N
  /// Σ_i P̄_i S_w^(i) for each wall (index static_cast<int>(Wall)), N: magnitudes.
  std::array<double, kWallCount> wall_force{};
  double mean_force = 0.0;      ///< F̄: mean magnitude of the nonzero contact forces, N
  double max_force = 0.0;       ///< max_i |f_i|, N
  double residual_ratio = 0.0;  ///< max_i |f_i| / max(F̄, force_floor) (0 without force)
  int contacts = 0;             ///< number of nonzero contact forces in F̄ (pairs + walls)
  int impinged = 0;             ///< particles that needed the exact (non-cap) geometry
};

/// The frozen per-particle data of one minimisation pass.
struct PotentialData {
  const Container* container = nullptr;
  const std::vector<double>* R0 = nullptr;  ///< initial radii (cell weights R0²), m
  const std::vector<double>* R = nullptr;   ///< current radii, m
  const std::vector<double>* P = nullptr;   ///< mean contact pressures, Pa
  /// Optional constant body force per particle (gravity during the fill), N; adds −b_i·x_i to
  /// Π. Each nonzero body force also counts as a force in F̄.
  const std::vector<Vec3>* body_force = nullptr;
  /// Optional volume feedback of a stagger pass: target volumes Vt_i (m³) and stiffnesses c_i.
  /// Adds Σ_i ½ (c_i P̄_i / Vt_i)(vol Ω_i − Vt_i)² to Π, i.e. the faces of particle i push
  /// with P̄_i (1 + c_i (Vt_i − vol Ω_i)/Vt_i) instead of P̄_i. The term and its gradient
  /// vanish where vol Ω_i = Vt_i, which holds at every converged state (R solves exactly that),
  /// so it changes the iterates of the stagger, never its fixed point.
  const std::vector<double>* Vt = nullptr;
  const std::vector<double>* feedback = nullptr;
  /// Forces below this (N) count as no load: the residual ratio is max|f_i| / max(F̄, floor).
  /// A bed that can take the walls' displacement by rearranging has a force-free equilibrium,
  /// which a minimiser only approaches; max|f|/F̄ of vanishing forces stays O(1) on the way.
  double force_floor = 0.0;
  /// Optional Verlet list, valid for the positions evaluated (neighbor_list.h); without it
  /// each evaluation bins the bed in a neighbour grid. The same planes either way.
  const NeighborList* neighbors = nullptr;
  /// false: every ball with a contact takes clip_ball's exact path (solver.cap_fast_path).
  bool cap_fast_path = true;
  /// Optional: Ω_i at R_i (to 1e-14) of every particle, made by the caller (a state update's
  /// shapes, from the planes of each cell): then no ball is clipped here and no neighbours are
  /// searched (nor is cap_fast_path read). Their faces must be those clip_ball would give at R_i.
  const std::vector<ClippedBall>* shapes = nullptr;
};

/// The force floor of a bed, in units of H̄·R̄0²: at least kForceFloor (the force on a contact of
/// area 1e-6 R̄0²), and at least kForceRoundoff / tolerance, so that half the tolerance (what a
/// pass solves to) times the floor stays ~10× above the roundoff of grazing contacts (~2πH̄R̄0·δ
/// for positions rounded by δ ≈ 1e-16 × a bed of tens of R̄0, numerics.md): tolerances down to
/// 1e-6 keep 1e-6; the reference tolerance 1e-11 of the work-precision bench has 0.1.
inline constexpr double kForceFloor = 1e-6;
inline constexpr double kForceRoundoff = 1e-12;
inline double force_floor(double tolerance) {
  return tolerance > 0.0 ? std::max(kForceFloor, kForceRoundoff / tolerance) : kForceFloor;
}

/// Π, forces and residual at x. Faces are assembled face by face (§6): each face of C_j shared
/// with k adds −P̄_j S n + P̄_j S (c − x_j)/d to f_j and −P̄_j S (c − x_k)/d to f_k; a wall face
/// adds −P̄_j S n_w, and the die face also −P̄_j S (c·e_θ)/r_j e_θ (the tangent plane turns with
/// the azimuth). A pair's force in F̄ is the sum of its terms from faces jk and kj.
PotentialResult evaluate_potential(const PotentialData& data, const std::vector<Vec3>& x);

/// The feedback of particle i in `data` (k = 0 when the pass has none).
VolumeFeedback volume_feedback(const PotentialData& data, int i);


}  // namespace ets
