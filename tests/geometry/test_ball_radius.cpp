// The R solve of §4: the inverse of vol(B(R) ∩ C), and the filled rule.
#include <catch2/catch.hpp>

#include <cmath>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/ball_radius.h"

using namespace ets;

namespace {

std::vector<ClipPlane> cube(double a) {
  std::vector<ClipPlane> planes;
  for (int axis = 0; axis < 3; ++axis)
    for (double s : {-1.0, 1.0}) {
      Vec3 n = Vec3::Zero();
      n[axis] = s;
      planes.push_back({n, a, static_cast<int>(planes.size())});
    }
  return planes;
}

}  // namespace

TEST_CASE("R solve inverts the clipped volume from caps to impingement", "[geometry][ball_radius]") {
  const double a = 0.8;  // cube of side 1.6, volume 4.096, circumradius a√3
  const auto planes = cube(a);
  const double V = 8 * a * a * a, Rc = a * std::sqrt(3.0);
  for (double R_true : {0.7, 0.85, 1.0, 1.2, 1.35}) {
    const double Vt = clip_ball(R_true, planes).volume;
    const BallRadius r = solve_ball_radius(planes, V, Rc, Vt, 1.0);
    CHECK_FALSE(r.filled);
    // The solve converges in R to ~1e-14; 1e-12 leaves margin for the flat volume near Rc.
    CHECK(r.R == Approx(R_true).epsilon(1e-12));
    // The shape it returns is the ball at (within 1e-14 of) the solved R: the same volume,
    // free area and faces as clipping again at R, to the solve's tolerance with margin.
    const ClippedBall again = clip_ball(r.R, planes);
    CHECK(r.ball.volume == Approx(again.volume).epsilon(1e-12));
    CHECK(r.ball.free_area == Approx(again.free_area).epsilon(1e-12));
    REQUIRE(r.ball.faces.size() == again.faces.size());
    for (std::size_t f = 0; f < again.faces.size(); ++f)
      CHECK(r.ball.faces[f].area == Approx(again.faces[f].area).epsilon(1e-12));
  }
}

TEST_CASE("the filled rule: Vt within 1e-12 of V fills the cell", "[geometry][ball_radius]") {
  const double a = 0.8;
  const auto planes = cube(a);
  const double V = 8 * a * a * a, Rc = a * std::sqrt(3.0);
  const BallRadius tie = solve_ball_radius(planes, V, Rc, V * (1 - 0.5e-12), 1.0);
  CHECK(tie.filled);
  CHECK(tie.R == Rc);
  CHECK(tie.ball.faces.empty());  // a filled particle has no ball of its own
  const BallRadius below = solve_ball_radius(planes, V, Rc, V * (1 - 1e-6), 1.0);
  CHECK_FALSE(below.filled);
  CHECK(below.R < Rc);
  CHECK(below.R > 0.99 * Rc);  // a millionth of the volume is only the corners
}
