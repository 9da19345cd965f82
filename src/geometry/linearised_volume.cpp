#include "ets/geometry/linearised_volume.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/polyhedron.h"

namespace ets {
namespace {

// How far wall `w` moved outward (along its outward normal) from `then` to `now`, m.
double wall_shift(int id, const Container& then, const Container& now) {
  switch (wall_of(id)) {
    case Wall::XLow: return then.lo.x() - now.lo.x();
    case Wall::XHigh: return now.hi.x() - then.hi.x();
    case Wall::YLow: return then.lo.y() - now.lo.y();
    case Wall::YHigh: return now.hi.y() - then.hi.y();
    case Wall::Bottom: return then.lo.z() - now.lo.z();
    case Wall::Top: return now.hi.z() - then.hi.z();
    case Wall::Die: return now.radius - then.radius;
  }
  return 0.0;
}

}  // namespace

VolumeReference volume_reference(int i, const std::vector<Vec3>& x, CellGeometry cell,
                                 const Container& container) {
  VolumeReference ref;
  ref.x = x[i];
  ref.face_x.reserve(cell.faces.size());
  for (const CellFace& f : cell.faces) ref.face_x.push_back(f.id >= 0 ? x[f.id] : Vec3::Zero());
  ref.cell = std::move(cell);
  ref.container = container;
  return ref;
}

LinearisedVolume linearise_volume(const VolumeReference& ref, const Vec3& xi,
                                  const std::vector<Vec3>& x, const Container& now) {
  LinearisedVolume out;
  const Vec3 dxi = xi - ref.x;
  double dV = 0.0, second = 0.0;
  for (std::size_t k = 0; k < ref.cell.faces.size(); ++k) {
    const CellFace& f = ref.cell.faces[k];
    const double reach = 0.5 * f.perimeter;  // >= the distance of any face point from c
    double sigma = 0.0;  // the largest normal shift of a face point, relative to x_i
    if (f.id >= 0) {
      // The radical plane seen from i moves at y by ((x_j − y)·δx_j + (y − x_i)·δx_i)/d.
      const Vec3& xj = ref.face_x[k];
      const Vec3 dxj = x[f.id] - xj;
      const double d = (xj - ref.x).norm();
      dV += f.area / d * ((xj - f.centroid).dot(dxj) + (f.centroid - ref.x).dot(dxi));
      sigma = (dxj - dxi).norm() * ((xj - f.centroid).norm() + reach) / d;
    } else if (is_wall_id(f.id)) {
      const double shift = wall_shift(f.id, ref.container, now);
      dV += f.area * shift;
      sigma = std::abs(shift - f.n.dot(dxi));
      if (wall_of(f.id) == Wall::Die) {
        // The tangent plane {y·e_r = Rd} turns by δθ = e_θ·δx_i/r_i: y moves by −(y·e_θ)δθ.
        const double r = std::hypot(ref.x.x(), ref.x.y());
        const Vec3 e_theta(-ref.x.y() / r, ref.x.x() / r, 0.0);
        const double turn = e_theta.dot(dxi) / r;
        dV -= f.area * f.centroid.dot(e_theta) * turn;
        sigma += (f.centroid.norm() + reach) * std::abs(turn);
      }
    } else {
      // A face of the bounding box (kBoundingFaceId): fixed in space.
      sigma = std::abs(f.n.dot(dxi));
    }
    second += f.perimeter * sigma * sigma;
    out.max_shift = std::max(out.max_shift, sigma);
  }
  out.volume = ref.cell.volume + dV;
  out.bound = kSecondOrder * second;
  out.circumradius = ref.cell.circumradius + kVertexShift * out.max_shift;
  return out;
}

double unseen_plane_bound(const VolumeReference& ref, const LinearisedVolume& lin,
                          const std::vector<ClipPlane>& planes) {
  const double slack = kVertexShift * lin.max_shift;
  const double rho = lin.circumradius;
  double bound = 0.0;
  for (const ClipPlane& p : planes) {
    if (!(p.h < lin.circumradius)) continue;  // beyond every point of the cell
    const bool face = std::any_of(ref.cell.faces.begin(), ref.cell.faces.end(),
                                  [&](const CellFace& f) { return f.id == p.id; });
    if (face) continue;
    double extent = 0.0;
    for (const Vec3& v : ref.cell.vertices) extent = std::max(extent, v.dot(p.n));
    const double depth = extent + slack - p.h;
    if (!(depth > 0.0)) continue;
    // The part cut off lies in B(x_i, ρ) beyond the plane, within `depth` of it: in the cap of
    // B beyond h, and in a slab whose sections of B are at most π(ρ² − h²) (h > 0).
    const double h = std::max(p.h, -rho);
    const double section = M_PI * (h > 0.0 ? rho * rho - h * h : rho * rho);
    bound += std::min(cap_volume(rho, h), depth * section);
  }
  return bound;
}

}  // namespace ets
