#include "ets/protocol/state_update.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/ball_radius.h"
#include "ets/geometry/cell.h"
#include "ets/parallel.h"
#include "ets/geometry/laguerre.h"
#include "ets/geometry/linearised_volume.h"
#include "ets/geometry/neighbor_grid.h"
#include "ets/mechanics/contact_planes.h"
#include "ets/model/pressure_law.h"
#include "ets/model/volume_law.h"

namespace ets {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double relative_change(double before, double after) {
  const double scale = std::max(std::abs(before), std::abs(after));
  return scale > 0.0 ? std::abs(after - before) / scale : 0.0;
}

// The stiffness c of the volume feedback (potential.h) that mimics the R solve: squeezing a
// face by δh loses S·δh of volume, the R solve then grows R by S·δh / A_free, which adds
// 2πR·δR of area to every cap face; the feedback adds c·P̄·S·δh·S_g/Vt to face g. Equal for a
// face of the mean area S̄: c = 2πR·Vt / (S̄·A_free). A particle without contacts responds not
// at all (c = 0); near filling A_free → 0 and c is capped.
double volume_feedback(const ClippedBall& ball, double R, double Vt) {
  constexpr double kMaxFeedback = 30.0;
  if (ball.faces.empty() || !(ball.free_area > 0.0)) return ball.faces.empty() ? 0.0 : kMaxFeedback;
  double S = 0.0;
  for (const FaceContact& f : ball.faces) S += f.area;
  S /= static_cast<double>(ball.faces.size());
  return std::min(kMaxFeedback, 2.0 * M_PI * R * Vt / (S * ball.free_area));
}

// What the state of one particle needs of its cell: V, the planes that clip its ball, and the
// circumradius (the upper end of the R bracket). A particle that skipped its cell has its R
// already (solved in the skip test).
struct CellInput {
  double V = 0.0;
  double circumradius = 0.0;
  std::vector<ClipPlane> planes;
  bool skipped = false;
  BallRadius radius;
};

// The planes of C_i for the R solve, picked from the `planes` it was clipped or rebuilt from
// (radical planes of the candidates, then every wall): the neighbours across its faces of
// positive area in index order, then every wall, as cell_planes gives them after a CGAL
// tessellation (the same bits: each radical plane is made from the same two centres).
std::vector<ClipPlane> face_planes(const ConvexPolyhedron& cell,
                                   const std::vector<ClipPlane>& planes) {
  std::vector<int> nb;
  for (const PolyFace& f : cell.faces()) {
    Vec3 moment;
    if (f.id >= 0 && twice_face_area(cell, f, moment) > 0.0) nb.push_back(f.id);
  }
  std::sort(nb.begin(), nb.end());
  std::vector<ClipPlane> out;
  out.reserve(nb.size() + kWallCount);
  for (int j : nb)
    out.push_back(*std::find_if(planes.begin(), planes.end(),
                                [j](const ClipPlane& p) { return p.id == j; }));
  for (const ClipPlane& p : planes)
    if (p.id < 0) out.push_back(p);
  return out;
}

// The exact cell of i from the particles within the interaction cutoff of a trial
// circumradius ρ: a particle beyond it has h >= ρ (contact_planes.h), so when the clipped cell
// (a superset of C_i) has circumradius <= ρ no other plane can cut it and it is C_i. When
// C_i itself lies within ρ the first clip is C_i (a convex superset that met the sphere |y| = ρ
// outside C_i would contain points of the sphere that C_i lacks). Else ρ grows towards the
// circumradius found, at most doubling (a cell left open reaches the bounding box), and the
// next cell, clipped by more planes, is no larger. ρ starts at R0_i at least, so it grows.
//
// With a `topology` (the combinatorics of this cell at an earlier update), the cell is first
// rebuilt from it, which gives the clipped cell when it succeeds (cell_topology.h); a cell
// that had to be clipped leaves its own topology there. `rebuilt` says which the cell was,
// `planes` holds the planes of the last gathering.
ConvexPolyhedron local_cell(int i, const Bed& bed, const NeighborGrid& grid, double R0_max,
                            double rho, const Container& container, CellTopology* topology,
                            std::vector<ClipPlane>& planes, char& rebuilt) {
  rho = std::max(rho, bed.R0[i]);
  const auto [lo, hi] = cell_bounds(bed.x[i], container);
  for (;;) {
    std::vector<int> candidates;
    bool coincident = false;
    grid.for_each_within(bed.x[i], interaction_cutoff(rho, bed.R0[i], R0_max), [&](int j) {
      if (j == i) return;
      if (bed.x[j] == bed.x[i]) coincident = true;
      else candidates.push_back(j);
    });
    if (coincident) return {};  // no plane between them: an empty cell, reported as such
    planes = cell_planes(i, bed.x, bed.R0, candidates, container);
    ConvexPolyhedron cell;
    rebuilt = topology && rebuild_cell(*topology, planes, lo, hi, cell);
    if (!rebuilt) cell = cell_polyhedron(bed.x[i], planes, container);
    const double circumradius = cell.max_vertex_distance();
    if (cell.empty() || circumradius <= rho || !std::isfinite(circumradius)) {
      if (topology && !rebuilt) *topology = cell_topology(cell);
      return cell;
    }
    rho = std::min(1.25 * circumradius, 2.0 * rho);
  }
}

// The volume above which the state of a particle does not depend on V (§2–§4): P̄ = H̄ for
// V >= V1, the trial Vpl is Vpl^n for V >= Vpl^n (1 − H̄/κ), and it does not fill its cell
// while Vt < V (1 − kFilledTolerance). A relative margin far above rounding makes each of
// these tests come out the same on V_lin and on any V above V_lin − bound.
double critical_volume(const Material& m, double Vpl_committed, double Vs) {
  constexpr double kMargin = 1e-9;
  const double V1 = pressure_limits(m).v1 * Vs;
  const double fill = target_volume(m, Vpl_committed, m.hardness) / (1.0 - kFilledTolerance);
  return std::max(V1, fill) * (1.0 + kMargin);
}

// The skip test of particle i: true (and `in` filled) when V_lin − bound lies above the
// critical volume and the R solve from the planes within the interaction cutoff of the
// estimated circumradius ρ ends inside ρ (then no other plane cuts the ball: R is exact).
bool skip_cell(int i, const Bed& bed, const Container& container, const Material& material,
               double Vpl_committed, double R_guess, const VolumeReference& ref,
               const NeighborGrid& grid, double R0_max, CellInput& in) {
  const LinearisedVolume lin = linearise_volume(ref, bed.x[i], bed.x, container);
  if (!(lin.max_shift <= kMaxRelativeShift * bed.R0[i])) return false;
  const double Vs = material.pressure_law_solid_volume(initial_volume(bed.R0[i]));
  const double Vc = critical_volume(material, Vpl_committed, Vs);
  if (!(lin.volume - lin.bound > Vc)) return false;

  const double rho = lin.circumradius;
  std::vector<ClipPlane> planes;
  if (!planes_within(i, bed.x, bed.R0, grid, interaction_cutoff(rho, bed.R0[i], R0_max), rho,
                     container, planes))
    return false;
  if (!(lin.volume - lin.bound - unseen_plane_bound(ref, lin, planes) > Vc)) return false;

  const double P = mean_pressure(material, lin.volume, Vs);
  const double Vpl = trial_plastic_volume(material, Vpl_committed, lin.volume, P, Vs);
  const double Vt = target_volume(material, Vpl, P);
  // R within 1e-9 of ρ: the root may lie beyond ρ, where planes left out could cut the ball.
  constexpr double kInside = 1.0 - 1e-9;
  const BallRadius radius = solve_ball_radius(planes, lin.volume, rho, Vt, R_guess);
  if (radius.filled || !(radius.R < kInside * rho)) return false;
  in = CellInput{lin.volume, rho, std::move(planes), true, radius};
  return true;
}

}  // namespace

