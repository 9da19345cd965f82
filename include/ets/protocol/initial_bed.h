#pragma once
// The bed and container a case starts from: filled and settled, or read from a particle file.
#include <optional>
#include <ostream>

#include "ets/geometry/container.h"
#include "ets/io/case_spec.h"
#include "ets/mechanics/bed.h"
#include "ets/protocol/fill.h"

namespace ets {

struct InitialBed {
  Bed bed;
  Container container;             ///< lower punch at z = 0, upper at the top of the bed
  std::optional<FillSummary> fill; ///< present when the bed was filled
};

/// The initial container of the case, with its top at `z_top`.
Container initial_container(const ContainerSpec& spec, double z_top);

/// Fills (particles.count) or reads (particles.file) the bed. The upper punch starts at
/// container.z_top when given, else at max(z + R0). Throws InputError when a particle of the
/// file lies outside the container (naming the file and the particle's row). A fill writes a
/// settling progress line every 10 s to `progress` (when not null).
InitialBed make_initial_bed(const CaseSpec& spec, std::ostream* progress = nullptr);

}  // namespace ets
