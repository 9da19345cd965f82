// Validation of the material parameters against the constraints of ets-model.md §1.
#include "ets/model/material.h"

#include <cmath>
#include <cstdio>

#include "ets/error.h"
#include "ets/number_text.h"

namespace ets {
namespace {

void require(bool ok, const std::string& source, const char* name, double value,
             const std::string& valid) {
  if (!ok) throw InputError(source, std::string("material.") + name, format_g(value), valid);
}

}  // namespace

void Material::validate(const std::string& source) const {
  // Each check is written so that NaN fails it. κ > β·H is checked after H and β, so that its
  // message quotes a meaningful bound.
  require(std::isfinite(hardness) && hardness > 0.0, source, "hardness", hardness,
          "must be finite and > 0");
  require(std::isfinite(alpha) && alpha > 1.0, source, "alpha", alpha, "must be finite and > 1");
  require(std::isfinite(beta) && beta > 1.0, source, "beta", beta, "must be finite and > 1");
  const double bound = beta * hardness;
  require(std::isfinite(bulk_modulus) && bulk_modulus > bound, source, "bulk_modulus",
          bulk_modulus, "must be finite and exceed beta*hardness = " + format_g(bound));
  require(std::isfinite(porosity) && porosity >= 0.0 && porosity < 1.0, source, "porosity",
          porosity, "must satisfy 0 <= porosity < 1");
}

}  // namespace ets
