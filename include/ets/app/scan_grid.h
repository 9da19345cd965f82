#pragma once
// The points of `ets scan`: the Cartesian product of --grid axes, their warm-start chains and
// the shards that split them (pure functions; docs/scans.md).
#include <string>
#include <vector>

namespace ets {

/// One --grid: a case key ("section.key") and its values.
struct GridAxis {
  std::string key;
  std::vector<double> values;
};

/// Parses "section.key=v1,v2,..." or "section.key=lo:hi:count" (count values, linear, lo and hi
/// included) or "section.key=lo:hi:count:log" (geometric; lo, hi > 0). Throws InputError (file
/// "--grid") naming the key and value: a missing '=', an empty or non-numeric value, a count
/// < 1 (a range of count 1 is lo alone), a log range not positive, a key of [particles],
/// [container] or [output] (fixed by the scan's shared bed and folder), or a key given twice
/// over `earlier`.
GridAxis parse_grid(const std::string& text, const std::vector<GridAxis>& earlier = {});

/// A point of the product. Index = i0 + n0·(i1 + n1·(i2 + …)) over the axes' value indices:
/// the first axis varies fastest. Points along the first axis form warm-start chains of
/// `chain_length` points (0: the whole axis): each point after a chain's first starts from the
/// one before it (the nearest computed neighbour); the first starts cold. Shorter chains run
/// more of a scan in parallel (a one-key scan is one chain) at the price of more cold starts.
struct ScanPoint {
  int index = 0;
  std::vector<double> values;  ///< one per axis
  int chain = 0;               ///< chains numbered by the index of their first point
  int link = 0;                ///< position in its chain
};
std::vector<ScanPoint> scan_points(const std::vector<GridAxis>& axes, int chain_length = 0);

/// --shard i/n: chains c with c mod n == i (0 <= i < n). A shard keeps whole chains, so every
/// point has the same warm start, and so the same bytes, however the scan is split.
struct Shard {
  int index = 0, count = 1;
};
/// Parses "i/n". Throws InputError (file "--shard") unless 0 <= i < n.
Shard parse_shard(const std::string& text);
bool in_shard(const ScanPoint& p, const Shard& s);

/// The TOML text of a value in a --set override: integral values as integers (so integer keys
/// such as loading.increments accept them), others with 17 significant digits (exact).
std::string toml_number(double v);

}  // namespace ets
