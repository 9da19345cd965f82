#pragma once
// The particle shape Ω = B(0, R) ∩ {half-spaces}: a ball clipped by the planes of its
// neighbours and walls (ets-model.md §4). Pure kernel; coordinates relative to the ball centre.
#include <limits>
#include <utility>
#include <vector>

#include "ets/geometry/disc_polygon.h"
#include "ets/geometry/plane.h"

namespace ets {

/// One flat face Γ_f = (face of the clipped polyhedron) ∩ B of the particle.
struct FaceContact {
  int id = 0;                      ///< the ClipPlane id
  Vec3 n;                          ///< outward unit normal of the plane
  double h = 0.0;                  ///< distance of the plane from the centre, m
  double area = 0.0;               ///< S_f, m²
  Vec3 centroid = Vec3::Zero();    ///< c_f − x, m
};

struct ClippedBall {
  bool impinged = false;   ///< contact discs meet (the closed-form cap path did not apply)
  double volume = 0.0;     ///< vol(Ω), m³
  /// 4πR³/3 − vol(Ω), m³, computed directly (Σ caps, or Σ_f (R³Ω_f − h_f S_f)/3) so that it
  /// keeps its relative precision when it is small: the energy is built from it.
  double removed_volume = 0.0;
  double free_area = 0.0;  ///< area of the sphere |y| = R inside every half-space, m² (∂vol/∂R)
  /// ∂A_free/∂R = 2 A_free/R − Σ_f h_f Θ_f, m, with Θ_f the angle face f's boundary runs along
  /// its disc's rim (2π for a cap): each rim moves out by R/ρ_f per unit of R, and the solid
  /// angle per unit area there is |h_f|/R³. ∂²vol/∂R², for the R solve's Halley steps.
  double free_area_slope = 0.0;
  std::vector<FaceContact> faces;  ///< one per plane that leaves a face of positive area
};

/// Clips B(0, R) by the half-spaces {y·n <= h}. Planes with h >= R do not touch the ball and
/// are ignored; a plane with h <= −R leaves nothing. When no two contact caps meet (angle
/// test), every face is a full disc and the closed form is used: S = π(R² − h²), c = h·n,
/// vol = 4πR³/3 − Σ caps. Otherwise the ball is clipped exactly: face polygons clipped in each
/// face's plane, disc ∩ polygon areas, centroids and signed solid angles, and
/// vol = Σ h_f S_f / 3 + R·A_free / 3 with A_free = R²(4π χ − Σ Ω_f), χ = 1 when the centre is
/// inside every plane and 0 when not (a centre outside its cell or beyond a wall).
/// `closed_form_caps` false (solver.cap_fast_path = false) takes the exact path for every
/// ball with a contact, caps meeting or not: the same shape, to roundoff, at the exact path's
/// cost.
ClippedBall clip_ball(double R, const std::vector<ClipPlane>& planes, bool closed_form_caps = true);

/// clip_ball for one set of planes at any radius up to `reach`: the R solve clips one cell's
/// ball at several radii. The face polygons of the exact path do not depend on R (ball_clip.cpp)
/// and are made once, at `reach`, on the first clip that needs them; each clip then only
/// intersects them with its discs. `planes` must outlive the clipper.
class BallClipper {
 public:
  BallClipper(const std::vector<ClipPlane>& planes, double reach);
  double reach() const { return reach_; }
  /// clip_ball(R, planes, closed_form_caps) for R <= reach: the same shape, with the rounding
  /// of polygons made at reach (the lines kept and the square around each disc).
  ClippedBall clip(double R, bool closed_form_caps = true);

 private:
  ClippedBall exact(double R);
  void make_polygons();

  double reach_;
  double lowest_h_ = std::numeric_limits<double>::infinity();
  std::vector<const ClipPlane*> cut_;  // the planes with h < reach, in their order
  bool polygons_made_ = false;
  std::vector<std::pair<Vec3, Vec3>> bases_;  // (e1, e2) of each plane of cut_
  std::vector<std::vector<Vec2>> polygons_;   // the face polygon of each plane of cut_
};

/// Volume of one spherical cap of height R − h: π(R − h)²(2R + h)/3.
double cap_volume(double R, double h);

}  // namespace ets
