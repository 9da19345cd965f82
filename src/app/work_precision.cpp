#include "ets/app/work_precision.h"

#include "ets/app/curve_measures.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ets {

double curve_error(const std::vector<CurveRow>& run, const std::vector<CurveRow>& reference,
                   int* compared) {
  if (compared) *compared = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (reference.empty()) return nan;
  const double floor = kErrorPressureFloor * reference.back().upper_punch_pressure;
  double worst = nan;
  for (const CurveRow& row : run) {
    const std::optional<double> at = pressure_at(reference, row.solid_fraction);
    if (!at) continue;
    const double P_ref = *at;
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
