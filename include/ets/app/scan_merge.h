#pragma once
// `ets scan-merge DIR... --out MERGED`: joins the shard folders of one scan into the folder an
// unsharded run would have written (scan.csv, scan_costs.csv, scan.json, curves/, logs/,
// bed.csv, bed.toml and a new scan.png); scan.csv, scan.json and curves/ are then byte for byte
// those of the unsharded run.
#include <iosfwd>
#include <string>
#include <vector>

namespace ets {

/// Throws InputError (file: the folder, key: the file in it) when a folder is not a scan, the
/// shards are of different scans (their scan.json differ beyond the shard line, or their
/// bed.csv differ), a shard is missing or given twice, or a point is missing or duplicated.
/// Returns the number of points merged.
int merge_scans(const std::vector<std::string>& dirs, const std::string& out_dir, std::ostream& out);

}  // namespace ets
