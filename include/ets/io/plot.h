#pragma once
// The plots, drawn by gnuplot: curve.png of a run, work_precision.png of the benchmark, scan.png
// and fit.png. A missing plot never fails a run.
#include <string>
#include <vector>

namespace ets {

/// Draws two panels from `curve_csv_path` (columns found by header name): upper punch and
/// die-wall pressure (MPa) against solid fraction, and the Heckel plot ln(1/(1 − D)) against
/// upper punch pressure (MPa). Uses gnuplot's pngcairo terminal, or png when pngcairo is not
/// built in; writes a temporary file beside `png_path` and renames it into place. Returns false
/// and sets *error (when error is not null) to the reason when the csv cannot be read, gnuplot
/// is not installed or fails; never throws.
bool plot_curve(const std::string& curve_csv_path, const std::string& png_path,
                std::string* error);

/// work_precision.png from work_precision.csv (columns method, stagger, seconds, error found by
/// header name): wall time against error, log-log, one series per method and stagger (filled
/// points: converged stagger). Same failure behaviour as plot_curve.
bool plot_work_precision(const std::string& csv_path, const std::vector<std::string>& methods,
                         const std::string& png_path, std::string* error);

/// scan.png from scan.csv: the column `value` (MPa on the plot; it holds Pa) over the columns
/// `x_key` and, when `y_key` is not empty, `y_key`: a heat map of filled squares coloured by
/// value, or with one key a line. An axis whose values are positive and span a factor ≥ 10 is
/// drawn in log scale. Rows with an empty value are left out. Same failure behaviour as
/// plot_curve.
bool plot_scan(const std::string& csv_path, const std::string& x_key, const std::string& y_key,
               const std::string& value, const std::string& png_path, std::string* error);

/// fit.png: the measured points (`data_csv`: columns solid_fraction, pressure) and the fitted
/// curve (`curve_csv_path`: a curve.csv), upper punch pressure (MPa) against solid fraction.
bool plot_fit(const std::string& data_csv, const std::string& curve_csv_path,
              const std::string& png_path, std::string* error);

}  // namespace ets
