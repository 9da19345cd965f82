#include "ets/app/bench_scaling.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ostream>
#include <sstream>

#include "ets/app/run_case.h"
#include "ets/app/schedule_prefix.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "ets/io/results.h"
#include "ets/parallel.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/state_update.h"

namespace ets {
namespace {

namespace fs = std::filesystem;

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// The process's peak resident set so far, MiB (Linux reports ru_maxrss in KiB).
double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// The wall time of each converged increment and whether the bed carried load at its start.
class LoadedIncrements : public IncrementObserver {
 public:
  /// `loaded_at_start`: a levelled bed's punch rests on it (InitialBed::may_start_loaded); a
  /// poured bed starts loose.
  explicit LoadedIncrements(bool loaded_at_start) : loaded_(loaded_at_start) {}
  void on_increment(const CurveRow& row, const Bed&, const ParticleState&, const Container&) override {
    if (loaded_) {
      ++count;
      seconds += row.seconds;
    }
    loaded_ = row.upper_punch_pressure > 0.0;
  }
  int count = 0;
  double seconds = 0.0;

 private:
  bool loaded_;
};

}  // namespace

double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > 0.0 && y[i] > 0.0)) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  const double d = n * sxx - sx * sx;
  if (n < 2 || !(d > 1e-12 * n * sxx)) return std::numeric_limits<double>::quiet_NaN();
  return (n * sxy - sx * sy) / d;
}

void ScalingOptions::validate() const {
  auto bad = [](const std::string& key, const std::string& value, const std::string& valid) {
    throw InputError("bench scaling", key, value, valid);
  };
  if (particles.empty()) bad("--particles", "(empty)", "one or more granule counts >= 2");
  for (int n : particles)
    if (n < 2) bad("--particles", std::to_string(n), "a granule count >= 2");
  if (increments < 1) bad("--increments", std::to_string(increments), "an integer >= 1");
  for (int t : threads)
    if (t < 1) bad("--threads", std::to_string(t), "a thread count >= 1");
  if (!(max_seconds > 0.0)) bad("--max-seconds", num(max_seconds), "a time in s, > 0");
}

