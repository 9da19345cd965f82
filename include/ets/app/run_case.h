#pragma once
// `ets run`: a case from its spec to its result folder.
#include <iosfwd>
#include <string>
#include <vector>

#include "ets/io/case_spec.h"
#include "ets/io/summary.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/load_stepping.h"

namespace ets {

/// A compaction without files: its summary (seconds.output stays 0), its rows and final state.
struct CaseResult {
  RunSummary summary;
  std::vector<CurveRow> rows;
  Bed bed;
  ParticleState state;
  Container container;
};

/// Compacts `initial` (make_initial_bed(spec)) under the case's loading and solver settings and
/// writes nothing but a progress line per increment. `listener` and `warm_start` as run_case.
CaseResult compact_case(const CaseSpec& spec, InitialBed initial, std::ostream& progress,
                        IncrementObserver* listener = nullptr, const WarmStart* warm_start = nullptr);

/// Builds the bed, compacts it and writes every output into `out_dir` (see RunOutput). A
/// progress line per increment goes to `progress`. Throws InputError on bad input before any
/// output folder is created; non-convergence is reported in the returned summary's status.
/// `listener`, when given, also receives every converged increment; `warm_start`, when given,
/// starts the increments whose walls it knows from its states (warm_start.h).
RunSummary run_case(const CaseSpec& spec, const std::string& out_dir, std::ostream& progress,
                    IncrementObserver* listener = nullptr, const WarmStart* warm_start = nullptr);

}  // namespace ets
