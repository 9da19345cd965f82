// Pressure law P̄(V), ets-model.md §2 and the known values of §9.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "ets/model/material.h"
#include "ets/model/pressure_law.h"

namespace {

ets::Material make_material(double H, double kappa, double alpha, double beta) {
  ets::Material m;
  m.hardness = H;
  m.bulk_modulus = kappa;
  m.alpha = alpha;
  m.beta = beta;
  return m;
}

// (α, β, H/κ) combinations with α >= 2, so that p'' stays bounded up to v1 and the one-sided
// limits below converge linearly in the offset.
std::vector<ets::Material> material_set() {
  std::vector<ets::Material> out;
  for (double alpha : {2.0, 5.0, 8.0})
    for (double beta : {1.5, 3.0, 10.0})
      for (double r : {1e-3, 1e-2, 0.05}) out.push_back(make_material(1.0, 1.0 / r, alpha, beta));
  return out;
}

}  // namespace

TEST_CASE("pressure law: known values of section 9", "[model][pressure_law]") {
  // The values are exact in real arithmetic; 1e-12 allows a few ulps of rounding in v1, v2, the
  // division by r and std::pow.
  const double tol = 1e-12;
  const ets::Material m = make_material(1.0, 100.0, 5.0, 3.0);
  const ets::PressureLimits lim = ets::pressure_limits(m);
  CHECK(lim.v1 == Approx(1.07).margin(tol));
  CHECK(lim.v2 == Approx(0.97).margin(tol));
  CHECK(ets::pressure_ratio(m, 1.10) == Approx(1.0).margin(tol));
  CHECK(ets::pressure_ratio(m, 1.02) == Approx(1.0625).margin(tol));
  CHECK(ets::pressure_ratio(m, 0.97) == Approx(3.0).margin(tol));
  CHECK(ets::pressure_ratio(m, 0.95) == Approx(5.0).margin(tol));
  // With H = 1 and Vs = 1, P̄ equals p.
  CHECK(ets::mean_pressure(m, 1.02, 1.0) == Approx(1.0625).margin(tol));
}

TEST_CASE("pressure law: p and dp/dv are continuous at v1 and v2", "[model][pressure_law]") {
  const double delta = 1e-9;  // offset of the one-sided limits
  for (const ets::Material& m : material_set()) {
    const double r = m.hardness / m.bulk_modulus;
    const ets::PressureLimits lim = ets::pressure_limits(m);
    const double w = lim.v1 - lim.v2;
    // Mean-value bounds over the gap 2δ: |Δp| <= 2δ·sup|p'| with sup|p'| = 1/r, and
    // |Δp'| <= 2δ·sup|p''| with sup|p''| = (α − 1)/(α(β − 1) r²) (at v2, for α >= 2). The
    // additive terms cover rounding of O(β) values (1e-12) and of O(1/r) slopes (1e-12/r).
    const double tol_p = 2.0 * delta / r + 1e-12;
    const double p2max = (m.alpha - 1.0) / (m.alpha * (m.beta - 1.0) * r * r);
    const double tol_slope = 2.0 * delta * p2max + 1e-12 / r;
    INFO("alpha = " << m.alpha << ", beta = " << m.beta << ", H/kappa = " << r);
    for (double vk : {lim.v1, lim.v2}) {
      CHECK(std::abs(ets::pressure_ratio(m, vk + delta) - ets::pressure_ratio(m, vk - delta)) <=
            tol_p);
      CHECK(std::abs(ets::pressure_ratio_slope(m, vk + delta) -
                     ets::pressure_ratio_slope(m, vk - delta)) <= tol_slope);
    }
    // Values at the kinks: p(v1) = 1, p(v2) = β; slopes 0 and −1/r (relative 1e-12: rounding).
    CHECK(ets::pressure_ratio(m, lim.v1) == Approx(1.0).margin(1e-12));
    CHECK(ets::pressure_ratio(m, lim.v2) == Approx(m.beta).epsilon(1e-12));
    CHECK(ets::pressure_ratio_slope(m, lim.v1) == 0.0);
    CHECK(ets::pressure_ratio_slope(m, lim.v2) == Approx(-1.0 / r).epsilon(1e-12));
    // Just inside the interpolation the slope is −(1/r)(1 − 1e-3)^(α−1): within (α − 1)·1e-3
    // (< 1e-2 for α <= 8) of −1/r.
    CHECK(ets::pressure_ratio_slope(m, lim.v2 + 1e-3 * w) == Approx(-1.0 / r).epsilon(1e-2));
  }
}

