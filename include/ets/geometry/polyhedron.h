#pragma once
// Convex polyhedra as a vertex list and face loops of vertex indices, clipped by half-spaces.
// Coordinates are relative to a caller-chosen origin (the particle centre), which keeps
// cancellation small.
#include <utility>
#include <vector>

#include "ets/geometry/plane.h"

namespace ets {

/// Face id of the faces of the initial bounding box (not a real plane of the model).
inline constexpr int kBoundingFaceId = -1000;

struct PolyFace {
  int id = kBoundingFaceId;  ///< the ClipPlane id that made this face
  Vec3 n;                    ///< outward unit normal
  double h = 0.0;            ///< distance of the face plane from the origin
  int first = 0;             ///< where its loop starts in the polyhedron's loop list
  int size = 0;              ///< loop length, >= 3: counter-clockwise seen from outside
};

class ConvexPolyhedron {
 public:
  /// Vertices closer than this times the scale to a cutting plane count as on it.
  static constexpr double kOnPlaneTolerance = 1e-12;
  /// A plane with h > max_vertex_distance()·(1 + kReachMargin) lies beyond every vertex by
  /// more than rounding and the on-plane tolerance: it can neither cut nor touch a face.
  static constexpr double kReachMargin = 1e-9;
  /// The scale of box(lo, hi): its extent and distance from the origin.
  static double box_scale(const Vec3& lo, const Vec3& hi);

  /// The axis-aligned box [lo, hi] (relative coordinates), faces tagged kBoundingFaceId.
  static ConvexPolyhedron box(const Vec3& lo, const Vec3& hi);

  /// Keeps the part with y·n <= h (n a unit vector). Returns true when the plane cut
  /// something off; otherwise the polyhedron is unchanged, except that a bounding-box face
  /// lying in the plane (same orientation) takes the plane's id, n and h, so a wall that
  /// coincides with the box is still named on its face. Vertices closer than 1e-12·size to
  /// the plane count as on it (size: the box's extent and distance from the origin).
  /// A plane that leaves nothing of positive volume makes the polyhedron empty.
  bool clip(const ClipPlane& plane);

  /// The polyhedron given by its parts: `faces` index `loops`, which index `vertices`, each
  /// loop counter-clockwise seen from outside, with the tolerance scale `scale`. The caller
  /// guarantees a closed convex surface (rebuild_cell, cell_topology.h).
  static ConvexPolyhedron from_parts(std::vector<Vec3> vertices, std::vector<int> loops,
                                     std::vector<PolyFace> faces, double scale);

  bool empty() const { return faces_.empty(); }
  const std::vector<PolyFace>& faces() const { return faces_; }
  /// Every vertex once (a face loop refers to them by index).
  const std::vector<Vec3>& vertices() const { return vertices_; }
  /// The k-th vertex of f's loop, 0 <= k < f.size.
  const Vec3& vertex(const PolyFace& f, int k) const { return vertices_[loops_[f.first + k]]; }
  /// The face loops one after the other (PolyFace::first, size), as indices into vertices().
  const std::vector<int>& loops() const { return loops_; }
  /// f's loop as points.
  std::vector<Vec3> loop(const PolyFace& f) const;
  double volume() const;                 ///< m³ (0 when empty)
  double max_vertex_distance() const;    ///< largest |vertex| (the circumradius seen from 0)

 private:
  std::vector<Vec3> vertices_;
  std::vector<int> loops_;  // the face loops one after the other
  std::vector<PolyFace> faces_;
  double scale_ = 1.0;      // a length of the order of the polyhedron, for tolerances
  double max_r2_ = 0.0;     // the largest |vertex|²

  // Work space of clip(), kept so that a run of clips reuses its memory.
  std::vector<double> dist_;
  std::vector<int> remap_;
  std::vector<int> cap_;
  std::vector<Vec3> next_vertices_;
  std::vector<int> next_loops_;
  std::vector<std::pair<double, int>> by_angle_;
};

}  // namespace ets
