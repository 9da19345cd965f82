#include "ets/app/cli.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "ets/app/bench_explicit.h"
#include "ets/app/bench_scaling.h"
#include "ets/app/bench_skips.h"
#include "ets/app/bench_stability.h"
#include "ets/app/bench_work_precision.h"
#include "ets/app/fit.h"
#include "ets/app/run_case.h"
#include "ets/app/scan.h"
#include "ets/app/scan_merge.h"
#include "ets/app/sensitivity.h"
#include "ets/app/verify.h"
#include "ets/error.h"
#include "ets/io/case_file.h"

namespace ets {
namespace {

int run_command(const std::string& case_path, const std::string& out,
                const std::vector<std::string>& sets) {
  const CaseSpec spec = read_case(case_path, sets);
  const std::string dir = out.empty() ? spec.output.dir : out;
  const RunSummary s = run_case(spec, dir, std::cerr);
  std::printf("%s: %s\n", s.status.c_str(), s.message.c_str());
  if (s.has_final)
    std::printf("final: D = %.6f, upper punch %.6g Pa, lower punch %.6g Pa, die wall %.6g Pa, "
                "residual ratio %.3g\n",
                s.final.solid_fraction, s.final.upper_punch_pressure,
                s.final.lower_punch_pressure, s.final.die_wall_pressure, s.final.residual_ratio);
  std::printf("increments: %d done, %d cut back; %d L-BFGS passes finished by FIRE; "
              "%d of %d consistent Newton solves converged (%d more improved tenfold; %d steps, "
              "%d factorisations); %d of %d consistent relaxations converged (%d FIRE steps)",
              s.increments_done, s.increments_rejected, s.polished_passes,
              s.consistent_newton_converged, s.consistent_newton_runs, s.consistent_newton_improved,
              s.consistent_newton_steps, s.consistent_newton_factorizations,
              s.consistent_relaxations_converged, s.consistent_relaxations,
              s.consistent_relaxation_steps);
  if (s.method == "auto") std::printf("; %d passes fell back from Newton to L-BFGS", s.fallback_passes);
  std::printf("\n");
  std::printf("time: %.2f s total (fill %.2f, tessellation %.2f, geometry %.2f, minimisation "
              "%.2f of which factorisation %.2f, output %.2f); %d evaluations, %d Hessians\n",
              s.seconds.total, s.seconds.fill, s.seconds.tessellation, s.seconds.geometry,
              s.seconds.minimisation, s.seconds.factorization, s.seconds.output, s.evaluations,
              s.hessians);
  std::printf("cells: %d particle updates skipped their cell, %d exact (%d rebuilt from their "
              "topology); %d tessellations, %d state updates with local cells\n",
              s.cells_skipped, s.cells_exact, s.cells_rebuilt, s.tessellations, s.local_updates);
  std::printf("results: %s/ (curve.csv, particles.csv, summary.json, curve.png, *.vtu)\n",
              dir.c_str());
  return s.status == "converged" ? 0 : 1;
}

int verify_command(const std::string& dir) {
  const VerifyReport r = verify_result(dir);
  std::printf("%s: %d particles, residual ratio %.3e (tolerance %.1e), state deviation %.1e "
              "(limit %.0e)\n",
              dir.c_str(), r.particles, r.residual_ratio, r.tolerance, r.state_deviation,
              kStateReproduction);
  std::printf("punch pressures: upper %.6g Pa, lower %.6g Pa\n", r.upper_punch_pressure,
              r.lower_punch_pressure);
  std::printf("%s: %s\n", r.passed ? "passed" : "FAILED", r.message.c_str());
  return r.passed ? 0 : 1;
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"ets: quasi-static die compaction with the extended truncated-sphere model"};
  app.require_subcommand(1);

  std::string case_path, out, dir;
  std::vector<std::string> sets;
  CLI::App* run = app.add_subcommand("run", "run a case file");
  run->add_option("case", case_path, "case file (TOML)")->required();
  run->add_option("--out", out, "output directory (default: output.dir of the case)");
  run->add_option("--set", sets, "override a case key: section.key=value (repeatable)");

  CLI::App* verify = app.add_subcommand("verify", "recompute a finished run and check its residual");
  verify->add_option("dir", dir, "the run's output directory (or its final.toml)")->required();

