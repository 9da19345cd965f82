#pragma once
// Path sensitivities dP/dθ of the upper punch pressure along a compaction, for material
// parameters θ: the base path, and for each θ the path at θ + h run in lockstep with it — each
// perturbed increment starts from the base solution at the same walls (warm_start.h), so it
// costs a few iterations, not a new run. dP/dθ = (P(θ + h) − P(θ))/h per increment, at the
// increment's walls (punch position). Only φ0 moves D at fixed walls (D ∝ 1 − φ0): its path
// keeps the base's walls, and sensitivity_at turns the result into dP/dφ0 at fixed D.
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "ets/app/shared_bed.h"
#include "ets/io/case_spec.h"
#include "ets/io/results.h"
#include "ets/io/summary.h"
#include "ets/model/material.h"

namespace ets {

class RecordedPath;
class WarmStart;

/// The material parameters that can be differentiated, by their [material] key.
const std::vector<std::string>& sensitivity_parameters();
/// θ of `m` for a name of sensitivity_parameters(). Throws InputError ("--params") otherwise.
double material_parameter(const Material& m, const std::string& name);

/// The default relative step ε: h = ε·|θ| (h = ε when θ = 0, e.g. φ0 = 0). Forward differences
/// err by O(ε) (truncation) plus O(δ/ε), δ the relative accuracy of a converged pressure; at
/// the default tolerance 1e-6 both are ~1e-3 (docs/numerics.md, measured).
constexpr double kSensitivityEpsilon = 1e-3;

/// The perturbed case of θ: the step h (+ε|θ|, or −ε|θ| when θ + ε|θ| breaks a constraint of
/// the material, e.g. H̄ at κ/β: a backward difference) and the --set overrides that make it
/// (for φ0 also the target that keeps the base's walls). Throws InputError when neither θ + h
/// nor θ − h is valid.
struct Perturbation {
  double step = 0.0;
  std::vector<std::string> overrides;
};
Perturbation perturbation(const CaseSpec& base, const std::string& name, double epsilon);

struct PathSensitivity {
  std::vector<CurveRow> base;               ///< the base path's rows
  RunSummary base_summary;
  std::vector<std::string> names;           ///< θ
  std::vector<double> values, steps;        ///< θ and h
  /// dP/dθ (Pa per unit of θ) at each base row's walls; empty where the perturbed path has no
  /// row at the same walls (it stopped earlier).
  std::vector<std::vector<std::optional<double>>> dP;
  std::vector<RunSummary> perturbed;        ///< the perturbed runs' summaries
  double seconds_base = 0.0, seconds_perturbed = 0.0;  ///< wall time, s
};

/// Runs the base case `overrides` on the shared bed (warm-started from `base_start` when
/// given; its states are recorded into `base_record` when given), then the perturbed paths
/// (perturbation()), `jobs` at a time. Progress lines go to `progress`.
PathSensitivity path_sensitivity(const SharedBed& bed, const std::vector<std::string>& overrides,
                                 const std::vector<std::string>& names, double epsilon, int jobs,
                                 std::ostream& progress, const WarmStart* base_start = nullptr,
                                 RecordedPath* base_record = nullptr);

/// dP/dθ_j at fixed solid fraction D (what a fit to P(D) needs), linear in D between the base
/// rows that bracket it; for φ0, dP/dφ0|walls + P'(D)·D/(1 − φ0) with P'(D) the base curve's
/// central difference at the row. Empty outside the rows or where a bracketing value is empty.
std::optional<double> sensitivity_at(const PathSensitivity& s, int j, double D);

}  // namespace ets
