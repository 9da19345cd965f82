#include "ets/mechanics/particle_forces.h"

#include <cmath>

#include "ets/geometry/container.h"

namespace ets {

double particle_forces(const ClippedBall& ball, const Vec3& xi, const std::vector<Vec3>& x, double P,
                       const VolumeFeedback& feedback, std::vector<FaceTerm>& terms) {
  double energy = P * ball.removed_volume;
  double P_eff = P;
  if (feedback.k > 0.0) {
    const double excess = ball.volume - feedback.Vt;
    energy += 0.5 * feedback.k * excess * excess;
    P_eff -= feedback.k * excess;
  }
  for (const FaceContact& f : ball.faces) {
    FaceTerm t;
    t.id = f.id;
    t.pressure_area = P_eff * f.area;
    const double PS = t.pressure_area;
    if (is_wall_id(f.id)) {
      t.on_i = -PS * f.n;
      if (wall_of(f.id) == Wall::Die) {
        const double r = std::hypot(xi.x(), xi.y());
        const Vec3 e_theta(-xi.y() / r, xi.x() / r, 0.0);
        t.on_i -= PS * f.centroid.dot(e_theta) / r * e_theta;
      }
    } else {
      const double d = (x[f.id] - xi).norm();
      t.on_i = -PS * f.n + PS * f.centroid / d;
    }
    terms.push_back(t);
  }
  return energy;
}

}  // namespace ets
