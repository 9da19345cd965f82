#pragma once
// Material parameters of the ETS model (ets-model.md §1). SI units: Pa.
#include <string>

namespace ets {

struct Material {
  double hardness = 0.0;       ///< H̄, effective hardness, Pa; H > 0
  double bulk_modulus = 0.0;   ///< κ, bulk modulus of the dense solid, Pa; κ > β·H
  double alpha = 5.0;          ///< α, interpolation exponent; α > 1
  double beta = 3.0;           ///< β, P̄/H̄ at V2; β > 1
  double porosity = 0.0;       ///< φ0, initial intra-granular porosity; 0 <= φ0 < 1
  bool densification = false;  ///< plastic densification of porous granules

  /// Throws InputError naming the first violated constraint of §1 (file is `source`,
  /// key is "material.<name>").
  void validate(const std::string& source = "material") const;

  /// Solid volume of the pressure law for a granule of initial volume V0 (§1 [choice]):
  /// (1 − φ0)·V0 with densification, V0 without.
  double pressure_law_solid_volume(double V0) const {
    return densification ? (1.0 - porosity) * V0 : V0;
  }
  /// True solid volume, for reporting: (1 − φ0)·V0.
  double true_solid_volume(double V0) const { return (1.0 - porosity) * V0; }
};

}  // namespace ets