double initial_volume(double R0) { return 4.0 * M_PI * R0 * R0 * R0 / 3.0; }

std::vector<double> starting_plastic_volumes(const Bed& bed, std::vector<double> given,
                                             const std::string& what) {
  if (given.empty()) {
    given.reserve(bed.size());
    for (double R0 : bed.R0) given.push_back(initial_volume(R0));
  } else if (static_cast<int>(given.size()) != bed.size()) {
    throw std::invalid_argument(what + " has " + std::to_string(given.size()) + " entries for " +
                                std::to_string(bed.size()) + " particles");
  }
  return given;
}

StateUpdateSummary update_state(const Bed& bed, const Container& container,
                                const Material& material,
                                const std::vector<double>& Vpl_committed, ParticleState& state,
                                const StateUpdateOptions& options) {
  VolumeCache* const cache = options.cache;
  StateUpdateSummary out;
  const int n = bed.size();
  const bool first = state.size() != n;
  if (first) {
    state.V.assign(n, 0.0);
    state.P.assign(n, material.hardness);
    state.Vpl = Vpl_committed;
    state.R = bed.R0;
    state.filled.assign(n, 0);
  }
  // Seeds of local cells: the circumradii of the last update (a state read back from a file
  // lacks them, as it lacks the derived Vt and feedback).
  const bool seeded = options.local_cells && static_cast<int>(state.circumradius.size()) == n;
  state.Vt.resize(n);
  state.feedback.resize(n);
  state.circumradius.resize(n);

  auto t0 = std::chrono::steady_clock::now();
  std::vector<CellInput> cells(n);
  std::vector<char> exact(n, 1), rebuilt(n, 0);
  const bool cached = cache && static_cast<int>(cache->references.size()) == n;
  std::vector<CellTopology>* const topologies = options.topologies;
  if (topologies) topologies->resize(n);
  const double R0_max = n > 0 ? *std::max_element(bed.R0.begin(), bed.R0.end()) : 0.0;
  std::optional<NeighborGrid> grid;
  // A cell of 3·R0_max holds the interaction cutoff of a typical circumradius (≈ 1.5 R0).
  if (cached || seeded) grid.emplace(bed.x, 3.0 * R0_max);
  if (cached) {
#pragma omp parallel for schedule(dynamic, 16) if (n >= kMinParallelParticles)
    for (int i = 0; i < n; ++i) {
      exact[i] = !skip_cell(i, bed, container, material, Vpl_committed[i], state.R[i],
                            cache->references[i], *grid, R0_max, cells[i]);
    }
  }
  const int need = static_cast<int>(std::count(exact.begin(), exact.end(), 1));
  if (!seeded && (!cached || need > kRetessellateShare * n)) {
    // One tessellation gives every cell exactly: the skipped particles are redone with theirs.
    LaguerreCells all = laguerre_cells(bed.x, bed.R0, container);
    out.tessellated = true;
    if (cache) cache->references.resize(n);
#pragma omp parallel for schedule(dynamic, 16) if (n >= kMinParallelParticles)
    for (int i = 0; i < n; ++i) {
      exact[i] = 1;
      cells[i] = CellInput{all.volume[i], all.circumradius[i],
                           cell_planes(i, bed.x, bed.R0, all.neighbors[i], container), false, {}};
      if (cache) {
        cache->references[i] = volume_reference(
            i, bed.x, CellGeometry{all.volume[i], all.circumradius[i], std::move(all.faces[i]),
                         std::move(all.vertices[i])},
            container);
      }
    }
  } else {
    if (cache) cache->references.resize(n);
#pragma omp parallel for schedule(dynamic, 16) if (n >= kMinParallelParticles)
    for (int i = 0; i < n; ++i) {
      if (!exact[i]) continue;
      const double seed = seeded ? state.circumradius[i] : cache->references[i].cell.circumradius;
      CellTopology* topology = topologies ? &(*topologies)[i] : nullptr;
      std::vector<ClipPlane> planes;
      const ConvexPolyhedron cell = local_cell(i, bed, *grid, R0_max, kCellSeedMargin * seed,
                                               container, topology, planes, rebuilt[i]);
      cells[i] = CellInput{cell.volume(), cell.max_vertex_distance(), face_planes(cell, planes),
                           false, {}};
      // The faces' areas and centroids only for the linearisation.
      if (cache)
        cache->references[i] =
            volume_reference(i, bed.x, cell_geometry(cell, bed.x[i]), container);
    }
  }
  for (int i = 0; i < n; ++i) {
    (exact[i] ? out.cells_exact : out.cells_skipped) += 1;
    out.cells_rebuilt += rebuilt[i];
  }
  out.seconds_tessellation = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  // The particles before the first empty cell are updated (and its message given), as a
  // serial loop that stops there would do.
  int count = n;
  for (int i = 0; i < n; ++i) {
    const double V = cells[i].V;
    if (!(V > 0.0)) {
      out.ok = false;
      out.message = "particle " + std::to_string(i) + " has an empty Laguerre cell (V = " +
                    std::to_string(V) + " m^3)";
      count = i;
      break;
    }
  }
  // Each particle in parallel into its own slots; the largest changes are taken serially
  // after, in index order (the same bits for every thread count).
  std::vector<double> change(count), volume_change(count);
  if (options.shapes) options.shapes->assign(count, ClippedBall{});
#pragma omp parallel for schedule(dynamic, 16) if (count >= kMinParallelParticles)
  for (int i = 0; i < count; ++i) {
    const CellInput& cell = cells[i];
    const double V = cell.V;
    const double V0 = initial_volume(bed.R0[i]);
    const double Vs = material.pressure_law_solid_volume(V0);
    const double P = mean_pressure(material, V, Vs);
    const double Vpl = trial_plastic_volume(material, Vpl_committed[i], V, P, Vs);
    const double Vt = target_volume(material, Vpl, P);

    const std::vector<ClipPlane>& planes = cell.planes;
    BallRadius radius = cell.skipped
                            ? cell.radius
                            : solve_ball_radius(planes, V, cell.circumradius, Vt, state.R[i]);
    change[i] = std::max(relative_change(state.P[i], P), relative_change(state.R[i], radius.R));
    const ClippedBall& ball = radius.ball;  // within 1e-14 R of radius.R (the solve's last clip)
    const double free_area = radius.filled ? 0.0 : ball.free_area;
    volume_change[i] = std::max(relative_change(state.P[i], P),
                                free_area * std::abs(radius.R - state.R[i]) / Vt);
    state.V[i] = V;
    state.P[i] = P;
    state.Vpl[i] = Vpl;
    state.R[i] = radius.R;
    state.filled[i] = radius.filled;
    state.Vt[i] = Vt;
    state.feedback[i] = radius.filled ? 0.0 : volume_feedback(ball, radius.R, Vt);
    state.circumradius[i] = cell.circumradius;
    if (options.shapes) {
      // A filled particle is its cell: the ball at the circumradius, which every plane cuts.
      (*options.shapes)[i] = radius.filled ? clip_ball(radius.R, planes) : std::move(radius.ball);
    }
  }
  for (int i = 0; i < count; ++i) {
    out.change = std::max(out.change, change[i]);
    out.volume_change = std::max(out.volume_change, volume_change[i]);
  }
  if (!out.ok) return out;
  out.seconds_radius = seconds_since(t0);
  if (first) out.change = out.volume_change = std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace ets
