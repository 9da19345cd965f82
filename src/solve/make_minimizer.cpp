#include "ets/solve/make_minimizer.h"

#include <algorithm>

#include "ets/solve/fallback.h"
#include "ets/solve/fire.h"
#include "ets/solve/lbfgs.h"
#include "ets/solve/newton.h"

namespace ets {

std::unique_ptr<Minimizer> make_minimizer(Method method, double tolerance, int max_iterations,
                                          bool reuse_symbolic) {
  switch (method) {
    case Method::Fire: {
      FireOptions o;
      o.tolerance = tolerance;
      o.max_iterations = max_iterations;
      return std::make_unique<FireMinimizer>(o);
    }
    case Method::Lbfgs: {
      LbfgsOptions o;
      o.tolerance = tolerance;
      o.max_evaluations = max_iterations;
      return std::make_unique<LbfgsMinimizer>(o);
    }
    case Method::Newton: {
      NewtonOptions o;
      o.tolerance = tolerance;
      o.max_iterations = std::min(max_iterations, kMaxNewtonSteps);
      o.reuse_symbolic = reuse_symbolic;
      return std::make_unique<NewtonMinimizer>(o);
    }
    case Method::Auto: {
      std::vector<std::unique_ptr<Minimizer>> stages;
      stages.push_back(make_minimizer(Method::Newton, tolerance,
                                      std::min(max_iterations, kMaxAutoNewtonSteps), reuse_symbolic));
      stages.push_back(make_minimizer(Method::Lbfgs, tolerance, max_iterations));
      return std::make_unique<FallbackMinimizer>(std::move(stages),
                                                 std::vector<std::string>{"newton", "lbfgs"});
    }
  }
  return nullptr;
}

}  // namespace ets
