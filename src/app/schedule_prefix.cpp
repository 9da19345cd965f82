#include "ets/app/schedule_prefix.h"

#include "ets/error.h"

namespace ets {

double solid_fraction_after(double D0, double D_target, int k, int m) {
  return 1.0 / (1.0 / D0 + (static_cast<double>(k) / m) * (1.0 / D_target - 1.0 / D0));
}

void require_schedule_prefix(const CaseSpec& spec, const std::string& bench, int increments) {
  if (spec.loading.control != Control::Displacement || spec.loading.adaptive)
    throw InputError(spec.path, "loading", "force control or adaptive",
                     "displacement control with fixed increments");
  if (increments > spec.loading.increments)
    throw InputError(bench, "--increments", std::to_string(increments),
                     "at most the case's loading.increments (" + std::to_string(spec.loading.increments) + ")");
}

}  // namespace ets
