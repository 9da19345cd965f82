#include "ets/mechanics/potential.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>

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
  std::optional<ContactPlanes> contacts;
  if (!data.shapes) contacts.emplace(*data.container, *data.R0, *data.R, x, data.neighbors);

  // One parallel region (each region ends in a barrier, which costs a time slice when another
  // process holds a core). In it: the geometry of each particle, its face terms appended to its
  // thread's buffer (one growing list per thread, not one allocation per particle); the faces
  // of other cells that act on each particle, gathered by a counting sort; then each
  // particle's force, summed from its own faces and its neighbours' in the order a serial loop
  // over cells adds them, and its shares of the sums (F̄, wall forces). Only the sums over
  // particles run serially, in index order, so the result has the same bits for every thread
  // count. A particle beyond the first invalid one is not needed (the sums stop there) and is
  // skipped once that one is known.
  struct Slot {       // particle i's geometry: its energy and where its face terms are
    double energy = 0.0;
    int begin = 0, count = 0;  // terms[owner][begin, begin + count)
    short owner = 0;           // the thread that computed it
    bool ok = true, impinged = false;
  };
  struct Faces {      // the face terms of one particle
    const FaceTerm* first;
    const FaceTerm* last;
    const FaceTerm* begin() const { return first; }
    const FaceTerm* end() const { return last; }
  };
  struct Incoming {
    int cell;         // the cell j whose face acts on the particle
    const Vec3* on;   // that face's term on j (the particle gets −on)
  };
  struct Shares {     // particle i's part of the serial sums
    std::array<double, kWallCount> wall_force{};
    double wall_magnitude = 0.0, pair_magnitude = 0.0;
    int wall_contacts = 0, pair_contacts = 0;
  };
  std::vector<Slot> slots(n);
  std::vector<ThreadBuffer<std::vector<FaceTerm>>> terms;  // per thread: its particles' face terms
  auto faces_of = [&](int j) {
    const FaceTerm* first = terms[slots[j].owner].value.data() + slots[j].begin;
    return Faces{first, first + slots[j].count};
  };
  std::vector<Shares> shares(n);
  std::vector<int> incoming_start(n + 1, 0);
  std::vector<Incoming> incoming;
  // per thread: its faces towards each particle, then where they go
  std::vector<ThreadBuffer<std::vector<int>>> towards;
  std::atomic<int> first_invalid{n};
