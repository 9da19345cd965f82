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
  const ContactPlanes contacts(*data.container, *data.R0, *data.R, x, data.neighbors);

  // One parallel region (each region ends in a barrier, which costs a time slice when another
  // process holds a core): first the geometry of each particle into its own slot, then each
  // particle's force, gathered from its own faces and its neighbours' in the order a serial
  // loop over cells adds them, and the magnitude each of its faces adds to F̄ (0: none). The
  // sums below run serially in index order. So the result has the same bits for every thread
  // count. A particle beyond the first invalid one is not
  // needed (the serial sums stop there) and is skipped once that one is known.
  std::vector<ParticleForces> per(n);
  std::vector<char> ok(n, 1), impinged(n, 0);
  std::vector<std::vector<double>> magnitude(n);
  struct Incoming {
    int cell;         // the cell j whose face acts on the particle
    const Vec3* on;   // that face's term on j (the particle gets −on)
  };
  std::vector<int> incoming_start(n + 1, 0);
  std::vector<Incoming> incoming;
  std::atomic<int> first_invalid{n};
#pragma omp parallel if (n >= kMinParallelParticles)
  {
    std::vector<ClipPlane> planes;
#pragma omp for schedule(dynamic, 16)
    for (int i = 0; i < n; ++i) {
      if (i > first_invalid.load(std::memory_order_relaxed)) continue;
      // A centre beyond a wall is no configuration of the model (a ball there loses its volume
      // and, under a body force, would fall without bound): not valid, so line searches back off.
      const bool inside = data.container->contains(x[i]);
      const bool separate = inside && contacts.planes(i, planes);
      const ClippedBall ball = separate ? clip_ball((*data.R)[i], planes, data.cap_fast_path) : ClippedBall{};
      if (!separate || !ball.valid) {
        ok[i] = 0;
        lower_to(first_invalid, i);
        continue;
      }
      impinged[i] = ball.impinged;
      per[i] = particle_forces(ball, x[i], x, P[i], volume_feedback(data, i));
    }
    // (the barrier of the loop above makes every slot and first_invalid visible here)
    if (first_invalid.load(std::memory_order_relaxed) == n) {
#pragma omp single
      {
        // The faces of other cells that act on each particle, grouped by that particle and in
        // ascending order of the cell that has them: the order in which a serial loop over
        // cells subtracts them from its force.
        for (int j = 0; j < n; ++j)
          for (const FaceTerm& t : per[j].faces)
            if (!is_wall_id(t.id)) ++incoming_start[t.id + 1];
        for (int k = 0; k < n; ++k) incoming_start[k + 1] += incoming_start[k];
        incoming.resize(incoming_start[n]);
        std::vector<int> next(incoming_start.begin(), incoming_start.end() - 1);
        for (int j = 0; j < n; ++j)
          for (const FaceTerm& t : per[j].faces)
            if (!is_wall_id(t.id)) incoming[next[t.id]++] = {j, &t.on_i};
      }
#pragma omp for schedule(dynamic, 32)
      for (int i = 0; i < n; ++i) {
        // f_i as a serial loop over cells adds it: minus the terms of the cells j < i that
        // have a face towards i, plus the terms of i's own faces, minus those of cells j > i.
        Vec3 force = Vec3::Zero();
        int s = incoming_start[i];
        for (; s < incoming_start[i + 1] && incoming[s].cell < i; ++s) force -= *incoming[s].on;
        for (const FaceTerm& t : per[i].faces) force += t.on_i;
        for (; s < incoming_start[i + 1]; ++s) force -= *incoming[s].on;
        out.force[i] = force;

        // A wall face adds its own term to F̄; a pair its force on the lower index from faces
        // jk and kj together, at the face of the lower index (or at the only face, where one
        // cell has it).
        const std::vector<FaceTerm>& faces = per[i].faces;
        magnitude[i].assign(faces.size(), 0.0);
        for (std::size_t f = 0; f < faces.size(); ++f) {
          const FaceTerm& t = faces[f];
          if (is_wall_id(t.id)) {
            magnitude[i][f] = t.on_i.norm();
            continue;
          }
          const std::vector<FaceTerm>& other = per[t.id].faces;
          const auto back = std::find_if(other.begin(), other.end(),
                                         [&](const FaceTerm& u) { return u.id == i; });
          if (back != other.end() && t.id < i) continue;  // counted from the lower index
          magnitude[i][f] = (back != other.end() ? Vec3(t.on_i - back->on_i) : t.on_i).norm();
        }
      }
    }
  }
  if (first_invalid.load() < n) {  // the serial sums stop at the first invalid particle
    for (int i = 0; ok[i]; ++i) out.impinged += impinged[i];
    out.valid = false;
    out.energy = std::numeric_limits<double>::infinity();
    return out;
  }

  // The remaining sums, serially in index order (F̄: walls first, then pairs).
  double sum_force = 0.0;
  for (int i = 0; i < n; ++i) {
    out.impinged += impinged[i];
    const ParticleForces& pf = per[i];
    out.energy += pf.energy;
    for (std::size_t f = 0; f < pf.faces.size(); ++f) {
      const FaceTerm& t = pf.faces[f];
      if (!is_wall_id(t.id)) continue;
      out.wall_force[static_cast<int>(wall_of(t.id))] += t.pressure_area;
      if (magnitude[i][f] > 0.0) {
        sum_force += magnitude[i][f];
        ++out.contacts;
      }
    }
  }
  for (int i = 0; i < n; ++i)
    for (std::size_t f = 0; f < per[i].faces.size(); ++f)
      if (!is_wall_id(per[i].faces[f].id) && magnitude[i][f] > 0.0) {
        sum_force += magnitude[i][f];
        ++out.contacts;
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