TEST_CASE("pressure law: slope matches central finite differences", "[model][pressure_law]") {
  for (const ets::Material& m : material_set()) {
    const double r = m.hardness / m.bulk_modulus;
    const ets::PressureLimits lim = ets::pressure_limits(m);
    const double w = lim.v1 - lim.v2;
    const double h = 1e-5 * w;
    // Central differences: truncation h²|p'''|/6 and rounding ~eps·β/h are both below 1e-9 of the
    // slope scale 1/r for this h; 1e-7/r leaves two orders of margin.
    const double tol = 1e-7 / r;
    // Points at least 0.05·w (>> h) from the kinks, in all three branches.
    std::vector<double> points = {0.5 * lim.v2, lim.v2 - 0.05 * w, lim.v1 + 0.05 * w, lim.v1 + 0.5};
    for (int k = 1; k < 20; ++k) points.push_back(lim.v2 + 0.05 * k * w);
    INFO("alpha = " << m.alpha << ", beta = " << m.beta << ", H/kappa = " << r);
    for (double v : points) {
      INFO("v = " << v);
      const double fd = (ets::pressure_ratio(m, v + h) - ets::pressure_ratio(m, v - h)) / (2 * h);
      CHECK(std::abs(ets::pressure_ratio_slope(m, v) - fd) <= tol);
    }
  }
}

TEST_CASE("pressure law: Eq. 2 with K = (beta-1)H/(V1-V2)^alpha", "[model][pressure_law]") {
  // SI-sized granule: H = 100 MPa, κ = 10 GPa, Vs of a 0.5 mm-radius sphere.
  const ets::Material m = make_material(1e8, 1e10, 5.0, 3.0);
  const double Vs = 4.0 / 3.0 * std::acos(-1.0) * std::pow(5e-4, 3);
  const ets::PressureLimits lim = ets::pressure_limits(m);
  const double V1 = lim.v1 * Vs, V2 = lim.v2 * Vs;
  const double K = (m.beta - 1.0) * m.hardness / std::pow(V1 - V2, m.alpha);
  // Same expression evaluated in dimensional form: relative 1e-12 covers the rounding of the
  // rescaling by Vs.
  for (double s : {0.1, 0.37, 0.5, 0.81, 0.99}) {
    const double V = V2 + s * (V1 - V2);
    CHECK(ets::mean_pressure(m, V, Vs) ==
          Approx(m.hardness + K * std::pow(V1 - V, m.alpha)).epsilon(1e-12));
  }
  // Outer branches of Eq. 2: P̄ = H̄ above V1, κ(1 − V/Vs) below V2.
  CHECK(ets::mean_pressure(m, 1.2 * Vs, Vs) == Approx(m.hardness).epsilon(1e-12));
  CHECK(ets::mean_pressure(m, 0.9 * Vs, Vs) == Approx(m.bulk_modulus * 0.1).epsilon(1e-12));
  // dP̄/dV = H̄ p'(v)/Vs equals −κ/Vs at V2 (relative 1e-12: rounding).
  CHECK(m.hardness * ets::pressure_ratio_slope(m, lim.v2) / Vs ==
        Approx(-m.bulk_modulus / Vs).epsilon(1e-12));
}

TEST_CASE("pressure law: P is non-increasing in V", "[model][pressure_law]") {
  for (const ets::Material& m : material_set()) {
    const ets::PressureLimits lim = ets::pressure_limits(m);
    const double lo = 0.5 * lim.v2, hi = lim.v1 + 0.1;
    const int n = 20000;
    double prev = ets::pressure_ratio(m, lo);
    bool monotone = true;
    for (int i = 1; i <= n; ++i) {
      const double v = lo + (hi - lo) * i / n;
      const double p = ets::pressure_ratio(m, v);
      // std::pow is not guaranteed monotone to the last ulp: allow 4 ulps of p.
      if (p > prev * (1.0 + 4.0 * 2.2e-16)) monotone = false;
      prev = p;
    }
    INFO("alpha = " << m.alpha << ", beta = " << m.beta);
    CHECK(monotone);
  }
}
