#pragma once
// The Hessian of the incremental potential, K = ∂²Π/∂x² with P̄ and R frozen (ets-model.md §6),
// assembled particle by particle from the terms of each particle's faces:
// - a particle on the closed-form cap path (no two contact discs meet) gives its blocks in
//   closed form: Π_i = −P_eff vol_i + ½k(vol_i − Vt)² with vol_i = 4πR³/3 − Σ_f cap(h_f) and
//   each h_f a function of one pair distance or one wall;
// - an impinged or filled particle gives its blocks by central differences of its exact face
//   terms over its own neighbourhood (i and the particles whose planes cut its ball), so the
//   cost stays local: 6·(1 + neighbours) clippings of one ball.
#include <vector>

#include <Eigen/SparseCore>

#include "ets/mechanics/potential.h"

namespace ets {

struct StiffnessResult {
  bool valid = true;                 ///< false where evaluate_potential is not valid
  Eigen::SparseMatrix<double> K;     ///< 3n × 3n, symmetric, N/m; rows/cols 3i..3i+2 = x_i
  int differenced = 0;               ///< particles whose blocks came from differences
};

/// How the volume feedback of a pass (PotentialData::Vt, feedback) enters K. Its term
/// k_i ∇vol_i ∇vol_iᵀ couples every two contact partners of particle i, so that K's pattern is
/// the second ring of the contacts, and CHOLMOD's factor of it fills in ~10× more (numerics.md).
enum class FeedbackCoupling {
  exact,    ///< the Hessian itself
  /// The blocks that couple two partners of a particle dropped and bounded on their diagonal
  /// blocks: a matrix ≽ K with the pattern of K without the feedback (a preconditioner).
  bounded,
};

/// K at positions x. Body forces are linear in x and add nothing.
StiffnessResult stiffness_matrix(const PotentialData& data, const std::vector<Vec3>& x,
                                 FeedbackCoupling coupling = FeedbackCoupling::exact);

/// Relative step of the central differences: δ = kStiffnessStep·R_i. Truncation error ~ δ²,
/// roundoff ~ 1e-16/δ relative: both ~1e-10 at this step.
inline constexpr double kStiffnessStep = 1e-6;

}  // namespace ets
