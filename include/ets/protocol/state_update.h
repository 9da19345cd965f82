#pragma once
// Step 3 of a load increment (ets-model.md §7): the cells (CGAL, or local clips seeded by the
// last update), then per particle V_i → P̄_i (§2) → Vpl_i (§3) → Vt_i → R_i (§4). With a
// VolumeCache, only the cells whose volume can matter are recomputed (docs/numerics.md,
// "Linearised cell volumes").
#include <string>
#include <vector>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/cell_topology.h"
#include "ets/geometry/container.h"
#include "ets/geometry/linearised_volume.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"

namespace ets {

struct StateUpdateSummary {
  bool ok = true;
  std::string message;        ///< why not ok (an empty cell: V <= 0 is an error, §2)
  double change = 0.0;        ///< max_i of the relative changes of P̄_i and R_i
  /// max_i of the relative change of P̄_i and of A_free,i·|ΔR_i|/Vt_i, the change of R as the
  /// volume the ball gains or loses (0 for a filled cell). Well conditioned near filling, where
  /// R is a cube root of the cell's excess over Vt and A_free → 0.
  double volume_change = 0.0;
  /// The cell stage: CGAL and clipping; with a VolumeCache also the linearisation and the R
  /// solves of the particles that skipped their cell.
  double seconds_tessellation = 0.0;
  double seconds_radius = 0.0;
  int cells_skipped = 0;  ///< particles updated from V_lin without their cell
  int cells_exact = 0;    ///< particles updated from their exact cell
  int cells_rebuilt = 0;  ///< of them, cells rebuilt from their topology (not clipped)
  bool tessellated = false;  ///< the whole bed was tessellated with CGAL
};

/// The last exact cell of every particle, kept by the caller between the state updates of one
/// compaction. Empty (or of another size): the next update computes every cell exactly (local
/// cells when the state has circumradii, else one CGAL tessellation) and fills it.
struct VolumeCache {
  std::vector<VolumeReference> references;
};

struct StateUpdateOptions {
  VolumeCache* cache = nullptr;  ///< linearised volumes (below); null: every cell exact
  bool local_cells = true;       ///< local cells once the state has circumradii (below)
  /// When given, filled with Ω_i = B(x_i, R_i) ∩ C_i of every particle updated (the shape the
  /// potential clips at the new R_i, from the cell's planes, at the R solve's last radius
  /// within 1e-14 R_i of R_i), for PotentialData::shapes.
  std::vector<ClippedBall>* shapes = nullptr;
  /// When given, the local cells are first rebuilt from the topologies it holds (kept by the
  /// caller from one update to the next; an entry the rebuild cannot use is clipped instead,
  /// and leaves its own topology there). The result is the same cells to rounding.
  std::vector<CellTopology>* topologies = nullptr;
};

/// Updates `state` in place from the positions of `bed`. `Vpl_committed` holds the plastic
/// volumes of the last converged increment. An empty `state` is initialised (change = +inf).
///
/// The cells: with `options.local_cells` and a state that holds the circumradii of an earlier
/// update, each cell is clipped on its own from the particles a neighbour grid finds within the
/// interaction cutoff of kCellSeedMargin times its last circumradius, widened until the cell
/// lies within it (exact; parallel, no CGAL). Otherwise one CGAL tessellation gives them all.
///
/// With `options.cache`, a particle whose linearised volume V_lin minus its error bound lies
/// above its critical volume (where P̄ = H̄, Vpl = Vpl^n and the particle does not fill its
/// cell, whatever V is) is updated without its cell: the same P̄, Vpl, Vt, and R from the
/// planes of every particle within the interaction cutoff (exact), but state.V = V_lin. The
/// others get exact cells: clipped locally (seeded by the cache when the state has no
/// circumradii), or by one CGAL tessellation when more than kRetessellateShare of the bed
/// needs them. The result equals the uncached one to rounding, as long as the bound holds
/// (numerics.md).
StateUpdateSummary update_state(const Bed& bed, const Container& container,
                                const Material& material,
                                const std::vector<double>& Vpl_committed, ParticleState& state,
                                const StateUpdateOptions& options = {});

/// A local cell first gathers the particles within the interaction cutoff of this many times
/// its last circumradius: wider than any change in one relaxation step or pass, so a second
/// gathering is rare, and narrow enough that few candidates cut nothing (numerics.md).
inline constexpr double kCellSeedMargin = 1.1;
/// Without seeds, above this share of particles that need an exact cell, one CGAL
/// tessellation of the whole bed replaces the local clips (it also renews every reference).
inline constexpr double kRetessellateShare = 0.75;
/// A particle whose reference faces moved by more than this times R0_i relative to it (the
/// LinearisedVolume::max_shift) gets an exact cell: the bound is second order only for small
/// shifts.
inline constexpr double kMaxRelativeShift = 0.1;

/// V0_i = (4/3)π R0_i³.
double initial_volume(double R0);

/// The plastic volumes a compaction starts from (m³): `given` (a restart's V_pl), or V0 of
/// every particle when it is empty. Throws std::invalid_argument, naming `what`, when it is
/// neither empty nor one per particle.
std::vector<double> starting_plastic_volumes(const Bed& bed, std::vector<double> given,
                                             const std::string& what);

}  // namespace ets
