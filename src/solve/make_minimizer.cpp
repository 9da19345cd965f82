#include "ets/solve/make_minimizer.h"

#include "ets/solve/fire.h"
#include "ets/solve/lbfgs.h"

namespace ets {

std::unique_ptr<Minimizer> make_minimizer(Method method, double tolerance, int max_iterations) {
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
  }
  return nullptr;
}

}  // namespace ets
