// Mean contact pressure of the ETS model, paper Eqs. 2–4 in the dimensionless form of
// ets-model.md §2: p = P̄/H̄ as a function of v = V/Vs, with r = H̄/κ.
//
// Preconditions (all functions): `m` has passed Material::validate(), so r > 0, α > 1, β > 1
// and 0 < v2 < v1.
#include "ets/model/pressure_law.h"

#include <cassert>
#include <cmath>

namespace ets {

PressureLimits pressure_limits(const Material& m) {
  const double r = m.hardness / m.bulk_modulus;
  const double v2 = 1.0 - m.beta * r;                   // Eq. 3
  const double v1 = v2 + m.alpha * (m.beta - 1.0) * r;  // Eq. 4, rewritten
  return {v1, v2};
}

double pressure_ratio(const Material& m, double v) {
  const PressureLimits lim = pressure_limits(m);
  if (v >= lim.v1) return 1.0;
  if (v <= lim.v2) return (1.0 - v) * m.bulk_modulus / m.hardness;
  const double t = (lim.v1 - v) / (lim.v1 - lim.v2);
  return 1.0 + (m.beta - 1.0) * std::pow(t, m.alpha);
}

double pressure_ratio_slope(const Material& m, double v) {
  const PressureLimits lim = pressure_limits(m);
  if (v >= lim.v1) return 0.0;
  if (v <= lim.v2) return -m.bulk_modulus / m.hardness;
  // d/dv of (β − 1) t^α with t = (v1 − v)/(v1 − v2). At v2 (t = 1) it equals −1/r, because
  // v1 − v2 = α(β − 1) r: the continuity condition behind Eq. 4.
  const double w = lim.v1 - lim.v2;
  const double t = (lim.v1 - v) / w;
  return -(m.beta - 1.0) * m.alpha / w * std::pow(t, m.alpha - 1.0);
}

double mean_pressure(const Material& m, double V, double Vs) {
  // A non-positive cell volume is a broken invariant of the caller (a degenerate tessellation
  // or an overlapping container), not a state the law can describe.
  assert(V > 0.0 && "mean_pressure: cell volume must be > 0");
  assert(Vs > 0.0 && "mean_pressure: solid volume must be > 0");
  return m.hardness * pressure_ratio(m, V / Vs);
}

}  // namespace ets
