#pragma once
// `ets fit CASE.toml --data measured.csv --params hardness,bulk_modulus --out DIR`: the material
// parameters whose simulated upper punch pressure fits a measured compression curve, with their
// confidence from the path-sensitivity Jacobian.
#include <iosfwd>
#include <string>
#include <vector>

#include "ets/app/path_sensitivity.h"

namespace ets {

/// A measured point: solid fraction and upper punch pressure (Pa).
struct MeasuredPoint {
  double solid_fraction = 0.0, pressure = 0.0;
};

/// Reads `path`: a header with columns solid_fraction and pressure (any order, more allowed),
/// then rows with 0 < solid_fraction < 1 and pressure > 0 (Pa), finite. Throws InputError
/// naming the file, line and column on a missing file or column, a malformed value or no rows.
std::vector<MeasuredPoint> read_measured_csv(const std::string& path);

/// Relative residuals (P_sim(D_i) − P_i)/P_i with P_sim interpolated in D along `rows`; a
/// measured D the simulation did not reach counts as kUnreachedResidual.
constexpr double kUnreachedResidual = 1.0;
std::vector<double> fit_residuals(const std::vector<CurveRow>& rows, const std::vector<MeasuredPoint>& data);

struct FitOptions {
  std::string case_path;
  std::vector<std::string> sets;    ///< --set, as for `ets run`
  std::string data_path;            ///< --data
  std::vector<std::string> params;  ///< --params: names of sensitivity_parameters()
  std::string out_dir;              ///< --out
  /// Search box: [θ0 / kFitRange, θ0 · kFitRange] per parameter (log scale), cut to the
  /// material's constraints (docs/scans.md).
  std::string method = "lm";        ///< --method: "lm" (Levenberg–Marquardt with the path-
                                    ///< sensitivity Jacobian) or "bobyqa" (NLopt, derivative-free)
  int max_runs = 40;                ///< --max-runs: simulations of the search, >= 2n + 2
  /// --xtol: lm stops when a step changes every log θ by less than this; bobyqa when a step
  /// moves the residual vector (relative pressures) by less than this, to first order.
  double xtol = 1e-3;
  int jobs = 0;                     ///< perturbed paths of the final Jacobian run at once
  void validate() const;
};
constexpr double kFitRange = 10.0;

struct FitReport {
  std::vector<std::string> names;
  std::vector<double> values, sigmas;  ///< fitted θ and their standard deviations
  double misfit = 0.0;                 ///< Σ r_i² at the fit
  double sigma_residual = 0.0;         ///< sqrt(misfit / (m − n))
  int simulations = 0;                 ///< full paths run (search, final path, perturbed paths)
  double run_equivalents = 0.0;        ///< potential evaluations of it all / those of the first run
  std::string termination;             ///< of the search (bounded_search.h)
};

/// Validates the options, the data (m > n points, D below the target) and the starting case
/// before any simulation; fills the bed once (DIR/bed.csv, bed.toml); searches (BOBYQA in log θ,
/// each run warm-started from the best run so far: Levenberg–Marquardt, or BOBYQA); computes the sensitivity Jacobian at the
/// fit and writes DIR/fit.json ({"θ": {"value": …, "sigma": …}, …}), fit_report.json, the
/// fitted curve.csv and fit.png. Progress to `out`.
FitReport run_fit(const FitOptions& options, std::ostream& out);

}  // namespace ets
