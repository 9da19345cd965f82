#include "ets/app/bench_work_precision.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ostream>
#include <sstream>

#include "ets/app/run_case.h"
#include "ets/app/shared_bed.h"
#include "ets/app/work_precision.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "ets/io/plot.h"

namespace ets {
namespace {

namespace fs = std::filesystem;

// The error levels of the "fastest run per method" table.
constexpr double kErrorLevels[] = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

class Collector : public IncrementObserver {
 public:
  void on_increment(const CurveRow& row, const Bed&, const ParticleState&, const Container&) override {
    rows.push_back(row);
  }
  std::vector<CurveRow> rows;
};

struct Run {
  RunSummary summary;
  std::vector<CurveRow> rows;
};

// One run of the bed's case with the given solver settings; its files go to runs/NAME/ and its
// progress lines to runs/NAME.log.
Run run_one(const std::string& case_text, const fs::path& case_path, const fs::path& runs,
            const std::string& name, const std::vector<std::string>& overrides) {
  const CaseSpec spec = parse_case(case_text, case_path.string(), overrides);
  std::ofstream log(runs / (name + ".log"));
  Collector collector;
  Run r;
  r.summary = run_case(spec, (runs / name).string(), log, &collector);
  r.rows = std::move(collector.rows);
  return r;
}

std::vector<std::string> solver_overrides(const std::string& method, double tolerance,
                                          const std::string& stagger, int increments,
                                          double max_seconds) {
  return {"solver.method=\"" + method + "\"", "solver.tolerance=" + num(tolerance),
          "solver.stagger=\"" + stagger + "\"", "loading.increments=" + std::to_string(increments),
          "solver.max_seconds=" + num(max_seconds), "output.vtk_every=0"};
}

std::string csv(const std::vector<WorkPrecisionRow>& rows) {
  std::ostringstream os;
  os.precision(10);
  os << "method,tolerance,stagger,increments,status,increments_done,final_solid_fraction,seconds,"
        "evaluations,hessians,error,compared_rows\n";
  for (const WorkPrecisionRow& r : rows) {
    os << r.method << ',' << r.tolerance << ',' << r.stagger << ',' << r.increments << ','
       << r.status << ',' << r.increments_done << ',' << r.final_solid_fraction << ','
       << r.seconds << ',' << r.evaluations << ',' << r.hessians << ',';
    if (std::isfinite(r.error)) os << r.error;  // empty: no row could be compared
    os << ',' << r.compared << '\n';
  }
  return os.str();
}

}  // namespace

void WorkPrecisionOptions::validate() const {
  auto bad = [](const std::string& key, const std::string& value, const std::string& valid) {
    throw InputError("bench work-precision", key, value, valid);
  };
  if (methods.empty()) bad("--methods", "(empty)", "one or more of fire, lbfgs, newton, auto");
  for (const std::string& m : methods)
    if (m != "fire" && m != "lbfgs" && m != "newton" && m != "auto")
      bad("--methods", m, "one of fire, lbfgs, newton, auto");
  if (tolerances.empty()) bad("--tolerances", "(empty)", "one or more residual ratios in (0, 1)");
  for (double t : tolerances)
    if (!(t > 0.0 && t < 1.0)) bad("--tolerances", num(t), "a residual ratio in (0, 1)");
  if (staggers.empty()) bad("--staggers", "(empty)", "one or more of lagged, converged");
  for (const std::string& s : staggers)
    if (s != "lagged" && s != "converged") bad("--staggers", s, "lagged or converged");
  if (increments.empty()) bad("--increments", "(empty)", "one or more integers >= 1");
  for (int n : increments)
    if (n < 1) bad("--increments", std::to_string(n), "an integer >= 1");
  if (!(reference_tolerance > 0.0 && reference_tolerance < 1.0))
    bad("--reference-tolerance", num(reference_tolerance), "a residual ratio in (0, 1)");
  if (reference_factor < 1) bad("--reference-factor", std::to_string(reference_factor), "an integer >= 1");
  if (!(max_seconds > 0.0)) bad("--max-seconds", num(max_seconds), "a time in s, > 0");
  if (out_dir.empty()) bad("--out", "(missing)", "a folder for the runs and work_precision.csv");
}

WorkPrecisionReport run_work_precision(const WorkPrecisionOptions& o, std::ostream& out) {
  o.validate();
  const CaseSpec base = read_case(o.case_path, o.sets);  // bad input fails before any run

  // One bed for every run: fill (or read) it once and hand it to each run as a particle file.
  const fs::path root(o.out_dir), runs = root / "runs";
  fs::create_directories(runs);
  const SharedBed bed = write_shared_bed(base, o.out_dir, &out);
  const std::string& bed_text = bed.case_text;
  const fs::path bed_case(bed.case_path);
  out << "work-precision: " << o.case_path << ", " << bed.particles << " granules";
  if (bed.fill_seconds) out << " (filled and settled in " << num(*bed.fill_seconds) << " s)";
  out << "; bed in " << (root / "bed.csv").string() << "\n" << std::flush;

  WorkPrecisionReport report;
  const int ref_increments = o.reference_factor * *std::max_element(o.increments.begin(), o.increments.end());
  const Run ref = run_one(bed_text, bed_case, runs, "reference",
                          solver_overrides("newton", o.reference_tolerance, "converged",
                                           ref_increments, o.max_seconds));
  report.reference_status = ref.summary.status;
  out << "reference (newton, tolerance " << num(o.reference_tolerance) << ", converged, "
      << ref_increments << " increments): " << ref.summary.status << ", " << ref.rows.size()
      << " increments to D = " << (ref.rows.empty() ? 0.0 : ref.rows.back().solid_fraction)
      << ", " << num(ref.summary.seconds.total) << " s";
  if (ref.summary.status != "converged")
    out << "\n  the reference stopped (" << ref.summary.message
        << "): errors are taken up to its last increment only";
  out << "\n" << std::flush;
  if (ref.rows.empty()) throw std::runtime_error("the reference run converged no increment: " + ref.summary.message);

  for (const std::string& method : o.methods)
    for (double tol : o.tolerances)
      for (const std::string& stagger : o.staggers)
        for (int n : o.increments) {
          WorkPrecisionRow row;
          row.method = method;
          row.tolerance = tol;
          row.stagger = stagger;
          row.increments = n;
          const std::string name = method + "_" + num(tol) + "_" + stagger + "_" + std::to_string(n);
          const Run r = run_one(bed_text, bed_case, runs, name,
                                solver_overrides(method, tol, stagger, n, o.max_seconds));
          row.status = r.summary.status;
          row.increments_done = r.summary.increments_done;
          row.final_solid_fraction = r.rows.empty() ? 0.0 : r.rows.back().solid_fraction;
          row.seconds = r.summary.seconds.total;
          row.evaluations = r.summary.evaluations;
          row.hessians = r.summary.hessians;
          row.error = curve_error(r.rows, ref.rows, &row.compared);
          out << name << ": " << row.status << ", " << num(row.seconds) << " s, "
              << row.evaluations << " evaluations, error " << num(row.error) << " over "
              << row.compared << " rows" << (row.status == "converged" ? "" : "  (" + r.summary.message + ")")
              << "\n" << std::flush;
          report.rows.push_back(row);
        }

  write_file_atomic((root / "work_precision.csv").string(), csv(report.rows));

  std::vector<WorkPoint> points;
  for (const WorkPrecisionRow& r : report.rows)
    points.push_back({r.seconds, r.status == "converged" ? r.error : std::numeric_limits<double>::quiet_NaN()});
  report.front = pareto_front(points);
  out << "Pareto front (completed runs; the fastest for each error level):\n";
  for (int i : report.front) {
    const WorkPrecisionRow& r = report.rows[i];
    out << "  error " << num(r.error) << "  " << num(r.seconds) << " s  " << r.method << ", tolerance "
        << num(r.tolerance) << ", " << r.stagger << ", " << r.increments << " increments\n";
  }
  out << "fastest completed run per method at error <= level (s):\n  level";
  for (const std::string& m : o.methods) out << "  " << m;
  out << "\n";
  for (double level : kErrorLevels) {
    out << "  " << num(level);
    for (const std::string& m : o.methods) {
      double best = std::numeric_limits<double>::infinity();
      for (const WorkPrecisionRow& r : report.rows)
        if (r.method == m && r.status == "converged" && r.error <= level) best = std::min(best, r.seconds);
      out << "  " << (std::isfinite(best) ? num(best) : std::string("-"));
    }
    out << "\n";
  }
  std::string why;
  if (plot_work_precision((root / "work_precision.csv").string(), o.methods,
                          (root / "work_precision.png").string(), &why))
    out << "wrote " << (root / "work_precision.csv").string() << " and work_precision.png\n";
  else
    out << "wrote " << (root / "work_precision.csv").string() << "; no plot: " << why << "\n";
  return report;
}

}  // namespace ets