  ScanOptions scan;
  CLI::App* scan_cmd = app.add_subcommand("scan", "one compaction per grid point, on one bed, warm-started");
  scan_cmd->add_option("case", scan.case_path, "case file (TOML)")->required();
  scan_cmd->add_option("--grid", scan.grids, "section.key=v1,v2,... or lo:hi:count[:log] (repeatable; the first is the warm-start chain)")->required();
  scan_cmd->add_option("--set", scan.sets, "override a case key: section.key=value (repeatable)");
  scan_cmd->add_option("--shard", scan.shard, "i/n: run the warm-start chains c with c mod n = i (default 0/1)");
  scan_cmd->add_option("--jobs", scan.jobs, "chains run at once (default 0: every core)");
  scan_cmd->add_option("--chain-length", scan.chain_length, "points per warm-start chain along the first grid (default 0: all)");
  bool cold = false;
  scan_cmd->add_flag("--cold", cold, "no warm starts (to measure what they save)");
  scan_cmd->add_option("--out", scan.out_dir, "folder for scan.csv, curves/, scan.png")->required();

  std::vector<std::string> merge_dirs;
  std::string merge_out;
  CLI::App* merge = app.add_subcommand("scan-merge", "join the shard folders of one scan");
  merge->add_option("dirs", merge_dirs, "the shard folders")->required();
  merge->add_option("--out", merge_out, "folder of the merged scan")->required();

  SensitivityOptions sens;
  CLI::App* sens_cmd = app.add_subcommand("sensitivity", "path sensitivities dP/dθ of the punch pressure");
  sens_cmd->add_option("case", sens.case_path, "case file (TOML)")->required();
  sens_cmd->add_option("--params", sens.params, "hardness,bulk_modulus[,alpha,beta,porosity]")->delimiter(',')->required();
  sens_cmd->add_option("--set", sens.sets, "override a case key: section.key=value (repeatable)");
  sens_cmd->add_option("--epsilon", sens.epsilon, "relative step of θ (default 1e-3)");
  sens_cmd->add_option("--jobs", sens.jobs, "perturbed paths run at once (default 0: every core)");
  sens_cmd->add_option("--out", sens.out_dir, "folder for sensitivity.csv")->required();

  FitOptions fit;
  CLI::App* fit_cmd = app.add_subcommand("fit", "fit material parameters to a measured compression curve");
  fit_cmd->add_option("case", fit.case_path, "case file (TOML); its values are the start")->required();
  fit_cmd->add_option("--data", fit.data_path, "csv with columns solid_fraction,pressure (Pa)")->required();
  fit_cmd->add_option("--params", fit.params, "hardness,bulk_modulus[,alpha,beta,porosity]")->delimiter(',')->required();
  fit_cmd->add_option("--set", fit.sets, "override a case key: section.key=value (repeatable)");
  fit_cmd->add_option("--method", fit.method, "lm (Levenberg–Marquardt, path sensitivities; default) or bobyqa (NLopt, derivative-free)");
  fit_cmd->add_option("--max-runs", fit.max_runs, "simulations of the search (default 40)");
  fit_cmd->add_option("--xtol", fit.xtol, "lm: stop when a step changes every log θ by less than this; bobyqa: when a step moves the relative residuals by less than this (default 1e-3)");
  fit_cmd->add_option("--jobs", fit.jobs, "perturbed paths of the Jacobian run at once (default 0: every core)");
  fit_cmd->add_option("--out", fit.out_dir, "folder for fit.json, fit.png")->required();

  CLI::App* bench = app.add_subcommand("bench", "benchmarks that print figures (never timed tests)");
  bench->require_subcommand(1);
  StabilityOptions stability;
  CLI::App* stab = bench->add_subcommand("stability", "seeded random sweep: every run converges or reports");
  stab->add_option("--runs", stability.runs, "number of runs")->check(CLI::Range(1, 1000000));
  stab->add_option("--seed", stability.seed, "seed of the sweep");
  stab->add_option("--particles", stability.particles, "granules per bed")->check(CLI::Range(4, 100000));
  stab->add_option("--max-increments", stability.max_increments, "increments drawn from [10, this]")->check(CLI::Range(10, 100000));
  stab->add_option("--max-seconds", stability.max_seconds, "wall-time bound per run, s")->check(CLI::Range(1e-3, 1e9));
  stab->add_option("--out", stability.out_dir, "folder for the runs (default: a temporary one)");

  WorkPrecisionOptions wp;
  CLI::App* work = bench->add_subcommand("work-precision", "run time against error: the solver settings on one bed");
  work->add_option("case", wp.case_path, "case file (TOML)")->required();
  work->add_option("--out", wp.out_dir, "folder for bed.csv, runs/, work_precision.csv and .png")->required();
  work->add_option("--set", wp.sets, "override a case key: section.key=value (repeatable)");
  work->add_option("--methods", wp.methods, "methods of the matrix (default fire,lbfgs,newton)")->delimiter(',');
  work->add_option("--tolerances", wp.tolerances, "tolerances of the matrix (default 1e-4,1e-6,1e-8)")->delimiter(',');
  work->add_option("--staggers", wp.staggers, "staggers of the matrix (default lagged,converged)")->delimiter(',');
  work->add_option("--increments", wp.increments, "increment counts of the matrix (default 25,50,100)")->delimiter(',');
  work->add_option("--reference-tolerance", wp.reference_tolerance, "tolerance of the Newton reference (default 1e-11)");
  work->add_option("--reference-factor", wp.reference_factor, "reference increments over the largest count (default 4)");
  work->add_option("--max-seconds", wp.max_seconds, "wall-time bound of each run, s (default 900)");

