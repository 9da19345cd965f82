#pragma once
// The die or box that holds the bed (ets-model.md §5). SI units: m.
#include <vector>

#include "ets/geometry/plane.h"

namespace ets {

enum class ContainerShape { Cylinder, Box };

/// The walls. A wall's ClipPlane id is wall_id(w) < 0.
enum class Wall : int { XLow = 0, XHigh, YLow, YHigh, Bottom, Top, Die };
inline constexpr int kWallCount = 7;
constexpr int wall_id(Wall w) { return -1 - static_cast<int>(w); }
constexpr bool is_wall_id(int id) { return id < 0 && id >= -kWallCount; }
constexpr Wall wall_of(int id) { return static_cast<Wall>(-1 - id); }

/// A cylindrical die (axis x = y = 0, radius `radius`, punches at z = lo.z and z = hi.z) or a
/// box [lo, hi]. Plain value; the load stepping moves its walls.
struct Container {
  ContainerShape shape = ContainerShape::Cylinder;
  double radius = 0.0;  ///< die radius Rd (cylinder only), m
  Vec3 lo = Vec3::Zero();  ///< box: lower corner; cylinder: (−Rd, −Rd, Zbot)
  Vec3 hi = Vec3::Zero();  ///< box: upper corner; cylinder: (Rd, Rd, Ztop)

  static Container cylinder(double radius, double z_bottom, double z_top);
  static Container box(const Vec3& lo, const Vec3& hi);

  double volume() const;          ///< m³
  double punch_area() const;      ///< area of the top (= bottom) wall, m²
  double side_wall_area() const;  ///< die wall 2π·Rd·H, or the four box side walls, m²

  /// Appends the walls seen from x whose plane lies closer than `cutoff` (h < cutoff).
  /// The die wall is the tangent plane at the point nearest x (normal e_r, h = Rd − r);
  /// a point on the axis has no die plane (§5 [choice]).
  void wall_planes(const Vec3& x, double cutoff, std::vector<ClipPlane>& out) const;

  /// True when x lies strictly inside.
  bool contains(const Vec3& x) const;
  /// The index of the first point that does not lie strictly inside, or −1 when all do.
  int first_outside(const std::vector<Vec3>& x) const;
};

}  // namespace ets
