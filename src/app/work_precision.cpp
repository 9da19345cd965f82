#include "ets/app/work_precision.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ets {

double curve_error(const std::vector<CurveRow>& run, const std::vector<CurveRow>& reference,
                   int* compared) {
  if (compared) *compared = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (reference.empty()) return nan;
  std::vector<CurveRow> ref = reference;
  std::stable_sort(ref.begin(), ref.end(), [](const CurveRow& a, const CurveRow& b) {
    return a.solid_fraction < b.solid_fraction;
  });
  const double floor = kErrorPressureFloor * reference.back().upper_punch_pressure;
  double worst = nan;
  for (const CurveRow& row : run) {
    const double D = row.solid_fraction;
    if (!(D >= ref.front().solid_fraction && D <= ref.back().solid_fraction)) continue;
    const auto hi = std::lower_bound(ref.begin(), ref.end(), D, [](const CurveRow& r, double d) {
      return r.solid_fraction < d;
    });
    double P_ref = hi->upper_punch_pressure;
    if (hi != ref.begin() && hi->solid_fraction > D) {
      const CurveRow& lo = *(hi - 1);
      const double t = (D - lo.solid_fraction) / (hi->solid_fraction - lo.solid_fraction);
      P_ref = lo.upper_punch_pressure + t * (hi->upper_punch_pressure - lo.upper_punch_pressure);
    }
    if (!(P_ref >= floor) || !(P_ref > 0.0)) continue;
    const double e = std::abs(row.upper_punch_pressure - P_ref) / P_ref;
    if (compared) ++*compared;
    worst = std::isnan(worst) ? e : std::max(worst, e);
  }
  return worst;
}

std::vector<int> pareto_front(const std::vector<WorkPoint>& points) {
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(points.size()); ++i)
    if (std::isfinite(points[i].seconds) && std::isfinite(points[i].error)) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (points[a].seconds != points[b].seconds) return points[a].seconds < points[b].seconds;
    return points[a].error < points[b].error;
  });
  std::vector<int> front;
  double best = std::numeric_limits<double>::infinity();
  for (int i : order)
    if (points[i].error < best) {
      front.push_back(i);
      best = points[i].error;
    }
  return front;
}

}  // namespace ets
