#pragma once
// `ets run`: a case from its spec to its result folder.
#include <iosfwd>
#include <string>

#include "ets/io/case_spec.h"
#include "ets/io/summary.h"
#include "ets/protocol/load_stepping.h"

namespace ets {

/// Builds the bed, compacts it and writes every output into `out_dir` (see RunOutput). A
/// progress line per increment goes to `progress`. Throws InputError on bad input before any
/// output folder is created; non-convergence is reported in the returned summary's status.
/// `listener`, when given, also receives every converged increment.
RunSummary run_case(const CaseSpec& spec, const std::string& out_dir, std::ostream& progress,
                    IncrementObserver* listener = nullptr);

}  // namespace ets
