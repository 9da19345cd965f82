#pragma once
// The poured bed: random sequential addition of non-overlapping spheres in the container,
// then settling under gravity (levelled: under the upper punch too) by minimising gravity + Π
// with P̄ = H̄ (no time integration).
// The settling weights are numerical (see fill.cpp): equal densities, magnitude chosen for
// conditioning, so the poured packing does not depend on a density or g.
#include <cstdint>
#include <ostream>

#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"
#include "ets/solve/minimizer.h"

namespace ets {

/// A fill of at least this many granules numbers them along a Morton curve of their centres
/// (neighbours near each other in memory): measured on frozen-pass evaluations of filled beds,
/// 4–9 % faster at 4000 granules, 12–15 % at 16 000 and 20–30 % at 64 000 (numerics.md, *Fill*).
/// Smaller beds keep the addition's order, and with it the bits of every earlier run.
inline constexpr int kMortonOrderFrom = 10000;

struct FillOptions {
  int count = 0;                 ///< granules, >= 1
  double diameter_min = 0.0;     ///< m, > 0
  double diameter_max = 0.0;     ///< m, >= diameter_min (diameters uniform in between)
  std::uint64_t seed = 1;        ///< RNG seed (the fill is reproducible across platforms)
  double height = 0.0;           ///< height of the addition region, m; 0: a 0.3 fill
  double neighbor_skin = 0.0;    ///< the settling's Verlet-list skin / mean R0 (0: none)
  /// Settle under the upper punch too, pressed with the settling weight of a mean granule over
  /// its cross-section: the bed's top comes out flat, as a die filled and tamped.
  bool level = false;
  std::ostream* progress = nullptr;  ///< a settling progress line every 10 s goes here (null: none)
};

struct FillSummary {
  MinimizerSummary settle;       ///< the settling minimisation
  int attempts = 0;              ///< random positions tried
  double addition_height = 0.0;  ///< m
  double seconds = 0.0;
};

/// Numbers the granules along a Morton (Z-order) curve of their centres, in cubes of edge
/// `cell` (m) from the lowest corner of the centres, ties in their present order: neighbours
/// then sit near each other in memory, which a random addition order does not give.
void order_along_morton_curve(Bed& bed, double cell);

/// `minimizer` settles the bed; its tolerance is the settled bed's residual ratio (F̄ counts
/// the weights). Fills the die of radius `container.radius` (or the box's footprint) from z = 0 and settles
/// it. `container`'s top is ignored and returned as the top of the bed, max(z + R0), or
/// (levelled) as the settled punch, on the bed and carrying the settling load. Throws
/// InputError (key particles.count) when the spheres cannot be placed.
FillSummary fill_bed(const FillOptions& options, const Material& material,
                     const Minimizer& minimizer, Container& container, Bed& bed);

}  // namespace ets
