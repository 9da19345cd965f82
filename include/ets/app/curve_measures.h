#pragma once
// Measures of a compaction curve (pure functions of its rows): the upper punch pressure at a
// solid fraction, and the Heckel yield pressure.
#include <optional>
#include <vector>

#include "ets/io/results.h"

namespace ets {

/// The upper punch pressure (Pa) at solid fraction D, linear in D between the two rows that
/// bracket it (rows in any order; sorted by D here). Empty outside the rows' range of D.
std::optional<double> pressure_at(const std::vector<CurveRow>& rows, double D);

/// The Heckel plot's linear part: rows whose upper punch pressure lies in
/// [kHeckelLow, kHeckelHigh] × the curve's largest upper punch pressure. Below, the loose bed
/// rearranges (the plot curves up); above, the approach to D → 1 bends it.
constexpr double kHeckelLow = 0.2;
constexpr double kHeckelHigh = 0.8;
/// Fewest rows the line is fitted to.
constexpr int kHeckelMinRows = 3;

struct HeckelFit {
  double yield_pressure = 0.0;  ///< Py = 1/K, Pa, of ln(1/(1 − D)) = K·P + A
  double intercept = 0.0;       ///< A
  double r_squared = 0.0;       ///< of the fit over its rows
  int rows = 0;                 ///< rows in the linear part
};

/// Least-squares line through (P_upper, ln(1/(1 − D))) over the linear part. Empty when fewer
/// than kHeckelMinRows rows lie in it or the slope is not positive.
std::optional<HeckelFit> heckel_fit(const std::vector<CurveRow>& rows);

}  // namespace ets
