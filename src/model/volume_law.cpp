// Target particle volume and plastic densification, ets-model.md §3 [choice].
#include "ets/model/volume_law.h"

#include <algorithm>
#include <cassert>

namespace ets {

double target_volume(const Material& m, double Vpl, double P) {
  return Vpl * (1.0 - P / m.bulk_modulus);
}

double trial_plastic_volume(const Material& m, double Vpl_committed, double V, double P,
                            double Vs) {
  if (!m.densification) return Vpl_committed;
  // P̄ from the pressure law stays below κ for V > 0 (P̄ = κ(1 − V/Vs) in the dense branch),
  // so the elastic factor 1 − P̄/κ is positive.
  assert(P < m.bulk_modulus && "trial_plastic_volume: P must be below the bulk modulus");
  // V/(1 − P̄/κ) is the plastic volume whose elastically compressed size fills the cell. Taking
  // the min with the committed value makes densification irreversible; the max stops it at the
  // solid volume.
  const double filling = V / (1.0 - P / m.bulk_modulus);
  return std::max(Vs, std::min(Vpl_committed, filling));
}

}  // namespace ets
