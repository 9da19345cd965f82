#pragma once
// The first K increments of a case's own load schedule, as the benchmarks run them: a run of K
// steps to the solid fraction the case reaches after K of its loading.increments.
#include <string>

#include "ets/io/case_spec.h"

namespace ets {

/// Solid fraction after k of m equal steps of the punch from D0 towards D_target (the height
/// moves linearly and D ∝ 1/height).
double solid_fraction_after(double D0, double D_target, int k, int m);

/// Throws InputError unless `spec` is displacement-controlled with fixed increments and has at
/// least `increments` of them (`bench` names the command, e.g. "bench skips").
void require_schedule_prefix(const CaseSpec& spec, const std::string& bench, int increments);

}  // namespace ets
