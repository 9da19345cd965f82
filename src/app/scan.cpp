#include "ets/app/scan.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <ostream>
#include <thread>

#include "ets/app/run_case.h"
#include "ets/app/shared_bed.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "ets/io/plot.h"
#include "ets/parallel.h"
#include "ets/protocol/warm_start.h"

namespace ets {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> point_overrides(const std::vector<std::string>& sets,
                                         const std::vector<GridAxis>& axes, const ScanPoint& p) {
  std::vector<std::string> o = sets;
  for (std::size_t k = 0; k < axes.size(); ++k) o.push_back(axes[k].key + "=" + toml_number(p.values[k]));
  return o;
}

std::string point_name(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", index);
  return buf;
}

std::string describe(const std::vector<GridAxis>& axes, const ScanPoint& p) {
  std::string s;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    char v[32];
    std::snprintf(v, sizeof v, "%.6g", p.values[k]);
    s += (k ? ", " : "") + axes[k].key + " = " + v;
  }
  return s;
}

/// One point: its case on the shared bed, started from `parent`'s states where the walls agree;
/// its converged states go to `record`.
ScanRow run_point(const SharedBed& bed, const std::vector<std::string>& overrides,
                  const ScanPoint& p, const RecordedPath* parent, RecordedPath& record,
                  const fs::path& root, std::vector<CurveRow>& rows) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanRow row;
  row.point = p.index;
  row.values = p.values;
  try {
    const CaseSpec spec = parse_case(bed.case_text, bed.case_path, overrides);
    std::ofstream log(root / "logs" / (point_name(p.index) + ".log"));
    CaseResult r = compact_case(spec, make_initial_bed(spec), log, &record, parent);
    rows = std::move(r.rows);
    row.status = r.summary.status;
    if (row.status != "converged") row.message = r.summary.message;
    row.increments = r.summary.increments_done;
    row.evaluations = r.summary.evaluations;
    row.warm_starts = r.summary.warm_starts;
    measure_curve(rows, row);
  } catch (const std::exception& e) {
    row.status = "error";
    row.message = e.what();
  }
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return row;
}

}  // namespace

void ScanOptions::validate() const {
  if (grids.empty()) throw InputError("scan", "--grid", "(missing)", "one or more --grid section.key=values");
  if (out_dir.empty()) throw InputError("scan", "--out", "(missing)", "a folder for the scan");
  if (jobs < 0) throw InputError("scan", "--jobs", std::to_string(jobs), "an integer >= 0 (0: all cores)");
  if (chain_length < 0) throw InputError("scan", "--chain-length", std::to_string(chain_length), "an integer >= 0 (0: the whole first grid)");
  parse_shard(shard);
}

ScanReport run_scan(const ScanOptions& o, std::ostream& out) {
  o.validate();
  std::vector<GridAxis> axes;
  for (const std::string& g : o.grids) axes.push_back(parse_grid(g, axes));
  const Shard shard = parse_shard(o.shard);
  const CaseSpec base = read_case(o.case_path, o.sets);
  const std::vector<ScanPoint> points = scan_points(axes, o.chain_length);
  // Every point is checked before the bed is filled: a bad value anywhere stops the scan here.
  for (const ScanPoint& p : points) {
    try {
      parse_case(base.text, base.path, point_overrides({}, axes, p));
    } catch (const InputError& e) {
      throw InputError(e.file(), e.key(), e.value(), e.valid() + " (scan point " +
                                                         std::to_string(p.index) + ": " +
                                                         describe(axes, p) + ")");
    }
  }
  const int chains = points.back().chain + 1;
  std::vector<std::vector<ScanPoint>> mine;  // this shard's chains, each in warm-start order
  for (const ScanPoint& p : points)
    if (in_shard(p, shard)) {
      if (mine.empty() || mine.back().front().chain != p.chain) mine.emplace_back();
      mine.back().push_back(p);
    }
  int in_mine = 0;
  for (const auto& c : mine) in_mine += static_cast<int>(c.size());

  const fs::path root(o.out_dir);
  fs::create_directories(root / "curves");
  fs::create_directories(root / "logs");
  const SharedBed bed = write_shared_bed(base, o.out_dir, &out);
  const int jobs = std::max(1, std::min<int>(static_cast<int>(mine.size()),
                                            jobs_or_cores(o.jobs)));
  out << "scan: " << o.case_path << ", " << points.size() << " points in " << chains
      << (o.warm_start ? " warm-start" : " (cold)") << " chains along " << axes[0].key << "; shard " << o.shard << ": " << in_mine
      << " points, " << jobs << " at once; " << bed.particles << " granules";
  if (bed.fill_seconds) out << " (filled in " << *bed.fill_seconds << " s)";
  out << "\n" << std::flush;
  write_file_atomic((root / "scan.json").string(),
                    scan_manifest(o.case_path, o.sets, axes, static_cast<int>(points.size()), chains, o.chain_length, shard));

  write_file_atomic((root / "scan.csv").string(), scan_csv(axes, {}));
  ScanReport report;
  std::mutex mutex;
  std::atomic<int> next{0};
  // The cores are shared between the chains run at once and the OpenMP kernels of each.
  const int all_threads = thread_count(), inner = std::max(1, all_threads / jobs);
  auto worker = [&] {
    set_thread_count(inner);
    for (int c; (c = next++) < static_cast<int>(mine.size());) {
      RecordedPath parent;  // only the chain's previous point is kept
      for (std::size_t k = 0; k < mine[c].size(); ++k) {
        const ScanPoint& p = mine[c][k];
        RecordedPath record;
        std::vector<CurveRow> rows;
        // bed.toml already holds the --set values: a point overrides its grid keys only.
        ScanRow row = run_point(bed, point_overrides({}, axes, p), p, k && o.warm_start ? &parent : nullptr,
                                record, root, rows);
        const fs::path curve_dir = root / "curves" / point_name(p.index);
        fs::create_directories(curve_dir);
        write_file_atomic((curve_dir / "curve.csv").string(), curve_csv(rows, false));
        parent = std::move(record);
        std::lock_guard<std::mutex> lock(mutex);
        report.rows.push_back(row);
        if (row.status == "converged") ++report.converged;
        write_file_atomic((root / "scan.csv").string(), scan_csv(axes, report.rows));
        write_file_atomic((root / "scan_costs.csv").string(), scan_costs_csv(report.rows));
        char line[160];
        std::snprintf(line, sizeof line, "scan: [%zu/%d] point %d: %s, D = %.4f, %d evaluations, "
                      "%d of %d increments warm-started, %.2f s",
                      report.rows.size(), in_mine, p.index, row.status.c_str(),
                      row.final ? row.final->solid_fraction : 0.0, row.evaluations,
                      row.warm_starts, row.increments, row.seconds);
        out << line << " (" << describe(axes, p) << ")"
            << (row.message.empty() ? "" : ": " + row.message) << "\n" << std::flush;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < jobs; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  set_thread_count(all_threads);

  std::sort(report.rows.begin(), report.rows.end(),
            [](const ScanRow& a, const ScanRow& b) { return a.point < b.point; });
  std::string why;
  if (plot_scan((root / "scan.csv").string(), axes[0].key, axes.size() > 1 ? axes[1].key : "",
                scan_plot_column(scan_csv(axes, report.rows)), (root / "scan.png").string(), &why))
    out << "wrote " << (root / "scan.csv").string() << " and scan.png\n";
  else
    out << "wrote " << (root / "scan.csv").string() << "; scan.png not drawn: " << why << "\n";
  return report;
}

}  // namespace ets
