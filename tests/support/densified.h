#pragma once
// The densified-restart scene of the restart tests: a jittered 3×3×3 lattice of the demo's
// granules compacted in a box (granule fraction D/0.75 > 1 from D 0.75: densified), and that
// box grown about its centre, in which a restart's densified granules sit in larger cells; and
// the case file of a small lattice read from a particle file.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "ets/protocol/load_stepping.h"
#include "ets/solve/lbfgs.h"
#include "support/beds.h"
#include "support/loading.h"

namespace ets::test {

/// Compacts `bed` in `box` to D in `increments` isotropic steps of the demo's material with
/// L-BFGS, starting from the plastic volumes `initial_Vpl` (empty: V0, a fresh bed; given, a
/// restart, loaded if its top wall carries load).
inline CompactionSummary compact_densifying_box(Bed& bed, Container& box, ParticleState& state,
                                                double D, int increments,
                                                std::vector<double> initial_Vpl) {
  QuietObserver quiet;
  LoadSteppingOptions o = isotropic_loading(D, increments);
  o.may_start_loaded = !initial_Vpl.empty();  // a restart
  o.initial_Vpl = std::move(initial_Vpl);
  return compact(bed, box, state, demo_material(), LbfgsMinimizer(LbfgsOptions{}), o, quiet);
}

/// `box` grown about its centre to `volume_ratio` times its volume.
inline Container grown_box(const Container& box, double volume_ratio) {
  Container larger = box;
  const double f = std::cbrt(volume_ratio);
  for (int a = 0; a < 3; ++a) {
    const double mid = 0.5 * (box.lo[a] + box.hi[a]), half = 0.5 * (box.hi[a] - box.lo[a]);
    larger.lo[a] = mid - f * half;
    larger.hi[a] = mid + f * half;
  }
  return larger;
}

/// A case file for the 2×2×2 lattice of 1 mm granules of the demo's material (densification
/// on) in a 2 mm box, read from `bed.csv` beside it: the restart tests' particle-file case.
inline const std::string kDensifyingLatticeCase =
    "[container]\nshape = \"box\"\nsize = [2e-3, 2e-3, 2e-3]\n"
    "[particles]\nfile = \"bed.csv\"\n"
    "[material]\nhardness = 50e6\nbulk_modulus = 7e9\nporosity = 0.25\ndensification = true\n"
    "[loading]\ntarget_solid_fraction = 0.9\n";

}  // namespace ets::test
