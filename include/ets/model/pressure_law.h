#pragma once
// Mean contact pressure P̄(V) of the extended truncated-sphere model (paper Eqs. 2–4,
// ets-model.md §2). Pure functions of the material and the volumes.
#include "ets/model/material.h"

namespace ets {

/// Dimensionless limits of the pressure law, v = V/Vs.
struct PressureLimits {
  double v1;  ///< upper limit of the interpolation: v1 = v2 + α(β − 1)·H/κ
  double v2;  ///< lower limit: v2 = 1 − β·H/κ
};
PressureLimits pressure_limits(const Material& m);

/// p = P̄/H̄ as a function of v = V/Vs (piecewise: 1, interpolation, (1 − v)/r).
double pressure_ratio(const Material& m, double v);
/// dp/dv, continuous at v1 and v2.
double pressure_ratio_slope(const Material& m, double v);

/// P̄ (Pa) for a cell volume V (m³) and pressure-law solid volume Vs (m³).
/// V <= 0 is a broken invariant of the caller (asserted), never clamped.
double mean_pressure(const Material& m, double V, double Vs);

}  // namespace ets
