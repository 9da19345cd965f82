#pragma once
// The R solve of ets-model.md §4: the radius at which the truncated ball fills a target volume.
#include <vector>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/plane.h"

namespace ets {

/// Relative margin of the "filled" rule: Vt >= V(1 − kFilledTolerance) means Ω = C. Below V2
/// (and while densifying) Vt = V holds exactly, so without it "filled" is a floating-point tie.
inline constexpr double kFilledTolerance = 1e-12;

struct BallRadius {
  double R = 0.0;       ///< m
  bool filled = false;  ///< Ω = C and R is the circumradius of C
  int iterations = 0;   ///< safeguarded Halley iterations (clips of the ball)
  /// B(0, R') ∩ C at the last radius R' the solve evaluated, within its tolerance (1e-14 R) of
  /// R, so that the caller need not clip the ball once more; empty when filled.
  ClippedBall ball;
};

/// Solves vol(B(0, R) ∩ C) = Vt for R, where C = ∩ {y·n <= h} over `cell_planes` has volume
/// `cell_volume` and circumradius `circumradius` (seen from the centre). `R_guess` starts the
/// safeguarded Halley iteration (∂vol/∂R is the free spherical area, ∂²vol/∂R² its slope);
/// the result is accurate to about 1e-14 relative in R (volume flat near filling: see the
/// .cpp). The iterations share
/// one BallClipper (its face polygons made once, for radii up to 1 % above the first guess).
/// Preconditions: 0 < Vt, 0 < cell_volume.
BallRadius solve_ball_radius(const std::vector<ClipPlane>& cell_planes, double cell_volume,
                             double circumradius, double Vt, double R_guess);

}  // namespace ets
