// Target volume and plastic densification, ets-model.md §3.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "ets/model/material.h"
#include "ets/model/pressure_law.h"
#include "ets/model/volume_law.h"

namespace {

ets::Material make_material(bool densification, double porosity) {
  ets::Material m;
  m.hardness = 1e8;
  m.bulk_modulus = 1e10;
  m.porosity = porosity;
  m.densification = densification;
  return m;
}

// Rounding of one product and one quotient of double values: a few ulps. 1e-14 relative is
// ample and still far below any modelling effect.
constexpr double kRoundoff = 1e-14;

}  // namespace

TEST_CASE("volume law: target volume", "[model][volume_law]") {
  const ets::Material m = make_material(false, 0.0);
  CHECK(ets::target_volume(m, 2.0, 0.0) == 2.0);
  CHECK(ets::target_volume(m, 2.0, 1e8) == Approx(2.0 * (1.0 - 0.01)).epsilon(kRoundoff));
  CHECK(ets::target_volume(m, 3e-9, 2.5e9) == Approx(3e-9 * 0.75).epsilon(kRoundoff));
}

TEST_CASE("volume law: without densification Vpl never changes", "[model][volume_law]") {
  const ets::Material m = make_material(false, 0.3);
  const double V0 = 1.0, Vs = m.pressure_law_solid_volume(V0);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> volume(0.5 * V0, 1.5 * V0);
  for (int i = 0; i < 1000; ++i) {
    const double V = volume(rng);
    const double P = ets::mean_pressure(m, V, Vs);
    CHECK(ets::trial_plastic_volume(m, V0, V, P, Vs) == V0);
  }
  // Below V2 the non-porous granule fills its cell exactly: Vt = V0(1 − P̄/κ) = V.
  const double V = 0.9 * ets::pressure_limits(m).v2 * Vs;
  const double Vt = ets::target_volume(m, V0, ets::mean_pressure(m, V, Vs));
  CHECK(Vt >= V * (1.0 - 1e-12));  // the "filled" test of §4
}

TEST_CASE("volume law: densification is bounded and irreversible", "[model][volume_law]") {
  const ets::Material m = make_material(true, 0.3);
  const double V0 = 1.0, Vs = m.pressure_law_solid_volume(V0);
  REQUIRE(Vs == Approx(0.7).epsilon(kRoundoff));
  std::mt19937 rng(2024);
  // From well below V2·Vs to above V0: every branch of the pressure law and of the min/max.
  std::uniform_real_distribution<double> volume(0.6 * Vs, 1.2 * V0);
  std::bernoulli_distribution converged(0.7);
  double committed = V0;
  for (int i = 0; i < 2000; ++i) {
    const double V = volume(rng);
    const double P = ets::mean_pressure(m, V, Vs);
    const double trial = ets::trial_plastic_volume(m, committed, V, P, Vs);
    const double expected = std::max(Vs, std::min(committed, V / (1.0 - P / m.bulk_modulus)));
    INFO("step " << i << ", V = " << V << ", committed = " << committed);
    CHECK(trial == Approx(expected).epsilon(kRoundoff));
    CHECK(trial >= Vs);
    CHECK(trial <= committed);
    // Where the trial value is neither bound the granule fills its cell (§3 and §4).
    if (trial > Vs && trial < committed)
      CHECK(ets::target_volume(m, trial, P) >= V * (1.0 - 1e-12));
    if (converged(rng)) committed = trial;  // a failed increment keeps the committed value
  }
  CHECK(committed < V0);  // the sequence did densify
}

TEST_CASE("volume law: densification reaches Vs at V2", "[model][volume_law]") {
  const ets::Material m = make_material(true, 0.3);
  const double V0 = 1.0, Vs = m.pressure_law_solid_volume(V0);
  const ets::PressureLimits lim = ets::pressure_limits(m);
  // Starts at P̄ = H̄ as soon as V < V0(1 − H/κ): Vpl = V/(1 − H/κ).
  const double Vp = 0.95 * V0;
  CHECK(ets::trial_plastic_volume(m, V0, Vp, m.hardness, Vs) ==
        Approx(Vp / (1.0 - m.hardness / m.bulk_modulus)).epsilon(kRoundoff));
  // In the dense branch V/(1 − P̄/κ) = V/(V/Vs) = Vs.
  for (double v : {lim.v2, 0.9 * lim.v2}) {
    const double V = v * Vs;
    const double P = ets::mean_pressure(m, V, Vs);
    CHECK(ets::trial_plastic_volume(m, V0, V, P, Vs) == Approx(Vs).epsilon(kRoundoff));
  }
}
