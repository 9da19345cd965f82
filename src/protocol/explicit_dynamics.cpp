#include "ets/protocol/explicit_dynamics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <vector>

#include "ets/error.h"
#include "ets/mechanics/potential.h"
#include "ets/model/pressure_law.h"
#include "ets/number_text.h"
#include "ets/protocol/state_update.h"

namespace ets {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

void ExplicitOptions::validate() const {
  auto bad = [](const char* key, double v, const char* valid) {
    throw InputError("bench explicit", key, format_g(v), valid);
  };
  if (!(density > 0.0)) bad("--density", density, "must be > 0 (kg/m³)");
  if (!(time_step_factor > 0.0 && time_step_factor <= 1.0)) bad("time_step_factor", time_step_factor, "must be in (0, 1]");
  if (!(damping_ratio >= 0.0)) bad("--damping", damping_ratio, "must be >= 0");
  if (!(punch_speed > 0.0 && std::isfinite(punch_speed))) bad("--speed", punch_speed, "must be > 0 (m/s)");
  if (update_every < 1) bad("--update-every", update_every, "must be >= 1");
  if (!(target_solid_fraction > 0.0 && target_solid_fraction < 1.0)) bad("loading.target_solid_fraction", target_solid_fraction, "must be in (0, 1)");
  if (!(tolerance > 0.0 && tolerance < 1.0)) bad("solver.tolerance", tolerance, "must be in (0, 1)");
  if (!(max_seconds >= 0.0)) bad("--max-seconds", max_seconds, "must be >= 0 (0: none)");
}

double contact_stiffness(const Material& m, double P, double R, double V, double Vs) {
  const double slope = std::abs(m.hardness * pressure_ratio_slope(m, V / Vs) / Vs);
  const double disc = M_PI * R * R;
  return 2.0 * M_PI * P * R + slope * disc * disc;
}

ExplicitSummary integrate_explicit(Bed& bed, Container& container, const Material& material,
                                   const std::vector<double>& initial_Vpl,
                                   const ExplicitOptions& o, std::ostream* progress) {
  o.validate();
  const auto t0 = Clock::now();
  ExplicitSummary s;
  const int n = bed.size();
  std::vector<double> Vpl = starting_plastic_volumes(bed, initial_Vpl, "integrate_explicit: initial_Vpl");
  std::vector<double> mass(n), Vs(n);
  double Vtrue = 0.0, mean_R0 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double V0 = initial_volume(bed.R0[i]);
    mass[i] = o.density * V0;
    Vs[i] = material.pressure_law_solid_volume(V0);
    Vtrue += material.true_solid_volume(V0);
    mean_R0 += bed.R0[i] / n;
  }
  const double D0 = Vtrue / container.volume();
  s.initial_solid_fraction = D0;
  if (!(o.target_solid_fraction > D0))
    throw InputError("bench explicit", "loading.target_solid_fraction", format_g(o.target_solid_fraction),
                     "must exceed the initial solid fraction " + format_g(D0));
  const double m_min = *std::min_element(mass.begin(), mass.end());
  const double floor = force_floor(o.tolerance) * material.hardness * mean_R0 * mean_R0;

  ParticleState state;
  double dt = 0.0;
  std::vector<double> damping(n);
  auto update = [&]() {
    const auto t1 = Clock::now();
    const StateUpdateSummary up = update_state(bed, container, material, Vpl, state);
    s.seconds_state += seconds_since(t1);
    ++s.state_updates;
    if (!up.ok) return up.message;
    Vpl = state.Vpl;  // loading is continuous: every update commits
    double k_max = 0.0;
    for (int i = 0; i < n; ++i)
      k_max = std::max(k_max, contact_stiffness(material, state.P[i], state.R[i], state.V[i], Vs[i]));
    dt = o.time_step_factor * std::sqrt(m_min / k_max);
    for (int i = 0; i < n; ++i) damping[i] = 2.0 * o.damping_ratio * std::sqrt(k_max * mass[i]);
    return std::string();
  };
  auto forces = [&]() {
    const PotentialData data{&container, &bed.R0, &state.R, &state.P, nullptr, nullptr, nullptr, floor};
    return evaluate_potential(data, bed.x);
  };
  if (const std::string why = update(); !why.empty()) {
    s.message = "initial state: " + why;
    return s;
  }
  PotentialResult f = forces();
  s.initial_residual_ratio = f.residual_ratio;
  std::vector<Vec3> v(n, Vec3::Zero());
  const double z0 = container.hi.z();
  double work = 0.0, next_report = 0.05;
  std::vector<std::pair<double, double>> energy;  // (W, KE) every 100 steps
  for (;;) {
    if (!f.valid) {
      s.message = "a centre left its cell or the container at step " + std::to_string(s.steps) +
                  ": the punch is too fast or the time step too large";
      break;
    }
    const double D = Vtrue / container.volume();
    if (progress && (D - D0) >= next_report * (o.target_solid_fraction - D0)) {
      char line[200];
      std::snprintf(line, sizeof line, "explicit: D = %.4f  P_upper = %.4g MPa  step %ld  t = %.4g s  dt = %.3g s  %.1f s wall\n",
                    D, f.wall_force[static_cast<int>(Wall::Top)] / container.punch_area() * 1e-6,
                    s.steps, s.simulated_time, dt, seconds_since(t0));
      *progress << line << std::flush;
      next_report += 0.05;
    }
    if (D >= o.target_solid_fraction) {
      s.completed = true;
      break;
    }
    if (o.max_seconds > 0.0 && seconds_since(t0) > o.max_seconds) {
      s.message = "time limit of " + format_g(o.max_seconds) + " s reached at D = " + format_g(D);
      break;
    }
    // Velocity Verlet; the damping of the second half-step is implicit (stable for any c).
    for (int i = 0; i < n; ++i) {
      v[i] += 0.5 * dt * (f.force[i] - damping[i] * v[i]) / mass[i];
      bed.x[i] += dt * v[i];
    }
    const double punch_force = f.wall_force[static_cast<int>(Wall::Top)];
    s.simulated_time += dt;
    container.hi.z() = z0 - o.punch_speed * s.simulated_time;
    work += punch_force * o.punch_speed * dt;
    ++s.steps;
    if (s.steps % o.update_every == 0)
      if (const std::string why = update(); !why.empty()) {
        s.message = "state update at step " + std::to_string(s.steps) + ": " + why;
        break;
      }
    f = forces();
    if (!f.valid) continue;
    double kinetic = 0.0;
    for (int i = 0; i < n; ++i) {
      v[i] = (v[i] + 0.5 * dt * f.force[i] / mass[i]) / (1.0 + 0.5 * dt * damping[i] / mass[i]);
      kinetic += 0.5 * mass[i] * v[i].squaredNorm();
    }
    if (s.steps % 100 == 0) energy.emplace_back(work, kinetic);
  }
  // The end state: the model state of the final positions, and its residual.
  if (f.valid && update().empty()) {
    const PotentialResult r = forces();
    s.residual_ratio = r.residual_ratio;
    s.upper_punch_pressure = r.wall_force[static_cast<int>(Wall::Top)] / container.punch_area();
  }
  s.solid_fraction = Vtrue / container.volume();
  for (const auto& [W, KE] : energy)
    if (W >= 0.01 * work && W > 0.0) s.kinetic_over_work = std::max(s.kinetic_over_work, KE / W);
  s.time_step = dt;
  s.seconds = seconds_since(t0);
  return s;
}

}  // namespace ets
