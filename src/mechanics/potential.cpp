#include "ets/mechanics/potential.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "ets/geometry/ball_clip.h"
#include "ets/mechanics/contact_planes.h"
#include "ets/mechanics/particle_forces.h"
#include "ets/parallel.h"

namespace ets {
namespace {

// The term face jk of C_j adds to f_j; it adds the opposite to f_k.
struct PairTerm {
  int k;
  Vec3 on_j;
};

}  // namespace

VolumeFeedback volume_feedback(const PotentialData& data, int i) {
  if (!data.feedback) return {};
  const double Vt = (*data.Vt)[i];
  return {(*data.feedback)[i] * (*data.P)[i] / Vt, Vt};
}

PotentialResult evaluate_potential(const PotentialData& data, const std::vector<Vec3>& x) {
  const std::vector<double>& P = *data.P;
  const int n = static_cast<int>(x.size());

  PotentialResult out;
  out.force.assign(n, Vec3::Zero());
  const ContactPlanes contacts(*data.container, *data.R0, *data.R, x);

  // The geometry of each particle in parallel, each into its own slot; the sums below then run
  // serially in index order, as a single thread would, so the result has the same bits for
  // every thread count. A particle beyond the first invalid one is not needed (the serial
  // sums stop there) and is skipped once that one is known.
  std::vector<ParticleForces> per(n);
  std::vector<char> ok(n, 1), impinged(n, 0);
  std::atomic<int> first_invalid{n};
#pragma omp parallel
  {
    std::vector<ClipPlane> planes;
#pragma omp for schedule(dynamic, 16)
    for (int i = 0; i < n; ++i) {
      if (i > first_invalid.load(std::memory_order_relaxed)) continue;
      // A centre beyond a wall is no configuration of the model (a ball there loses its volume
      // and, under a body force, would fall without bound): not valid, so line searches back off.
      const bool inside = data.container->contains(x[i]);
      const bool separate = inside && contacts.planes(i, planes);
      const ClippedBall ball = separate ? clip_ball((*data.R)[i], planes) : ClippedBall{};
      if (!separate || !ball.valid) {
        ok[i] = 0;
        lower_to(first_invalid, i);
        continue;
      }
      impinged[i] = ball.impinged;
      per[i] = particle_forces(ball, x[i], x, P[i], volume_feedback(data, i));
    }
  }

  std::vector<std::vector<PairTerm>> pairs(n);
  double sum_force = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!ok[i]) {
      out.valid = false;
      out.energy = std::numeric_limits<double>::infinity();
      return out;
    }
    out.impinged += impinged[i];
    const ParticleForces& pf = per[i];
    out.energy += pf.energy;
    for (const FaceTerm& t : pf.faces) {
      out.force[i] += t.on_i;
      if (is_wall_id(t.id)) {
        out.wall_force[static_cast<int>(wall_of(t.id))] += t.pressure_area;
        const double magnitude = t.on_i.norm();
        if (magnitude > 0.0) {
          sum_force += magnitude;
          ++out.contacts;
        }
        continue;
      }
      out.force[t.id] -= t.on_i;
      pairs[i].push_back({t.id, t.on_i});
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
