#pragma once
// The bed and container a case starts from: filled and settled, or read from a particle file.
#include <optional>
#include <ostream>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/io/case_spec.h"
#include "ets/mechanics/bed.h"
#include "ets/protocol/fill.h"

namespace ets {

struct InitialBed {
  Bed bed;
  Container container;             ///< lower punch at z = 0, upper at the top of the bed
  std::optional<FillSummary> fill; ///< present when the bed was filled
  /// The plastic volumes V_pl of a particle file with state columns (a run's particles.csv, or
  /// a shared bed's bed.csv), m³, a V_pl within 1e-12 of V0 taken as V0 exactly; empty for a
  /// fill or a file without state columns: Vpl then starts at V0.
  std::vector<double> Vpl;
  /// The upper punch may already carry load: a file with state columns (a restart) or a
  /// levelled fill. The compaction then starts loaded if it does
  /// (LoadSteppingOptions::may_start_loaded); a poured fill or a bare file starts loose.
  bool may_start_loaded = false;
};

/// The initial container of the case, with its top at `z_top`.
Container initial_container(const ContainerSpec& spec, double z_top);

/// Fills (particles.count) or reads (particles.file) the bed. The upper punch starts at
/// container.z_top when given, else at max(z + R0). Throws InputError when a particle of the
/// file lies outside the container, or its V_pl is not in (0, V0] (naming the file and the
/// particle's row). A fill writes a
/// settling progress line every 10 s to `progress` (when not null).
InitialBed make_initial_bed(const CaseSpec& spec, std::ostream* progress = nullptr);

}  // namespace ets
