#include "ets/mechanics/potential.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/cell.h"
#include "ets/geometry/neighbor_grid.h"

namespace ets {
namespace {

// The term face jk of C_j adds to f_j; it adds the opposite to f_k.
struct PairTerm {
  int k;
  Vec3 on_j;
};

}  // namespace

double interaction_cutoff(double R, double R0, double R0_max) {
  return R + std::sqrt(std::max(0.0, R * R - R0 * R0 + R0_max * R0_max));
}

PotentialResult evaluate_potential(const PotentialData& data, const std::vector<Vec3>& x) {
  const Container& container = *data.container;
  const std::vector<double>& R0 = *data.R0;
  const std::vector<double>& R = *data.R;
  const std::vector<double>& P = *data.P;
  const int n = static_cast<int>(x.size());

  PotentialResult out;
  out.force.assign(n, Vec3::Zero());
  const double R0_max = n ? *std::max_element(R0.begin(), R0.end()) : 0.0;
  std::vector<double> cutoff(n);
  double cell = 0.0;
  for (int i = 0; i < n; ++i) {
    cutoff[i] = interaction_cutoff(R[i], R0[i], R0_max);
    cell = std::max(cell, cutoff[i]);
  }
  const NeighborGrid grid(x, cell > 0.0 ? cell : 1.0);

  std::vector<std::vector<PairTerm>> pairs(n);
  double sum_force = 0.0;
  std::vector<ClipPlane> planes;
  for (int i = 0; i < n; ++i) {
    planes.clear();
    const Vec3& xi = x[i];
    bool coincident = false;
    grid.for_each_within(xi, cutoff[i], [&](int j) {
      if (j == i) return;
      if (x[j] == xi) {
        coincident = true;
        return;
      }
      const ClipPlane p = radical_plane(xi, R0[i], x[j], R0[j], j);
      if (p.h < R[i]) planes.push_back(p);
    });
    container.wall_planes(xi, R[i], planes);
    const ClippedBall ball = coincident ? ClippedBall{} : clip_ball(R[i], planes);
    if (coincident || !ball.valid) {
      out.valid = false;
      out.energy = std::numeric_limits<double>::infinity();
      return out;
    }
    out.impinged += ball.impinged;
    out.energy += P[i] * ball.removed_volume;
    double Pi = P[i];
    if (data.feedback) {
      const double Vt = (*data.Vt)[i], k = (*data.feedback)[i] * P[i] / Vt;
      const double excess = ball.volume - Vt;
      out.energy += 0.5 * k * excess * excess;
      Pi -= k * excess;
    }
    for (const FaceContact& f : ball.faces) {
      const double PS = Pi * f.area;
      if (is_wall_id(f.id)) {
        const Wall w = wall_of(f.id);
        Vec3 term = -PS * f.n;
        if (w == Wall::Die) {
          const double r = std::hypot(xi.x(), xi.y());
          const Vec3 e_theta(-xi.y() / r, xi.x() / r, 0.0);
          term -= PS * f.centroid.dot(e_theta) / r * e_theta;
        }
        out.force[i] += term;
        out.wall_force[static_cast<int>(w)] += PS;
        const double magnitude = term.norm();
        if (magnitude > 0.0) {
          sum_force += magnitude;
          ++out.contacts;
        }
        continue;
      }
      const int k = f.id;
      const double d = (x[k] - xi).norm();
      const Vec3 on_i = -PS * f.n + PS * f.centroid / d;
      out.force[i] += on_i;
      out.force[k] -= on_i;
      pairs[i].push_back({k, on_i});
    }
  }

  // Pair forces for F̄: the force on the lower index from faces jk and kj together.
  for (int i = 0; i < n; ++i) {
    for (const PairTerm& t : pairs[i]) {
      const auto& other = pairs[t.k];
      const auto back = std::find_if(other.begin(), other.end(),
                                     [&](const PairTerm& u) { return u.k == i; });
      if (back != other.end() && t.k < i) continue;  // counted from the lower index
      const Vec3 on_i = back != other.end() ? Vec3(t.on_j - back->on_j) : t.on_j;
      const double magnitude = on_i.norm();
      if (magnitude > 0.0) {
        sum_force += magnitude;
        ++out.contacts;
      }
    }
  }

  if (data.body_force) {
    for (int i = 0; i < n; ++i) {
      const Vec3& b = (*data.body_force)[i];
      out.force[i] += b;
      out.energy -= b.dot(x[i]);
      const double magnitude = b.norm();
      if (magnitude > 0.0) {
        sum_force += magnitude;
        ++out.contacts;
      }
    }
  }

  for (int i = 0; i < n; ++i) out.max_force = std::max(out.max_force, out.force[i].norm());
  out.mean_force = out.contacts ? sum_force / out.contacts : 0.0;
  const double reference = std::max(out.mean_force, data.force_floor);
  out.residual_ratio = reference > 0.0 ? out.max_force / reference : 0.0;
  return out;
}

}  // namespace ets
