#include "ets/app/run_case.h"

#include <chrono>
#include <cstdio>
#include <ostream>

#include "ets/app/run_output.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/load_stepping.h"
#include "ets/solve/make_minimizer.h"

namespace ets {
namespace {

// Keeps the rows, passes each increment on and writes one progress line per increment.
class Observer : public IncrementObserver {
 public:
  Observer(std::vector<CurveRow>& rows, std::ostream& progress, int increments, int max_cutbacks,
           IncrementObserver* listener)
      : rows_(rows), progress_(progress), increments_(increments),
        max_cutbacks_(max_cutbacks), listener_(listener) {}

  void on_increment(const CurveRow& r, const Bed& bed, const ParticleState& state,
                    const Container& container) override {
    rows_.push_back(r);
    if (listener_) listener_->on_increment(r, bed, state, container);
    char counter[32], line[200];
    if (increments_ > 0)  // adaptive runs (0) do not know their count in advance
      std::snprintf(counter, sizeof counter, "%4d/%d", r.increment, increments_);
    else
      std::snprintf(counter, sizeof counter, "%4d", r.increment);
    std::snprintf(line, sizeof line,
                  "ets: [%s] D = %.4f  P_upper = %9.4g MPa  residual %.1e  passes %d  "
                  "evaluations %d  %.2f s\n",
                  counter, r.solid_fraction, r.upper_punch_pressure * 1e-6, r.residual_ratio,
                  r.passes, r.evaluations, r.seconds);
    progress_ << line << std::flush;
  }

  void on_cutback(int increment, int cutbacks, const std::string& reason) override {
    progress_ << "ets: [" << increment << "] attempt failed (" << reason << "); "
              << (cutbacks <= max_cutbacks_ ? "retrying with step 1/" + std::to_string(1 << cutbacks)
                                           : std::string("giving up"))
              << "\n" << std::flush;
  }

 private:
  std::vector<CurveRow>& rows_;
  std::ostream& progress_;
  int increments_, max_cutbacks_;
  IncrementObserver* listener_;
};

// Each pass is solved to this fraction of the case tolerance, so that the state update that
// ends a converged stagger (a change below stagger_tol) leaves the residual of the reported
// state below the tolerance itself (see docs/numerics.md).
constexpr double kSolveMargin = 0.5;

// Hands each increment to the run's files and to the caller's listener.
class Fanout : public IncrementObserver {
 public:
  Fanout(IncrementObserver& first, IncrementObserver* second) : first_(first), second_(second) {}
  void on_increment(const CurveRow& r, const Bed& bed, const ParticleState& state,
                    const Container& container) override {
    first_.on_increment(r, bed, state, container);
    if (second_) second_->on_increment(r, bed, state, container);
  }

 private:
  IncrementObserver& first_;
  IncrementObserver* second_;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

CaseResult compact_case(const CaseSpec& spec, InitialBed initial, std::ostream& progress,
                        IncrementObserver* listener, const WarmStart* warm_start) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadSteppingOptions options;
  options.control = spec.loading.control;
  options.target_solid_fraction = spec.loading.target_solid_fraction;
  options.target_pressure = spec.loading.target_pressure;
  options.adaptive = spec.loading.adaptive;
  options.min_step = spec.loading.min_step;
  options.max_step = spec.loading.max_step;
  options.increments = spec.loading.increments;
  options.strain_ratio = spec.loading.strain_ratio;
  options.tolerance = spec.solver.tolerance;
  options.stagger = spec.solver.stagger;
  options.stagger_tol = spec.solver.stagger_tol;
  options.max_passes = spec.solver.max_passes;
  options.max_seconds = spec.solver.max_seconds;
  options.neighbor_skin = spec.solver.neighbor_skin;
  options.cap_fast_path = spec.solver.cap_fast_path;
  options.linearised_volumes = spec.solver.linearised_volumes;
  options.local_cells = spec.solver.local_cells;
  options.cell_topology = spec.solver.cell_topology;
  options.reuse_preconditioner = spec.solver.reuse_preconditioner;
  options.preconditioner = spec.solver.preconditioner;
  options.consistent_newton = spec.solver.consistent_newton;
  options.consistent_relaxation = spec.solver.consistent_relaxation;
  options.pass_forcing = spec.solver.pass_forcing;
  options.initial_Vpl = initial.Vpl;
  options.may_start_loaded = initial.may_start_loaded;
  options.progress = &progress;
  options.extrapolate = spec.solver.method == Method::Newton || spec.solver.method == Method::Auto;
  options.validate();
  const auto minimizer = make_minimizer(spec.solver.method, kSolveMargin * spec.solver.tolerance,
                                        spec.solver.max_iterations, spec.solver.reuse_factorization);
  // FIRE finishes L-BFGS passes that run out of energy digits (see load_stepping.cpp).
  const bool uses_lbfgs = spec.solver.method == Method::Lbfgs || spec.solver.method == Method::Auto;
  const auto polish = uses_lbfgs
                          ? make_minimizer(Method::Fire, kSolveMargin * spec.solver.tolerance,
                                           spec.solver.max_iterations)
                          : nullptr;

