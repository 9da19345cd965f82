#pragma once
// The two measures of `ets bench work-precision`: the error of a compaction curve against a
// reference curve, and the Pareto front of (seconds, error) pairs.
#include <vector>

#include "ets/io/results.h"

namespace ets {

/// Rows whose reference pressure is below this fraction of the reference's final upper punch
/// pressure are not compared: relative errors of a pressure near zero measure the loose bed's
/// first contacts, not the solver.
constexpr double kErrorPressureFloor = 0.01;

/// The largest relative deviation |P − P_ref(D)| / P_ref(D) of the upper punch pressure over
/// the rows of `run`, with P_ref interpolated linearly in the solid fraction D between the
/// reference rows (sorted by D here), counting only rows inside the reference's range of D
/// where P_ref(D) ≥ kErrorPressureFloor · (the reference's final pressure). `compared`, when
/// given, receives the number of rows counted. Returns NaN when no row counts.
double curve_error(const std::vector<CurveRow>& run, const std::vector<CurveRow>& reference,
                   int* compared = nullptr);

struct WorkPoint {
  double seconds = 0.0;
  double error = 0.0;
};

/// Indices of the points no other point beats in both seconds and error (ties count as
/// beaten by the earlier index), sorted by increasing seconds and so by decreasing error.
/// Points with a non-finite value are left out.
std::vector<int> pareto_front(const std::vector<WorkPoint>& points);

}  // namespace ets
