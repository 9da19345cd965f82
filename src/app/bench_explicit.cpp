#include "ets/app/bench_explicit.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <unistd.h>

#include "ets/app/run_case.h"
#include "ets/app/shared_bed.h"
#include "ets/io/case_file.h"
#include "ets/protocol/initial_bed.h"

namespace ets {

ExplicitBenchReport run_explicit_bench(const ExplicitBenchOptions& o, std::ostream& out) {
  const CaseSpec base = read_case(o.case_path, o.sets);
  ExplicitOptions dyn = o.dynamics;
  dyn.target_solid_fraction = base.loading.target_solid_fraction;
  dyn.tolerance = base.solver.tolerance;
  dyn.validate();
  const std::string dir = !o.out_dir.empty() ? o.out_dir
                          : (std::filesystem::temp_directory_path() /
                             ("ets_explicit_" + std::to_string(::getpid()))).string();
  const SharedBed bed = write_shared_bed(base, dir, &out);
  const CaseSpec spec = parse_case(bed.case_text, bed.case_path);
  out << "explicit: " << o.case_path << ", " << bed.particles << " granules, target D = "
      << dyn.target_solid_fraction << "\n" << std::flush;

  ExplicitBenchReport report;
  {
    const auto t0 = std::chrono::steady_clock::now();
    std::ostringstream quiet;
    const CaseResult qs = compact_case(spec, make_initial_bed(spec), quiet);
    report.quasi_static_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report.quasi_static_status = qs.summary.status;
    for (const CurveRow& r : qs.rows) report.quasi_static_residual = std::max(report.quasi_static_residual, r.residual_ratio);
    char line[200];
    std::snprintf(line, sizeof line, "quasi-static (%s, tolerance %.0e): %s, %zu increments to D = %.4f, %.3g s, "
                  "largest residual ratio %.2e\n", to_string(spec.solver.method), spec.solver.tolerance,
                  qs.summary.status.c_str(), qs.rows.size(), qs.rows.empty() ? 0.0 : qs.rows.back().solid_fraction,
                  report.quasi_static_seconds, report.quasi_static_residual);
    out << line << std::flush;
  }

  InitialBed initial = make_initial_bed(spec);
  report.explicit_run = integrate_explicit(initial.bed, initial.container, spec.material, initial.Vpl, dyn, &out);
  const ExplicitSummary& e = report.explicit_run;
  const double D0 = e.initial_solid_fraction;
  double seconds_to_target = e.seconds;
  if (!e.completed && e.solid_fraction > D0) {
    seconds_to_target = e.seconds * (dyn.target_solid_fraction - D0) / (e.solid_fraction - D0);
    report.extrapolated = true;
  }
  report.wall_ratio = seconds_to_target / std::max(1e-12, report.quasi_static_seconds);
  char line[512];
  std::snprintf(line, sizeof line,
                "explicit (velocity Verlet, density %.0f kg/m³, Δt = %.2f·sqrt(m/k_max) = %.3g s at the "
                "end, damping %.2f of critical, punch %.3g m/s, state every %d steps): %s, D = %.4f, "
                "%ld steps, %.4g s simulated, %.3g s wall (%.0f %% in state updates), residual ratio "
                "%.2e (%.2e at the start), max KE/W %.2e%s\n",
                dyn.density, dyn.time_step_factor, e.time_step, dyn.damping_ratio, dyn.punch_speed,
                dyn.update_every, e.completed ? "reached the target" : e.message.c_str(), e.solid_fraction,
                e.steps, e.simulated_time, e.seconds, 100.0 * e.seconds_state / std::max(1e-12, e.seconds),
                e.residual_ratio, e.initial_residual_ratio, e.kinetic_over_work,
                e.kinetic_over_work < 1e-3 ? " (quasi-static: < 1e-3)" : " (NOT quasi-static: >= 1e-3; lower --speed)");
  out << line;
  std::snprintf(line, sizeof line,
                "explicit / quasi-static wall time: %.3g%s; quasi-static residual %.2e %s explicit %.2e\n",
                report.wall_ratio, report.extrapolated ? " (explicit extrapolated to the target)" : "",
                report.quasi_static_residual,
                report.quasi_static_residual <= e.residual_ratio ? "<=" : ">", e.residual_ratio);
  out << line << std::flush;
  return report;
}

}  // namespace ets
