#pragma once
// The files of a scan (docs/scans.md): scan.csv (one row per point, the same bytes on every
// machine and however the scan was sharded), scan_costs.csv (wall time: not reproducible, so
// kept out of scan.csv) and scan.json (what was scanned; shards differ only in its shard line).
#include <optional>
#include <string>
#include <vector>

#include "ets/app/scan_grid.h"
#include "ets/io/results.h"

namespace ets {

/// The solid fractions at which scan.csv gives the upper punch pressure (columns P_upper_0.70 …).
constexpr double kScanSolidFractions[] = {0.70, 0.75, 0.80, 0.85, 0.90};
/// The column scan.png shows: P_upper_0.85, or when no point reached D = 0.85, the highest of
/// the P_upper_* columns that has a value (from scan.csv's text, so scan-merge chooses alike).
constexpr const char* kScanPlotColumn = "P_upper_0.85";
std::string scan_plot_column(const std::string& scan_csv_text);

struct ScanRow {
  int point = 0;
  std::vector<double> values;              ///< one per axis
  std::string status;                      ///< "converged", "stopped" or "error"
  std::string message;                     ///< why, when not converged
  std::vector<std::optional<double>> pressure;  ///< at kScanSolidFractions, Pa (where reached)
  std::optional<double> heckel_yield_pressure;  ///< Pa (curve_measures.h)
  std::optional<CurveRow> final;           ///< the last converged increment
  int increments = 0;
  int iterations = 0;                      ///< minimiser iterations of the converged increments
  int evaluations = 0;                     ///< potential evaluations, every attempt
  int warm_starts = 0;                     ///< increments started from the chain's previous point
  double seconds = 0.0;                    ///< wall time (scan_costs.csv only)
};

/// Fills the measured columns of `row` from a point's curve.
void measure_curve(const std::vector<CurveRow>& rows, ScanRow& row);

/// scan.csv: point, the axis keys, status, P_upper_0.70 … P_upper_0.90, heckel_yield_pressure,
/// final_solid_fraction, final_upper_punch_pressure, final_die_wall_pressure,
/// final_residual_ratio, increments, iterations, evaluations, warm_starts, message. Rows by point index;
/// empty fields where a value is absent; numbers with 12 significant digits.
std::string scan_csv(const std::vector<GridAxis>& axes, std::vector<ScanRow> rows);
/// scan_costs.csv: point, seconds.
std::string scan_costs_csv(std::vector<ScanRow> rows);
/// scan.json: case, sets, axes, points, chains, chain_length, shard "i/n" on a line of its own.
std::string scan_manifest(const std::string& case_path, const std::vector<std::string>& sets,
                          const std::vector<GridAxis>& axes, int points, int chains,
                          int chain_length, const Shard& shard);

}  // namespace ets
