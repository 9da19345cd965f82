#pragma once
// `ets verify DIR`: recompute the state and forces of a finished run from its files alone.
#include <string>

namespace ets {

struct VerifyReport {
  double residual_ratio = 0.0;    ///< max_i |f_i| / F̄ with the recomputed state
  double tolerance = 0.0;         ///< the case's solver.tolerance
  /// max relative difference of recomputed and stored P̄, R, Vpl and V (V only without
  /// solver.linearised_volumes: a skipped cell stores V_lin)
  double state_deviation = 0.0;
  double upper_punch_pressure = 0.0, lower_punch_pressure = 0.0;  ///< Pa
  int particles = 0;
  bool passed = false;            ///< residual <= tolerance and the stored state reproduces
  std::string message;
};

/// Relative deviation of a recomputed state from the stored one above which the files are
/// inconsistent: the R solve is accurate to ~1e-13 and the volumes to ~1e-14, so 1e-9 leaves
/// four orders of margin while catching any edit of a position or a radius.
inline constexpr double kStateReproduction = 1e-9;

/// Reads DIR/final.toml and DIR/particles.csv (positions, R0 and the committed V_pl), rebuilds
/// the cells (CGAL), P̄, Vt and R, then the forces. `dir` may also be the final.toml file itself
/// (its particles file is then found from it, as always). Throws InputError on missing or
/// malformed files.
VerifyReport verify_result(const std::string& dir);

}  // namespace ets
