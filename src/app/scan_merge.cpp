#include "ets/app/scan_merge.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <set>
#include <sstream>

#include "ets/app/scan_table.h"
#include "ets/error.h"
#include "ets/io/plot.h"
#include "ets/io/results.h"

namespace ets {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& dir, const std::string& name) {
  std::ifstream in(dir / name, std::ios::binary);
  if (!in) throw InputError(dir.string(), name, "(missing)", "a scan folder written by `ets scan`");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

constexpr const char* kShardKey = "\"shard\": \"";

/// scan.json without its shard line, and the shard it names.
std::string manifest_body(const fs::path& dir, const std::string& text, int& index, int& count) {
  std::string body;
  index = -1;
  for (const std::string& l : lines_of(text)) {
    const auto at = l.find(kShardKey);
    if (at == std::string::npos) {
      body += l + "\n";
      continue;
    }
    const std::string v = l.substr(at + std::string(kShardKey).size());
    if (std::sscanf(v.c_str(), "%d/%d", &index, &count) != 2)
      throw InputError(dir.string(), "scan.json", l, "a shard line \"shard\": \"i/n\"");
  }
  if (index < 0) throw InputError(dir.string(), "scan.json", "(no shard line)", "a scan.json written by `ets scan`");
  return body;
}

int manifest_points(const fs::path& dir, const std::string& body) {
  const auto at = body.find("\"points\": ");
  if (at == std::string::npos) throw InputError(dir.string(), "scan.json", "(no points)", "a scan.json written by `ets scan`");
  return std::atoi(body.c_str() + at + 10);
}

/// Data rows of a csv by their first field (the point index).
void collect_rows(const fs::path& dir, const std::string& name, std::string& header,
                  std::map<int, std::string>& rows) {
  const std::vector<std::string> lines = lines_of(read_all(dir, name));
  if (lines.empty()) throw InputError(dir.string(), name, "(empty)", "a header line");
  if (header.empty()) header = lines[0];
  if (lines[0] != header) throw InputError(dir.string(), name, lines[0], "the header of the other shards: " + header);
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const int point = std::atoi(lines[k].c_str());
    if (!rows.emplace(point, lines[k]).second)
      throw InputError(dir.string(), name, "point " + std::to_string(point), "each point in one shard only");
  }
}

}  // namespace

int merge_scans(const std::vector<std::string>& dirs, const std::string& out_dir, std::ostream& out) {
  if (dirs.empty()) throw InputError("scan-merge", "DIR", "(none)", "one or more shard folders");
  if (out_dir.empty()) throw InputError("scan-merge", "--out", "(missing)", "a folder for the merged scan");
  std::string body, bed, scan_header, costs_header;
  std::set<int> shards;
  int count = 0, points = 0;
  std::map<int, std::string> scan_rows, cost_rows;
  for (const std::string& d : dirs) {
    const fs::path dir(d);
    int i = 0, n = 0;
    const std::string b = manifest_body(dir, read_all(dir, "scan.json"), i, n);
    if (body.empty()) body = b, count = n, points = manifest_points(dir, b);
    if (b != body || n != count) throw InputError(d, "scan.json", "(differs)", "the scan.json of " + dirs[0] + " but for its shard line");
    if (!shards.insert(i).second) throw InputError(d, "scan.json", std::to_string(i) + "/" + std::to_string(n), "each shard once");
    const std::string bd = read_all(dir, "bed.csv");
    if (bed.empty()) bed = bd;
    if (bd != bed) throw InputError(d, "bed.csv", "(differs)", "the bed of " + dirs[0] + ": shards of one scan share their bed");
    collect_rows(dir, "scan.csv", scan_header, scan_rows);
    collect_rows(dir, "scan_costs.csv", costs_header, cost_rows);
  }
  for (int i = 0; i < count; ++i)
    if (!shards.count(i)) throw InputError("scan-merge", "--shard", std::to_string(i) + "/" + std::to_string(count), "missing: every shard of the scan is needed");
  for (int p = 0; p < points; ++p)
    if (!scan_rows.count(p)) throw InputError("scan-merge", "scan.csv", "point " + std::to_string(p), "missing from every shard");

  const fs::path root(out_dir);
  fs::create_directories(root / "curves");
  fs::create_directories(root / "logs");
  auto join = [](const std::string& header, const std::map<int, std::string>& rows) {
    std::string s = header + "\n";
    for (const auto& [p, line] : rows) s += line + "\n";
    return s;
  };
  for (const std::string& d : dirs)
    for (const char* sub : {"curves", "logs"})
      if (fs::exists(fs::path(d) / sub))
        fs::copy(fs::path(d) / sub, root / sub,
                 fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  write_file_atomic((root / "bed.csv").string(), bed);
  write_file_atomic((root / "bed.toml").string(), read_all(dirs[0], "bed.toml"));
  write_file_atomic((root / "scan.csv").string(), join(scan_header, scan_rows));
  write_file_atomic((root / "scan_costs.csv").string(), join(costs_header, cost_rows));
  write_file_atomic((root / "scan.json").string(), body.substr(0, body.rfind('}')) + "  " + kShardKey + "0/1\"\n}\n");

  // The scanned keys are the header's columns between "point" and "status".
  std::vector<std::string> keys;
  {
    std::istringstream h(scan_header);
    std::string f;
    std::getline(h, f, ',');
    while (std::getline(h, f, ',') && f != "status") keys.push_back(f);
  }
  std::string why;
  const bool drawn = !keys.empty() && plot_scan((root / "scan.csv").string(), keys[0],
                                                keys.size() > 1 ? keys[1] : "", scan_plot_column(join(scan_header, scan_rows)),
                                                (root / "scan.png").string(), &why);
  out << "scan-merge: " << dirs.size() << " shards, " << scan_rows.size() << " points into "
      << out_dir << (drawn ? " (scan.png drawn)" : "; scan.png not drawn: " + why) << "\n";
  return static_cast<int>(scan_rows.size());
}

}  // namespace ets
