#pragma once
// One bed for many runs (benches, scans, sensitivities, fits): the case's bed is filled (or
// read) once and written as a particle file with a case that reads it, so that every run starts
// from the same packing and differences come from the settings alone.
#include <optional>
#include <ostream>
#include <string>

#include "ets/io/case_spec.h"

namespace ets {

struct SharedBed {
  std::string case_path;        ///< DIR/bed.toml: the case with [particles] file = "bed.csv"
  std::string case_text;        ///< its text; parse_case(case_text, case_path, overrides) per run
  int particles = 0;
  std::optional<double> fill_seconds;  ///< present when the bed was filled
};

/// Fills or reads the bed of `spec`, writes DIR/bed.csv and DIR/bed.toml (atomically; DIR is
/// created). A restart's plastic volumes (V_pl of its particle file) are kept. Throws
/// std::runtime_error when the bed has no valid state (§2–4 cannot be met). A fill writes a
/// settling progress line every 10 s to `progress` (when not null).
SharedBed write_shared_bed(const CaseSpec& spec, const std::string& dir, std::ostream* progress = nullptr);

}  // namespace ets