ScalingReport run_scaling(const ScalingOptions& o, std::ostream& out) {
  o.validate();
  const CaseSpec base = read_case(o.case_path, o.sets);  // bad input fails before any run
  if (base.container.shape != ContainerShape::Cylinder)
    throw InputError(o.case_path, "container.shape", "box", "a cylindrical die (\"cylinder\")");
  if (base.particles.count < 1)
    throw InputError(o.case_path, "particles.count", "(none)", "a filled bed: particles.count >= 1");
  require_schedule_prefix(base, "bench scaling", o.increments);

  std::vector<int> Ns = o.particles;
  std::sort(Ns.begin(), Ns.end());
  Ns.erase(std::unique(Ns.begin(), Ns.end()), Ns.end());
  const std::vector<int> threads = o.threads.empty() ? std::vector<int>{thread_count()} : o.threads;
  const fs::path root = o.out_dir.empty() ? fs::temp_directory_path() / "ets_scaling" : fs::path(o.out_dir);
  fs::create_directories(root);

  out << "scaling: " << o.case_path << " (" << base.particles.count << " granules, die radius "
      << base.container.radius << " m), die radius scaled as N^(1/3); increments 1.."
      << o.increments << " of " << base.loading.increments << " towards D = "
      << base.loading.target_solid_fraction << "; runs in " << root.string() << "\n"
      << std::flush;

  const int saved_threads = thread_count();
  ScalingReport report;
  report.threads = threads;
  for (int N : Ns) {
    // The bed: filled once (with the default thread count) and handed to every run as a file.
    set_thread_count(saved_threads);
    const double radius = base.container.radius * std::cbrt(static_cast<double>(N) / base.particles.count);
    std::vector<std::string> sets = o.sets;
    sets.push_back("particles.count=" + std::to_string(N));
    sets.push_back("container.radius=" + num(radius));
    const CaseSpec spec = read_case(o.case_path, sets);
    const InitialBed initial = make_initial_bed(spec, &out);
    const double fill_seconds = initial.fill ? initial.fill->seconds : 0.0;
    ParticleState state;
    std::vector<double> Vpl(initial.bed.size());
    double Vtrue = 0.0;
    for (int i = 0; i < initial.bed.size(); ++i) {
      Vpl[i] = initial_volume(initial.bed.R0[i]);
      Vtrue += spec.material.true_solid_volume(Vpl[i]);
    }
    const StateUpdateSummary up = update_state(initial.bed, initial.container, spec.material, Vpl, state);
    if (!up.ok) throw std::runtime_error("the initial bed of " + std::to_string(N) + " granules has no valid state: " + up.message);
    const fs::path dir = root / ("N" + std::to_string(N));
    fs::create_directories(dir);
    write_file_atomic((dir / "bed.csv").string(), particles_csv(initial.bed, state));
    const fs::path bed_case = dir / "bed.toml";
    const std::string bed_text = final_case_text(spec, initial.container, "bed.csv");
    write_file_atomic(bed_case.string(), bed_text);
    const double D0 = Vtrue / initial.container.volume();
    const double D_goal = solid_fraction_after(D0, spec.loading.target_solid_fraction, o.increments,
                                               spec.loading.increments);
    out << "N = " << N << ": filled in " << fill_seconds << " s, D0 = " << D0 << ", " << o.increments
        << " increments to D = " << D_goal << "\n" << std::flush;

    double first_seconds = 0.0;
    for (std::size_t t = 0; t < threads.size(); ++t) {
      set_thread_count(threads[t]);
      const std::string name = "N" + std::to_string(N) + "_t" + std::to_string(threads[t]);
      const CaseSpec run_spec = parse_case(
          bed_text, bed_case.string(),
          {"loading.increments=" + std::to_string(o.increments),
           "loading.target_solid_fraction=" + num(D_goal), "solver.max_seconds=" + num(o.max_seconds),
           "output.vtk_every=0"});
      std::ofstream log(root / (name + ".log"));
      LoadedIncrements loaded(initial.may_start_loaded);
      const RunSummary s = run_case(run_spec, (root / name).string(), log, &loaded);
      ScalingRow row;
      row.particles = N;
      row.threads = threads[t];
      row.status = s.status;
      row.increments_done = s.increments_done;
      row.evaluations = s.evaluations;
      row.fill_seconds = fill_seconds;
      row.seconds = s.seconds.tessellation + s.seconds.geometry + s.seconds.minimisation;
      if (s.increments_done > 0) {
        row.seconds_per_increment = row.seconds / s.increments_done;
        row.evaluations_per_increment = static_cast<double>(s.evaluations) / s.increments_done;
      }
      if (s.evaluations > 0) row.seconds_per_evaluation = row.seconds / s.evaluations;
      row.tessellation_share = row.seconds > 0.0 ? s.seconds.tessellation / row.seconds : 0.0;
      row.loaded_increments = loaded.count;
      if (loaded.count > 0) row.seconds_per_loaded_increment = loaded.seconds / loaded.count;
      row.peak_rss_mb = peak_rss_mb();
      if (t == 0) first_seconds = row.seconds_per_increment;
      row.speedup = row.seconds_per_increment > 0.0 ? first_seconds / row.seconds_per_increment : 0.0;
      char line[320];
      std::snprintf(line, sizeof line,
                    "  %6d granules  %2d threads  %s  %d increments  %9.3f s/increment (%d loaded: "
                    "%.3f s each)  %8.1f evaluations/increment  %7.3f ms/evaluation  tessellation "
                    "%4.1f %%  peak RSS %7.1f MiB (%.1f kiB/granule)  speed-up %.2f\n",
                    N, row.threads, row.status.c_str(), row.increments_done, row.seconds_per_increment,
                    row.loaded_increments, row.seconds_per_loaded_increment,
                    row.evaluations_per_increment, 1e3 * row.seconds_per_evaluation,
                    100.0 * row.tessellation_share, row.peak_rss_mb,
                    1024.0 * row.peak_rss_mb / N, row.speedup);
      out << line << std::flush;
      report.rows.push_back(row);
    }
  }
  set_thread_count(saved_threads);

  out << "fitted exponent against N (least squares, log-log), s/increment | s/evaluation | "
         "s/loaded increment:";
  for (int t : threads) {
    std::vector<double> x, y, z, xl, yl;
    for (const ScalingRow& r : report.rows) {
      if (r.threads != t) continue;
      if (r.increments_done > 0) {
        x.push_back(r.particles);
        y.push_back(r.seconds_per_increment);
        z.push_back(r.seconds_per_evaluation);
      }
      if (r.loaded_increments > 0) {
        xl.push_back(r.particles);
        yl.push_back(r.seconds_per_loaded_increment);
      }
    }
    report.exponents.push_back(loglog_slope(x, y));
    report.evaluation_exponents.push_back(loglog_slope(x, z));
    report.loaded_exponents.push_back(loglog_slope(xl, yl));
    // NaN: fewer than two bed sizes with a converged (loaded) increment.
    auto shown = [](double e) { return std::isnan(e) ? std::string("n/a (needs two N)") : num(e); };
    out << "  " << t << (t == 1 ? " thread " : " threads ") << shown(report.exponents.back())
        << " | " << shown(report.evaluation_exponents.back()) << " | "
        << shown(report.loaded_exponents.back());
  }
  out << "\n";
  return report;
}

}  // namespace ets
