#pragma once
// The particles: positions and initial radii (the bed), and the model state of each particle.
#include <algorithm>
#include <vector>

#include "ets/geometry/plane.h"

namespace ets {

/// Positions x_i (m) and initial radii R0_i (m). Everything else derives from these.
struct Bed {
  std::vector<Vec3> x;
  std::vector<double> R0;
  int size() const { return static_cast<int>(x.size()); }
};

/// The height of the bed's highest point at its initial radii, max_i (z_i + R0_i) (0 when empty), m.
inline double top_of(const Bed& bed) {
  double top = 0.0;
  for (int i = 0; i < bed.size(); ++i) top = std::max(top, bed.x[i].z() + bed.R0[i]);
  return top;
}

/// Per-particle state of the ETS model (ets-model.md §§2–4). Frozen within a minimisation
/// pass; updated between passes (state_update.h).
struct ParticleState {
  std::vector<double> V;       ///< Laguerre cell volume V_i, m³
  std::vector<double> P;       ///< mean contact pressure P̄_i, Pa
  std::vector<double> Vpl;     ///< plastic volume (trial value of this increment), m³
  std::vector<double> R;       ///< current radius R_i, m
  std::vector<char> filled;    ///< 1 when Ω_i = C_i
  std::vector<double> Vt;      ///< target volume Vpl(1 − P̄/κ), m³
  /// Numerical, not model: the dimensionless stiffness c_i of the volume feedback a pass adds
  /// to Π (potential.h), an estimate of how strongly R_i would respond to a volume change.
  std::vector<double> feedback;
  /// Numerical, not model: the circumradius of C_i at the last update (m), where the next
  /// update's local cells start looking for neighbours (state_update.h).
  std::vector<double> circumradius;
  int size() const { return static_cast<int>(R.size()); }
};

}  // namespace ets
