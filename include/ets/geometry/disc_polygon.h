#pragma once
// The intersection of a disc with a convex polygon in a plane at distance h from a point (the
// ball centre): its area, centroid and the solid angle it subtends. Pure kernel.
#include <vector>

#include <Eigen/Core>

namespace ets {

using Vec2 = Eigen::Vector2d;

struct DiscPolygonResult {
  double area = 0.0;              ///< m²
  Vec2 centroid = Vec2::Zero();   ///< in the plane's coordinates, origin at the disc centre
  double solid_angle = 0.0;       ///< sr, as seen from the point at height h above the origin
  bool disc_inside = false;       ///< the whole disc lies in the polygon (no impingement)
  /// The angle the region's boundary runs along the circle, rad (2π when the disc lies inside).
  double arc_angle = 0.0;
};

/// Disc of radius rho centred at the origin ∩ convex polygon (vertices counter-clockwise).
/// `h` > 0 is the distance of the viewpoint from the plane, R = sqrt(rho² + h²) its distance to
/// the disc rim. An empty polygon (< 3 vertices) gives an empty result.
DiscPolygonResult disc_polygon(double rho, double h, const std::vector<Vec2>& polygon);

}  // namespace ets
