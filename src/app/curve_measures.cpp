#include "ets/app/curve_measures.h"

#include <algorithm>
#include <cmath>

namespace ets {

std::optional<double> pressure_at(const std::vector<CurveRow>& rows, double D) {
  if (rows.empty()) return std::nullopt;
  auto by_D = [](const CurveRow& a, const CurveRow& b) { return a.solid_fraction < b.solid_fraction; };
  // A displacement-controlled curve is already in order: only another one is copied and sorted
  // (callers ask once per row of another curve or per measured point).
  std::vector<CurveRow> sorted;
  if (!std::is_sorted(rows.begin(), rows.end(), by_D)) {
    sorted = rows;
    std::stable_sort(sorted.begin(), sorted.end(), by_D);
  }
  const std::vector<CurveRow>& r = sorted.empty() ? rows : sorted;
  if (!(D >= r.front().solid_fraction && D <= r.back().solid_fraction)) return std::nullopt;
  const auto hi = std::lower_bound(r.begin(), r.end(), D, [](const CurveRow& row, double d) {
    return row.solid_fraction < d;
  });
  if (hi == r.begin() || !(hi->solid_fraction > D)) return hi->upper_punch_pressure;
  const CurveRow& lo = *(hi - 1);
  const double t = (D - lo.solid_fraction) / (hi->solid_fraction - lo.solid_fraction);
  return lo.upper_punch_pressure + t * (hi->upper_punch_pressure - lo.upper_punch_pressure);
}

std::optional<HeckelFit> heckel_fit(const std::vector<CurveRow>& rows) {
  double P_max = 0.0;
  for (const CurveRow& r : rows) P_max = std::max(P_max, r.upper_punch_pressure);
  if (!(P_max > 0.0)) return std::nullopt;
  std::vector<double> P, y;
  for (const CurveRow& r : rows)
    if (r.upper_punch_pressure >= kHeckelLow * P_max && r.upper_punch_pressure <= kHeckelHigh * P_max &&
        r.solid_fraction < 1.0) {
      P.push_back(r.upper_punch_pressure);
      y.push_back(std::log(1.0 / (1.0 - r.solid_fraction)));
    }
  const int n = static_cast<int>(P.size());
  if (n < kHeckelMinRows) return std::nullopt;
  double mP = 0.0, my = 0.0;
  for (int i = 0; i < n; ++i) mP += P[i] / n, my += y[i] / n;
  double sPP = 0.0, sPy = 0.0, syy = 0.0;
  for (int i = 0; i < n; ++i) {
    sPP += (P[i] - mP) * (P[i] - mP);
    sPy += (P[i] - mP) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sPP > 0.0)) return std::nullopt;
  const double K = sPy / sPP;
  if (!(K > 0.0)) return std::nullopt;
  HeckelFit fit;
  fit.yield_pressure = 1.0 / K;
  fit.intercept = my - K * mP;
  fit.r_squared = syy > 0.0 ? sPy * sPy / (sPP * syy) : 1.0;
  fit.rows = n;
  return fit;
}

}  // namespace ets
