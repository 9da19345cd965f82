#include "ets/app/bench_skips.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>

#include "ets/app/schedule_prefix.h"
#include "ets/app/run_case.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "ets/number_text.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/state_update.h"

namespace ets {
namespace {

struct Skip {
  const char* key;
  const char* toggle;  // the --set that switches it away from its default
  bool on_by_default;
};

// Every skip of [solver] switched alone against the defaults: those on by default off, the
// linearised volumes (off by default: docs/numerics.md) on.
constexpr Skip kSkips[] = {
    {"neighbor_skin", "solver.neighbor_skin=0", true},
    {"cap_fast_path", "solver.cap_fast_path=false", true},
    {"reuse_factorization", "solver.reuse_factorization=false", true},
    {"local_cells", "solver.local_cells=false", true},
    {"cell_topology", "solver.cell_topology=false", true},
    {"reuse_preconditioner", "solver.reuse_preconditioner=false", true},
    {"linearised_volumes", "solver.linearised_volumes=true", false},
};

// max_k |a_k − b_k| over the largest |a_k|: a difference at first contact, where the pressures
// are near zero, counts against the curve's scale, not its own.
double largest_difference(const std::vector<CurveRow>& a, const std::vector<CurveRow>& b,
                          double CurveRow::*pressure) {
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    worst = std::max(worst, std::abs(a[k].*pressure - b[k].*pressure));
    scale = std::max(scale, std::abs(a[k].*pressure));
  }
  return scale > 0.0 ? worst / scale : worst;
}

std::string label(const SkipsRow& row) {
  if (row.skip == "none") return "defaults";
  if (row.skip == "roundoff") return "defaults, bed moved 1e-12 R0";
  return (row.off ? "off: " : "on: ") + row.skip;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

void SkipsOptions::validate() const {
  auto bad = [](const std::string& key, const std::string& value, const std::string& valid) {
    throw InputError("bench skips", key, value, valid);
  };
  if (increments < 1) bad("--increments", std::to_string(increments), "an integer >= 1");
  if (repeats < 1) bad("--repeats", std::to_string(repeats), "an integer >= 1");
  if (!(max_seconds > 0.0)) bad("--max-seconds", format_g(max_seconds, kTableDigits), "a time in s, > 0");
}

SkipsReport run_skips_bench(const SkipsOptions& o, std::ostream& out) {
  o.validate();
  const CaseSpec base = read_case(o.case_path, o.sets);  // bad input fails before any run
  require_schedule_prefix(base, "bench skips", o.increments);

  const InitialBed initial = make_initial_bed(base);
  double Vtrue = 0.0;
  for (double R0 : initial.bed.R0) Vtrue += base.material.true_solid_volume(initial_volume(R0));
  const double D0 = Vtrue / initial.container.volume();
  const double D_goal = solid_fraction_after(D0, base.loading.target_solid_fraction, o.increments,
                                             base.loading.increments);
  out << "skips (ratio: seconds of the row over the defaults'): " << o.case_path << ", "
      << initial.bed.size() << " granules, D0 = " << D0 << ", "
      << o.increments << " increments to D = " << D_goal << ", " << o.repeats
      << " repeats per configuration (median seconds)\n" << std::flush;

  std::vector<std::string> common = o.sets;
  common.push_back("loading.increments=" + std::to_string(o.increments));
  common.push_back("loading.target_solid_fraction=" + format_g(D_goal, kTableDigits));
  common.push_back("solver.max_seconds=" + format_g(o.max_seconds, kTableDigits));

  SkipsReport report;
  auto row = [](std::string skip, std::string setting, bool off) {
    SkipsRow r;
    r.skip = std::move(skip);
    r.setting = std::move(setting);
    r.off = off;
    return r;
  };
  report.rows.push_back(row("none", "", false));
  for (const Skip& s : kSkips) report.rows.push_back(row(s.key, s.toggle, s.on_by_default));
  report.rows.push_back(row("roundoff", "", false));
  InitialBed shifted = initial;  // x_i + kRoundoffShift·R0_i·(±1, ±1, ±1), a fixed pattern
  for (int i = 0; i < shifted.bed.size(); ++i)
    for (int a = 0; a < 3; ++a)
      shifted.bed.x[i][a] += ((i + a) % 2 ? 1.0 : -1.0) * kRoundoffShift * shifted.bed.R0[i];
  std::vector<std::vector<double>> seconds(report.rows.size());
  std::vector<std::vector<CurveRow>> curves(report.rows.size());
  for (int repeat = 0; repeat < o.repeats; ++repeat)
    for (std::size_t c = 0; c < report.rows.size(); ++c) {
      SkipsRow& row = report.rows[c];
      std::vector<std::string> sets = common;
      if (!row.setting.empty()) sets.push_back(row.setting);
      std::ostringstream log;
      const CaseResult r =
          compact_case(read_case(o.case_path, sets), row.skip == "roundoff" ? shifted : initial, log);
      const RunSummary& s = r.summary;
      seconds[c].push_back(s.seconds.tessellation + s.seconds.geometry + s.seconds.minimisation);
      out << "  repeat " << repeat + 1 << "/" << o.repeats << "  " << label(row) << ": " << s.status
          << ", " << seconds[c].back() << " s\n" << std::flush;
      if (repeat > 0) continue;
      row.status = s.status;
      row.increments_done = s.increments_done;
      row.evaluations = s.evaluations;
      row.hessians = s.hessians;
      row.neighbor_builds = s.neighbor_builds;
      row.symbolic_analyses = s.symbolic_analyses;
      row.newton_steps = s.consistent_newton_steps;
      row.newton_factorizations = s.consistent_newton_factorizations;
      row.cells_skipped = s.cells_skipped;
      row.cells_exact = s.cells_exact;
      row.tessellations = s.tessellations;
      row.local_updates = s.local_updates;
      row.cells_rebuilt = s.cells_rebuilt;
      curves[c] = r.rows;
    }

  for (std::size_t c = 0; c < report.rows.size(); ++c) {
    SkipsRow& row = report.rows[c];
    row.seconds = median(seconds[c]);
    row.ratio = report.rows[0].seconds > 0.0 ? row.seconds / report.rows[0].seconds : 0.0;
    row.max_difference =
        c == 0 ? 0.0
               : std::max(largest_difference(curves[0], curves[c], &CurveRow::upper_punch_pressure),
                          largest_difference(curves[0], curves[c], &CurveRow::die_wall_pressure));
    char line[480];
    std::snprintf(line, sizeof line,
                  "  %-26s %-10s %2d increments  %9.3f s  ratio %5.2f  %8d evaluations  "
                  "%5d Hessians  %6d Verlet builds  %5d symbolic analyses  consistent Newton %d steps, "
                  "%d factorisations  cells %d skipped, %d exact, %d "
                  "tessellations, %d local updates, %d rebuilt  max |dP|/max P %.2e\n",
                  label(row).c_str(), row.status.c_str(), row.increments_done, row.seconds, row.ratio,
                  row.evaluations, row.hessians, row.neighbor_builds, row.symbolic_analyses,
                  row.newton_steps, row.newton_factorizations,
                  row.cells_skipped, row.cells_exact, row.tessellations, row.local_updates,
                  row.cells_rebuilt, row.max_difference);
    out << line;
    if (row.skip == "reuse_factorization" && row.hessians == 0)
      out << "    (no Hessians: this solver.method forms none, so this skip is not exercised; try "
             "--set 'solver.method=\"newton\"')\n";
    if (row.skip == "reuse_preconditioner" && row.newton_steps == 0)
      out << "    (no consistent Newton steps: these increments carry no load, so this skip is not "
             "exercised; try more --increments)\n";
  }
  out << std::flush;
  return report;
}

}  // namespace ets
