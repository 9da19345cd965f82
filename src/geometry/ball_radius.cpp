#include "ets/geometry/ball_radius.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>

#include "ets/geometry/ball_clip.h"

namespace ets {

BallRadius solve_ball_radius(const std::vector<ClipPlane>& cell_planes, double cell_volume,
                             double circumradius, double Vt, double R_guess) {
  assert(Vt > 0.0 && cell_volume > 0.0);
  if (Vt >= cell_volume * (1.0 - kFilledTolerance)) return {circumradius, true, 0, {}};

  // vol(B ∩ C) <= vol(B), so the free ball of volume Vt is a lower bound; at the circumradius
  // the ball covers C, which holds more than Vt.
  double lo = std::cbrt(3.0 * Vt / (4.0 * M_PI));
  double hi = circumradius;
  if (lo >= hi) return {circumradius, true, 0, {}};
  // The solve converges in R, not only in volume: near filling vol(R) is flat (∂vol/∂R, the
  // free area, tends to 0), so a volume test would leave R loose by orders of magnitude more
  // than the stagger tolerance it is compared with. Stop when the step or the bracket
  // is below kRadiusTolerance·R, or the volume is exact to rounding. (Session 13 tried keeping
  // R at the last radius evaluated, so that the ball returned is exactly at R: one more of 24
  // stability runs then failed, so R takes the final step.)
  constexpr double kRadiusTolerance = 1e-14;
  constexpr double kVolumeRounding = 1e-16;
  constexpr int kMaxIterations = 200;

  // The face polygons are made once for radii up to a little above the first guess, and again
  // only when an iterate goes beyond (the iterates of a warm start stay within ~1e-3 of it).
  constexpr double kClipperHeadroom = 1e-2;
  double R = std::clamp(R_guess, lo, hi);
  std::optional<BallClipper> clipper;
  BallRadius out;
  for (int it = 1; it <= kMaxIterations; ++it) {
    out.iterations = it;
    if (!clipper || R > clipper->reach())
      clipper.emplace(cell_planes, std::min(hi, R * (1.0 + kClipperHeadroom)));
    out.ball = clipper->clip(R);
    const ClippedBall& b = out.ball;
    const double f = b.volume - Vt;
    if (std::abs(f) <= kVolumeRounding * Vt) break;
    (f > 0.0 ? hi : lo) = R;
    // Halley's step (vol'' = ∂A_free/∂R): cubic convergence, so from a warm start (ΔR of
    // 1e-6–1e-4 R) one step lands within rounding and the next clip confirms it, where Newton
    // needs two. Newton's step where Halley's denominator is not positive or its step leaves
    // the bracket, and bisection where Newton's does too.
    const double A = b.free_area;
    const double denominator = 2.0 * A * A - f * b.free_area_slope;
    auto inside = [&](double r) { return r > lo && r < hi; };
    double next = 0.5 * (lo + hi);
    if (A > 0.0) {
      const double halley = denominator > 0.0 ? R - 2.0 * f * A / denominator : lo - 1.0;
      const double newton = R - f / A;
      if (inside(halley)) next = halley;
      else if (inside(newton)) next = newton;
    }
    if (inside(next) && std::abs(next - R) <= kRadiusTolerance * R) {
      R = next;
      break;
    }
    if (hi - lo <= kRadiusTolerance * hi) break;
    if (it == kMaxIterations) break;
    R = next;
  }
  out.R = R;
  return out;
}

}  // namespace ets
