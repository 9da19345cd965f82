#include "ets/protocol/state_update.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/ball_radius.h"
#include "ets/geometry/cell.h"
#include "ets/parallel.h"
#include "ets/geometry/laguerre.h"
#include "ets/model/pressure_law.h"
#include "ets/model/volume_law.h"

namespace ets {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double relative_change(double before, double after) {
  const double scale = std::max(std::abs(before), std::abs(after));
  return scale > 0.0 ? std::abs(after - before) / scale : 0.0;
}

// The stiffness c of the volume feedback (potential.h) that mimics the R solve: squeezing a
// face by δh loses S·δh of volume, the R solve then grows R by S·δh / A_free, which adds
// 2πR·δR of area to every cap face; the feedback adds c·P̄·S·δh·S_g/Vt to face g. Equal for a
// face of the mean area S̄: c = 2πR·Vt / (S̄·A_free). A particle without contacts responds not
// at all (c = 0); near filling A_free → 0 and c is capped.
double volume_feedback(const ClippedBall& ball, double R, double Vt) {
  constexpr double kMaxFeedback = 30.0;
  if (ball.faces.empty() || !(ball.free_area > 0.0)) return ball.faces.empty() ? 0.0 : kMaxFeedback;
  double S = 0.0;
  for (const FaceContact& f : ball.faces) S += f.area;
  S /= static_cast<double>(ball.faces.size());
  return std::min(kMaxFeedback, 2.0 * M_PI * R * Vt / (S * ball.free_area));
}

}  // namespace

double initial_volume(double R0) { return 4.0 * M_PI * R0 * R0 * R0 / 3.0; }

StateUpdateSummary update_state(const Bed& bed, const Container& container,
                                const Material& material,
                                const std::vector<double>& Vpl_committed, ParticleState& state) {
  StateUpdateSummary out;
  const int n = bed.size();
  const bool first = state.size() != n;
  if (first) {
    state.V.assign(n, 0.0);
    state.P.assign(n, material.hardness);
    state.Vpl = Vpl_committed;
    state.R = bed.R0;
    state.filled.assign(n, 0);
  }
  state.Vt.resize(n);        // derived: a state read back from a file may lack them
  state.feedback.resize(n);

  auto t0 = std::chrono::steady_clock::now();
  const LaguerreCells cells = laguerre_cells(bed.x, bed.R0, container);
  out.seconds_tessellation = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  // The particles before the first empty cell are updated (and its message given), as a
  // serial loop that stops there would do.
  int count = n;
  for (int i = 0; i < n; ++i) {
    const double V = cells.volume[i];
    if (!(V > 0.0)) {
      out.ok = false;
      out.message = "particle " + std::to_string(i) + " has an empty Laguerre cell (V = " +
                    std::to_string(V) + " m^3)";
      count = i;
      break;
    }
  }
  // Each particle in parallel into its own slots; the largest changes are taken serially
  // after, in index order (the same bits for every thread count).
  std::vector<double> change(count), volume_change(count);
#pragma omp parallel for schedule(dynamic, 16) if (count >= kMinParallelParticles)
  for (int i = 0; i < count; ++i) {
    const double V = cells.volume[i];
    const double V0 = initial_volume(bed.R0[i]);
    const double Vs = material.pressure_law_solid_volume(V0);
    const double P = mean_pressure(material, V, Vs);
    const double Vpl = trial_plastic_volume(material, Vpl_committed[i], V, P, Vs);
    const double Vt = target_volume(material, Vpl, P);

    const std::vector<ClipPlane> planes =
        cell_planes(i, bed.x, bed.R0, cells.neighbors[i], container);
    const BallRadius radius = solve_ball_radius(planes, V, cells.circumradius[i], Vt, state.R[i]);

    change[i] = std::max(relative_change(state.P[i], P), relative_change(state.R[i], radius.R));
    const ClippedBall ball = radius.filled ? ClippedBall{} : clip_ball(radius.R, planes);
    const double free_area = radius.filled ? 0.0 : ball.free_area;
    volume_change[i] = std::max(relative_change(state.P[i], P),
                                free_area * std::abs(radius.R - state.R[i]) / Vt);
    state.V[i] = V;
    state.P[i] = P;
    state.Vpl[i] = Vpl;
    state.R[i] = radius.R;
    state.filled[i] = radius.filled;
    state.Vt[i] = Vt;
    state.feedback[i] = radius.filled ? 0.0 : volume_feedback(ball, radius.R, Vt);
  }
  for (int i = 0; i < count; ++i) {
    out.change = std::max(out.change, change[i]);
    out.volume_change = std::max(out.volume_change, volume_change[i]);
  }
  if (!out.ok) return out;
  out.seconds_radius = seconds_since(t0);
  if (first) out.change = out.volume_change = std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace ets
