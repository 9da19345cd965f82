// Adapter to NLopt's LN_BOBYQA; with lbfgs.cpp, the only files that see nlopt.hpp (one
// adapter per NLopt algorithm: their option sets and failure modes have nothing in common).
#include "ets/solve/bounded_search.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include <nlopt.hpp>

#include "ets/error.h"

namespace ets {
namespace {

struct Run {
  Run(const std::function<double(const std::vector<double>&)>& fn, std::vector<double> x)
      : f(fn), best_x(std::move(x)) {}
  const std::function<double(const std::vector<double>&)>& f;
  std::vector<double> best_x;
  double best = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  std::exception_ptr error;
};

double callback(unsigned n, const double* x, double*, void* data) {
  Run& run = *static_cast<Run*>(data);
  try {
    std::vector<double> point(x, x + n);
    const double v = run.f(point);
    ++run.evaluations;
    if (v < run.best) run.best = v, run.best_x = point;
    // BOBYQA's models need finite values: an invalid point is a large one.
    return std::isfinite(v) ? v : 1e300;
  } catch (...) {
    run.error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

}  // namespace

void BoundedSearchOptions::validate(int n) const {
  if (!(xtol > 0.0)) throw InputError("fit", "xtol", std::to_string(xtol), "must be > 0");
  if (!(initial_step > xtol)) throw InputError("fit", "initial_step", std::to_string(initial_step), "must be > xtol");
  if (max_evaluations < 2 * n + 2)
    throw InputError("fit", "max_evaluations", std::to_string(max_evaluations),
                     "must be >= 2n + 2 = " + std::to_string(2 * n + 2));
}

BoundedSearchSummary minimize_bounded(const std::function<double(const std::vector<double>&)>& f,
                                      std::vector<double> x0, const std::vector<double>& lo,
                                      const std::vector<double>& hi, const BoundedSearchOptions& o) {
  const int n = static_cast<int>(x0.size());
  o.validate(n);
  for (int i = 0; i < n; ++i) x0[i] = std::clamp(x0[i], lo[i], hi[i]);
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
  Run run(f, x0);
  opt.set_min_objective(callback, &run);
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_xtol_abs(std::vector<double>(n, o.xtol));
  opt.set_maxeval(o.max_evaluations);
  std::vector<double> step(n);
  for (int i = 0; i < n; ++i) step[i] = std::min(o.initial_step, 0.5 * (hi[i] - lo[i]));
  opt.set_initial_step(step);
  BoundedSearchSummary s;
  std::vector<double> x = x0;
  double value = 0.0;
  try {
    const nlopt::result r = opt.optimize(x, value);
    s.termination = r == nlopt::MAXEVAL_REACHED ? "max_evaluations" : "converged";
  } catch (const nlopt::forced_stop&) {
    if (run.error) std::rethrow_exception(run.error);
    s.termination = "failure: forced stop";
  } catch (const nlopt::roundoff_limited&) {
    s.termination = "roundoff";
  } catch (const std::exception& e) {
    if (run.error) std::rethrow_exception(run.error);
    s.termination = std::string("failure: ") + e.what();
  }
  s.x = run.best_x;
  s.value = run.best;
  s.evaluations = run.evaluations;
  return s;
}

}  // namespace ets
