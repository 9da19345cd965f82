#pragma once
// Frenning's linear update of a Laguerre cell volume between exact computations, with an
// estimate of its error (docs/numerics.md, "Linearised cell volumes"). Pure kernel.
#include <vector>

#include "ets/geometry/cell.h"
#include "ets/geometry/container.h"

namespace ets {

/// The exact cell of particle i at the positions and walls of its last exact computation.
struct VolumeReference {
  Vec3 x = Vec3::Zero();     ///< x_i then, m
  CellGeometry cell;         ///< C_i then
  std::vector<Vec3> face_x;  ///< per face of `cell`: x_j of its particle then (walls: unused)
  Container container;       ///< the walls then
};

/// The reference of particle i from its exact cell at positions x in `container`.
VolumeReference volume_reference(int i, const std::vector<Vec3>& x, CellGeometry cell,
                                 const Container& container);

struct LinearisedVolume {
  /// V_lin = V^e + Σ_f δV_f, the first-order change of every reference face (m³):
  /// particle face j: (A/d)[(x_j^e − c)·δx_j + (c − x_i^e)·δx_i]; punch or box wall: A times its
  /// outward displacement; die: −A (c·e_θ)(e_θ·δx_i)/r_i (its tangent plane turns with x_i).
  double volume = 0.0;
  /// Estimate of |V − V_lin| from the reference faces: kSecondOrder·Σ_f P_f σ_f² (m³).
  double bound = 0.0;
  /// max_f σ_f, the largest distance a point of a reference face plane moved relative to x_i
  /// (m). The bound is second order only while this is small against the cell.
  double max_shift = 0.0;
  /// Estimate of an upper bound of the current circumradius: ρ^e + kVertexShift·max_shift (m).
  double circumradius = 0.0;
};

/// Second-order factor of the bound: 1/(2 sin φ) for cell edges of dihedral angle φ with
/// sin φ >= 1/4 (numerics.md). A safety factor, not a proof.
inline constexpr double kSecondOrder = 2.0;
/// A vertex moves by at most this many times the largest face shift (same caveat).
inline constexpr double kVertexShift = 3.0;

/// V_lin of the reference's particle at its current position xi, positions x (of all
/// particles, indexed as in the reference's face ids) and walls `now`.
LinearisedVolume linearise_volume(const VolumeReference& ref, const Vec3& xi,
                                  const std::vector<Vec3>& x, const Container& now);

/// Bounds the volume that `planes` (seen from the current x_i) which are no face of the
/// reference can cut from the current cell. The current cell lies within kVertexShift·
/// lin.max_shift of the reference cell (the estimate behind LinearisedVolume::circumradius), so
/// a plane at h reaches at most t = s(n) + kVertexShift·max_shift − h into it, s(n) the
/// reference cell's extent along n; the part cut off lies in B(x_i, ρ) beyond the plane and
/// within t of it: at most min(cap_volume(ρ, h), t·π(ρ² − h²)) (πρ² for h <= 0). Σ over the
/// planes with t > 0.
double unseen_plane_bound(const VolumeReference& ref, const LinearisedVolume& lin,
                          const std::vector<ClipPlane>& planes);

}  // namespace ets
