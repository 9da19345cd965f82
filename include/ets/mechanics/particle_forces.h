#pragma once
// The contribution of one particle's faces to Π and to the forces (ets-model.md §6): a pure
// kernel shared by the potential (which sums it) and its Hessian (which differentiates it).
#include <vector>

#include "ets/geometry/ball_clip.h"

namespace ets {

/// One face term of C_i: `on_i` is added to f_i; when `id` is a particle, −on_i is added to
/// f_id. `pressure_area` is P_eff·S (N), the face's push on a wall.
struct FaceTerm {
  int id = 0;
  Vec3 on_i = Vec3::Zero();
  double pressure_area = 0.0;
};

/// The volume feedback of a pass (potential.h): stiffness k = c·P̄/Vt (Pa/m³) and target Vt
/// (m³); k = 0 switches it off.
struct VolumeFeedback {
  double k = 0.0;
  double Vt = 0.0;
};

/// Face by face, with P_eff = P̄ − k (vol − Vt): a face shared with particle k adds
/// −P_eff S n + P_eff S (c − x_i)/d_ik to f_i; a wall face adds −P_eff S n_w, and the die face
/// also −P_eff S (c·e_θ)/r_i e_θ. `ball` is clipped at x_i; `x` holds every centre (for d_ik).
/// Appends the terms to `terms`, in the order of ball.faces (a caller's buffer, so that a loop
/// over particles does not allocate one list each), and returns the particle's energy
/// P̄_i·(4πR_i³/3 − vol Ω_i) + ½ k (vol Ω_i − Vt_i)², J (Π up to a constant of the pass).
double particle_forces(const ClippedBall& ball, const Vec3& xi, const std::vector<Vec3>& x, double P,
                       const VolumeFeedback& feedback, std::vector<FaceTerm>& terms);

}  // namespace ets
