#pragma once
// `ets scan CASE.toml --grid section.key=values ... [--shard i/n] [--jobs J] --out DIR`: one
// compaction per point of the grid's Cartesian product, all on one bed, warm-started along
// chains, in parallel over the local cores (docs/scans.md).
#include <iosfwd>
#include <string>
#include <vector>

#include "ets/app/scan_table.h"

namespace ets {

struct ScanOptions {
  std::string case_path;
  std::vector<std::string> sets;   ///< --set section.key=value, as for `ets run`
  std::vector<std::string> grids;  ///< --grid texts (scan_grid.h), one or more
  std::string shard = "0/1";       ///< --shard i/n
  std::string out_dir;             ///< --out, required
  int jobs = 0;                    ///< points run at once (0: the machine's cores)
  bool warm_start = true;          ///< --cold: every point from the predictor alone (to measure)
  int chain_length = 0;            ///< --chain-length: points per warm-start chain (0: the first grid)
  /// Throws InputError naming the option.
  void validate() const;
};

struct ScanReport {
  std::vector<ScanRow> rows;  ///< the points of this shard, by index
  int converged = 0;
};

/// Validates every point (each grid value against the case's ranges and the material's
/// constraints) before any simulation; then fills the bed once (DIR/bed.csv, bed.toml), runs
/// the shard's chains on `jobs` threads and writes DIR/scan.csv, scan_costs.csv, scan.json,
/// curves/NNNN/curve.csv, logs/NNNN.log and scan.png. scan.csv is rewritten after every point,
/// so a long scan can be watched. A point that does not converge is a row with its status;
/// the scan goes on. One progress line per point goes to `out`.
ScanReport run_scan(const ScanOptions& options, std::ostream& out);

}  // namespace ets