  ExplicitBenchOptions ex;
  CLI::App* expl = bench->add_subcommand("explicit", "the quasi-static solver against explicit DEM on one bed");
  expl->add_option("case", ex.case_path, "case file (TOML)")->required();
  expl->add_option("--set", ex.sets, "override a case key: section.key=value (repeatable)");
  expl->add_option("--speed", ex.dynamics.punch_speed, "punch speed, m/s (default 0.02)");
  expl->add_option("--update-every", ex.dynamics.update_every, "steps between state updates (default 1)");
  expl->add_option("--damping", ex.dynamics.damping_ratio, "viscous damping, fraction of critical (default 0.1)");
  expl->add_option("--density", ex.dynamics.density, "granule density, kg/m³ (default 1500)");
  expl->add_option("--max-seconds", ex.dynamics.max_seconds, "wall-time bound of the explicit run, s (default 0: none)");
  expl->add_option("--out", ex.out_dir, "folder for the shared bed (default: a temporary one)");

  ScalingOptions sc;
  CLI::App* scaling = bench->add_subcommand("scaling", "cost against bed size: the case's die bed scaled to N granules");
  scaling->add_option("case", sc.case_path, "a cylindrical-die case (default cases/mcc_die.toml)");
  scaling->add_option("--set", sc.sets, "override a case key before scaling: section.key=value (repeatable)");
  scaling->add_option("--particles", sc.particles, "granule counts (default 1000,4000,16000)")->delimiter(',');
  scaling->add_option("--increments", sc.increments, "the first increments of the case's schedule (default 4)");
  scaling->add_option("--threads", sc.threads, "OpenMP thread counts per N, e.g. 1,2 (default: OMP_NUM_THREADS or all cores)")->delimiter(',');
  scaling->add_option("--max-seconds", sc.max_seconds, "wall-time bound of each run, s (default 1800)");
  scaling->add_option("--out", sc.out_dir, "folder for the beds and runs (default: a temporary one)");

  SkipsOptions sk;
  CLI::App* skips = bench->add_subcommand("skips", "each skip of [solver] off against all on: time ratio and curve difference");
  skips->add_option("case", sk.case_path, "case file (default cases/mcc_die.toml)");
  skips->add_option("--set", sk.sets, "override a case key: section.key=value (repeatable)");
  skips->add_option("--increments", sk.increments, "the first increments of the case's schedule (default 6)");
  skips->add_option("--repeats", sk.repeats, "runs per configuration, median reported (default 3)");
  skips->add_option("--max-seconds", sk.max_seconds, "wall-time bound of each run, s (default 1800)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*run) return run_command(case_path, out, sets);
    if (*scan_cmd) {
      scan.warm_start = !cold;
      const ScanReport r = run_scan(scan, std::cout);
      std::printf("scan: %d of %zu points converged\n", r.converged, r.rows.size());
      return r.converged == static_cast<int>(r.rows.size()) ? 0 : 1;
    }
    if (*sens_cmd) return run_sensitivity(sens, std::cout).base_summary.status == "converged" ? 0 : 1;
    if (*fit_cmd) return run_fit(fit, std::cout).termination.rfind("failure", 0) == 0 ? 1 : 0;
    if (*merge) return merge_scans(merge_dirs, merge_out, std::cout) > 0 ? 0 : 1;
    if (*expl) return run_explicit_bench(ex, std::cout).explicit_run.completed ? 0 : 1;
    if (*work) return run_work_precision(wp, std::cout).reference_status == "converged" ? 0 : 1;
    if (*scaling) {
      const ScalingReport r = run_scaling(sc, std::cout);
      const bool all = std::all_of(r.rows.begin(), r.rows.end(),
                                   [](const ScalingRow& row) { return row.status == "converged"; });
      return all ? 0 : 1;
    }
    if (*skips) {
      const SkipsReport r = run_skips_bench(sk, std::cout);
      const bool all = std::all_of(r.rows.begin(), r.rows.end(),
                                   [](const SkipsRow& row) { return row.status == "converged"; });
      return all ? 0 : 1;
    }
    if (*bench) return run_stability(stability, std::cout).failures == 0 ? 0 : 1;
    return verify_command(dir);
  } catch (const InputError& e) {
    std::fprintf(stderr, "ets: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ets: error: %s\n", e.what());
    return 2;
  }
}

}  // namespace ets
