#pragma once
// A clipping plane seen from a particle centre.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ets {

using Vec3 = Eigen::Vector3d;

/// The half-space {y : (y - x)·n <= h} seen from a point x (the particle centre).
/// `n` is the outward unit normal, `h` the signed distance from x to the plane (m).
/// `id` names what made the plane: a particle index (>= 0) or a wall (< 0, see container.h).
struct ClipPlane {
  Vec3 n;
  double h = 0.0;
  int id = 0;
};

}  // namespace ets
