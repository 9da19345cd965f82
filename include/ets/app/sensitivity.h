#pragma once
// `ets sensitivity CASE.toml --params hardness,bulk_modulus[,alpha,beta,porosity] --out DIR`:
// dP/dθ and the elasticity (θ/P)·dP/dθ of the upper punch pressure at every increment
// (path_sensitivity.h), written to DIR/sensitivity.csv.
#include <iosfwd>
#include <string>
#include <vector>

#include "ets/app/path_sensitivity.h"

namespace ets {

struct SensitivityOptions {
  std::string case_path;
  std::vector<std::string> sets;    ///< --set, as for `ets run`
  std::vector<std::string> params;  ///< --params, names of sensitivity_parameters()
  std::string out_dir;              ///< --out, required
  double epsilon = kSensitivityEpsilon;  ///< --epsilon, relative step, in (0, 0.1]
  int jobs = 0;                     ///< perturbed paths run at once (0: the machine's cores)
  /// Throws InputError naming the option.
  void validate() const;
};

/// Validates the options and every perturbed case before any simulation, fills the bed once
/// (DIR/bed.csv, bed.toml), runs path_sensitivity and writes DIR/sensitivity.csv: increment,
/// solid_fraction, upper_punch_pressure, then per θ dP_d<θ> (Pa per unit of θ, at the
/// increment's punch position; for all but φ0 that is also at its D) and elasticity_<θ> (empty
/// where P = 0 or the perturbed path has no row). Prints the cost.
PathSensitivity run_sensitivity(const SensitivityOptions& options, std::ostream& out);

/// The csv text of sensitivity.csv.
std::string sensitivity_csv(const PathSensitivity& s);

}  // namespace ets