#pragma omp parallel if (n >= kMinParallelParticles)
  {
    const int threads = team_size(), t = thread_index();
#pragma omp single
    {
      terms.resize(threads);
      towards.resize(threads);
    }
    std::vector<FaceTerm>& own_terms = terms[t].value;
    // Room for a dense bed's faces (≈ 14 per particle at D 0.77) of an even share of particles.
    constexpr int kFacesPerParticle = 16;
    own_terms.reserve(static_cast<std::size_t>(kFacesPerParticle) * (n / threads + 1));
    std::vector<ClipPlane> planes;
#pragma omp for schedule(dynamic, 16)
    for (int i = 0; i < n; ++i) {
      if (i > first_invalid.load(std::memory_order_relaxed)) continue;
      // A centre beyond a wall is no configuration of the model (a ball there loses its volume
      // and, under a body force, would fall without bound): not valid, so line searches back off.
      // (Tried, session 12: Π of the ball cut by the wall at h < 0, finite and smooth across the
      // wall; at D 0.82 the frozen passes then found minima beyond the punches; docs/model.md.)
      const bool inside = data.container->contains(x[i]);
      const bool separate = inside && (data.shapes || contacts->planes(i, planes));
      ClippedBall clipped;
      if (separate && !data.shapes) clipped = clip_ball((*data.R)[i], planes, data.cap_fast_path);
      const ClippedBall& ball = data.shapes ? (*data.shapes)[i] : clipped;
      Slot& s = slots[i];
      if (!separate) {
        s.ok = false;
        lower_to(first_invalid, i);
        continue;
      }
      s.impinged = ball.impinged;
      s.owner = static_cast<short>(t);
      s.begin = static_cast<int>(own_terms.size());
      s.energy = particle_forces(ball, x[i], x, P[i], volume_feedback(data, i), own_terms);
      s.count = static_cast<int>(own_terms.size()) - s.begin;
    }
    // (the barrier of the loop above makes every slot, buffer and first_invalid visible here;
    // the buffers no longer grow, so pointers into them stay valid)
    if (first_invalid.load(std::memory_order_relaxed) == n) {
      // The incoming faces, grouped by the particle they act on and in ascending order of the
      // cell that has them: each thread counts and then places the faces of one contiguous
      // block of cells, the blocks in thread order.
      const Block own = thread_block(n);
      std::vector<int>& mine = towards[t].value;
      mine.assign(n, 0);
      for (int j = own.begin; j < own.end; ++j)
        for (const FaceTerm& f : faces_of(j))
          if (!is_wall_id(f.id)) ++mine[f.id];
#pragma omp barrier
#pragma omp for schedule(static)
      for (int k = 0; k < n; ++k) {
        int total = 0;
        for (int u = 0; u < threads; ++u) total += towards[u].value[k];
        incoming_start[k + 1] = total;
      }
#pragma omp single
      {
        for (int k = 0; k < n; ++k) incoming_start[k + 1] += incoming_start[k];
        incoming.resize(incoming_start[n]);
      }
#pragma omp for schedule(static)
      for (int k = 0; k < n; ++k) {
        int next = incoming_start[k];
        for (int u = 0; u < threads; ++u) {
          const int count = towards[u].value[k];
          towards[u].value[k] = next;
          next += count;
        }
      }
      for (int j = own.begin; j < own.end; ++j)
        for (const FaceTerm& f : faces_of(j))
          if (!is_wall_id(f.id)) incoming[mine[f.id]++] = {j, &f.on_i};
#pragma omp barrier
#pragma omp for schedule(dynamic, 32)
      for (int i = 0; i < n; ++i) {
        // f_i as a serial loop over cells adds it: minus the terms of the cells j < i that
        // have a face towards i, plus the terms of i's own faces, minus those of cells j > i.
        Vec3 force = Vec3::Zero();
        int s = incoming_start[i];
        for (; s < incoming_start[i + 1] && incoming[s].cell < i; ++s) force -= *incoming[s].on;
        for (const FaceTerm& f : faces_of(i)) force += f.on_i;
        for (; s < incoming_start[i + 1]; ++s) force -= *incoming[s].on;
        out.force[i] = force;

        // A wall face adds its own term to F̄; a pair its force on the lower index from faces
        // jk and kj together, at the face of the lower index (or at the only face, where one
        // cell has it).
        Shares& sh = shares[i];
        const Incoming* const in_first = incoming.data() + incoming_start[i];
        const Incoming* const in_last = incoming.data() + incoming_start[i + 1];
        for (const FaceTerm& f : faces_of(i)) {
          if (is_wall_id(f.id)) {
            sh.wall_force[static_cast<int>(wall_of(f.id))] += f.pressure_area;
            const double m = f.on_i.norm();
            if (m > 0.0) {
              sh.wall_magnitude += m;
              ++sh.wall_contacts;
            }
            continue;
          }
          // The face of cell f.id towards i, if it has one: among i's incoming faces, which
          // are in ascending cell order (and near at hand, unlike f.id's own list).
          const Incoming* back = std::lower_bound(
              in_first, in_last, f.id, [](const Incoming& u, int j) { return u.cell < j; });
          const bool paired = back != in_last && back->cell == f.id;
          if (paired && f.id < i) continue;  // counted from the lower index
          const double m = (paired ? Vec3(f.on_i - *back->on) : f.on_i).norm();
          if (m > 0.0) {
            sh.pair_magnitude += m;
            ++sh.pair_contacts;
          }
        }
      }
    }
    // Each buffer freed by the thread that allocated it (a free into another thread's malloc
    // arena takes that arena's lock); the incoming terms point into them.
#pragma omp barrier
    std::vector<FaceTerm>().swap(own_terms);
  }
  if (first_invalid.load() < n) {  // the serial sums stop at the first invalid particle
    for (int i = 0; slots[i].ok; ++i) out.impinged += slots[i].impinged;
    out.valid = false;
    out.energy = std::numeric_limits<double>::infinity();
    return out;
  }

  // The sums over particles, serially in index order (F̄: walls first, then pairs).
  double sum_force = 0.0;
  for (int i = 0; i < n; ++i) {
    out.impinged += slots[i].impinged;
    out.energy += slots[i].energy;
    for (int w = 0; w < kWallCount; ++w) out.wall_force[w] += shares[i].wall_force[w];
    sum_force += shares[i].wall_magnitude;
    out.contacts += shares[i].wall_contacts;
  }
  for (int i = 0; i < n; ++i) {
    sum_force += shares[i].pair_magnitude;
    out.contacts += shares[i].pair_contacts;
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