  CaseResult result;
  RunSummary& summary = result.summary;
  if (initial.fill) summary.seconds.fill = initial.fill->seconds;
  Observer observer(result.rows, progress, options.adaptive ? 0 : spec.loading.increments,
                    options.max_cutbacks, listener);
  result.bed = std::move(initial.bed);
  result.container = initial.container;
  const CompactionSummary c = compact(result.bed, result.container, result.state, spec.material,
                                      *minimizer, options, observer, polish.get(), warm_start);

  summary.status = c.completed ? "converged" : "stopped";
  const char* reached = spec.loading.control == Control::Force ? "reached the target pressure"
                                                               : "reached the target solid fraction";
  summary.message = c.completed ? reached : c.message;
  summary.container = result.container;
  summary.material = spec.material;
  summary.has_final = !result.rows.empty();
  if (summary.has_final) summary.final = result.rows.back();
  summary.increments_done = c.increments_done;
  summary.increments_rejected = c.increments_rejected;
  summary.polished_passes = c.polished_passes;
  summary.consistent_newton_runs = c.consistent_newton_runs;
  summary.consistent_newton_converged = c.consistent_newton_converged;
  summary.consistent_newton_improved = c.consistent_newton_improved;
  summary.consistent_newton_steps = c.consistent_newton_steps;
  summary.consistent_newton_factorizations = c.consistent_newton_factorizations;
  summary.consistent_relaxations = c.consistent_relaxations;
  summary.consistent_relaxations_converged = c.consistent_relaxations_converged;
  summary.consistent_relaxation_steps = c.consistent_relaxation_steps;
  summary.fallback_passes = c.fallback_passes;
  summary.particles = result.bed.size();
  summary.method = to_string(spec.solver.method);
  summary.tolerance = spec.solver.tolerance;
  summary.stagger = to_string(spec.solver.stagger);
  summary.seconds.tessellation = c.seconds_tessellation;
  summary.seconds.geometry = c.seconds_geometry;
  summary.seconds.minimisation = c.seconds_minimisation;
  summary.seconds.factorization = c.seconds_factorization;
  summary.evaluations = c.evaluations;
  summary.hessians = c.hessians;
  summary.neighbor_builds = c.neighbor_builds;
  summary.symbolic_analyses = c.symbolic_analyses;
  summary.warm_starts = c.warm_starts;
  summary.cells_skipped = c.cells_skipped;
  summary.cells_exact = c.cells_exact;
  summary.tessellations = c.tessellations;
  summary.local_updates = c.local_updates;
  summary.cells_rebuilt = c.cells_rebuilt;
  summary.seconds.total = seconds_since(t0) + summary.seconds.fill;
  summary.case_path = spec.path;
  summary.case_text = spec.text;
  return result;
}

RunSummary run_case(const CaseSpec& spec, const std::string& out_dir, std::ostream& progress,
                    IncrementObserver* listener, const WarmStart* warm_start) {
  InitialBed initial = make_initial_bed(spec, &progress);  // bad particle files fail before any output
  RunOutput output(out_dir, spec);
  Fanout both(output, listener);
  CaseResult r = compact_case(spec, std::move(initial), progress, &both, warm_start);
  output.finish(r.summary, r.bed, r.state, r.container);
  r.summary.seconds.output = output.seconds();
  return r.summary;
}

}  // namespace ets
