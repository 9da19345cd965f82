#include "ets/app/path_sensitivity.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>
#include <thread>

#include "ets/app/run_case.h"
#include "ets/app/scan_grid.h"
#include "ets/error.h"
#include "ets/io/case_file.h"
#include "ets/parallel.h"
#include "ets/protocol/warm_start.h"

namespace ets {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const std::vector<std::string>& sensitivity_parameters() {
  static const std::vector<std::string> names = {"hardness", "bulk_modulus", "alpha", "beta", "porosity"};
  return names;
}

double material_parameter(const Material& m, const std::string& name) {
  if (name == "hardness") return m.hardness;
  if (name == "bulk_modulus") return m.bulk_modulus;
  if (name == "alpha") return m.alpha;
  if (name == "beta") return m.beta;
  if (name == "porosity") return m.porosity;
  throw InputError("--params", "--params", name, "one of hardness, bulk_modulus, alpha, beta, porosity");
}

Perturbation perturbation(const CaseSpec& base, const std::string& name, double epsilon) {
  const double theta = material_parameter(base.material, name);
  const double magnitude = theta != 0.0 ? epsilon * std::abs(theta) : epsilon;
  auto with_step = [&](double h) {
    Perturbation p;
    p.step = h;
    p.overrides = {"material." + name + "=" + toml_number(theta + h)};
    // φ0 sets the solid volume, so a target D puts the final walls elsewhere: the perturbed
    // path gets the target that keeps the base's walls (D scales with 1 − φ0), so that its
    // increments start from the base solution at the same punch positions.
    if (name == "porosity" && base.loading.control == Control::Displacement)
      p.overrides.push_back("loading.target_solid_fraction=" +
                            toml_number(base.loading.target_solid_fraction * (1.0 - theta - h) / (1.0 - theta)));
    parse_case(base.text, base.path, p.overrides);  // throws when θ + h breaks a constraint
    return p;
  };
  try {
    return with_step(magnitude);
  } catch (const InputError&) {
    return with_step(-magnitude);  // at a constraint's edge (κ ≈ β·H̄): the backward difference
  }
}

PathSensitivity path_sensitivity(const SharedBed& bed, const std::vector<std::string>& overrides,
                                 const std::vector<std::string>& names, double epsilon, int jobs,
                                 std::ostream& progress, const WarmStart* base_start,
                                 RecordedPath* base_record) {
  PathSensitivity s;
  s.names = names;
  const CaseSpec base = parse_case(bed.case_text, bed.case_path, overrides);
  // Every perturbed case is parsed (and so validated) before the base path runs.
  std::vector<CaseSpec> cases;
  for (const std::string& name : names) {
    const Perturbation p = perturbation(base, name, epsilon);
    s.values.push_back(material_parameter(base.material, name));
    s.steps.push_back(p.step);
    std::vector<std::string> o = overrides;
    o.insert(o.end(), p.overrides.begin(), p.overrides.end());
    cases.push_back(parse_case(bed.case_text, bed.case_path, o));
  }

  auto t0 = std::chrono::steady_clock::now();
  RecordedPath path;
  {
    CaseResult r = compact_case(base, make_initial_bed(base), progress, &path, base_start);
    s.base = std::move(r.rows);
    s.base_summary = r.summary;
  }
  s.seconds_base = seconds_since(t0);
  if (base_record) *base_record = path;

  t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<CurveRow>> rows(names.size());
  s.perturbed.resize(names.size());
  std::atomic<int> next{0};
  std::vector<std::thread> threads;
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(names.size())));
  // The cores are shared between the perturbed paths run at once and the kernels of each.
  const int all_threads = thread_count(), inner = std::max(1, all_threads / n);
  auto worker = [&] {
    set_thread_count(inner);
    for (int j; (j = next++) < static_cast<int>(names.size());) {
      std::ostringstream quiet;  // the base path printed the increments
      CaseResult r = compact_case(cases[j], make_initial_bed(cases[j]), quiet, nullptr, &path);
      rows[j] = std::move(r.rows);
      s.perturbed[j] = r.summary;
    }
  };
  for (int t = 1; t < n; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  set_thread_count(all_threads);
  s.seconds_perturbed = seconds_since(t0);

  // dP/dθ at the same walls: the k-th reported increments of both paths, when their punch
  // positions agree (a path that stopped early has fewer rows). For θ other than φ0 the rows
  // have the same D too; φ0 moves D at fixed walls (D ∝ 1 − φ0).
  const double height = s.base.empty() ? 1.0 : std::abs(s.base.front().punch_position);
  for (std::size_t j = 0; j < names.size(); ++j) {
    std::vector<std::optional<double>> d(s.base.size());
    for (std::size_t k = 0; k < s.base.size() && k < rows[j].size(); ++k)
      if (std::abs(rows[j][k].punch_position - s.base[k].punch_position) <= kWallMatch * height)
        d[k] = (rows[j][k].upper_punch_pressure - s.base[k].upper_punch_pressure) / s.steps[j];
    s.dP.push_back(std::move(d));
    char line[200];
    std::snprintf(line, sizeof line, "sensitivity: %s = %.6g + %.3g: %s, %d increments, %d "
                  "evaluations (base %d), %d warm-started",
                  names[j].c_str(), s.values[j], s.steps[j], s.perturbed[j].status.c_str(),
                  s.perturbed[j].increments_done, s.perturbed[j].evaluations,
                  s.base_summary.evaluations, s.perturbed[j].warm_starts);
    progress << line << "\n" << std::flush;
  }
  return s;
}

std::optional<double> sensitivity_at(const PathSensitivity& s, int j, double D) {
  const std::vector<CurveRow>& b = s.base;
  // dP/dθ at fixed D = at fixed walls − P'(D)·∂D/∂θ|walls; ∂D/∂θ = 0 but for φ0: −D/(1 − φ0).
  const bool shifts = s.names[j] == "porosity";
  auto at_fixed_D = [&](std::size_t k) -> std::optional<double> {
    if (!s.dP[j][k]) return std::nullopt;
    if (!shifts) return s.dP[j][k];
    if (b.size() < 2) return std::nullopt;
    const std::size_t lo = k > 0 ? k - 1 : k, hi = k + 1 < b.size() ? k + 1 : k;
    const double slope = (b[hi].upper_punch_pressure - b[lo].upper_punch_pressure) /
                         (b[hi].solid_fraction - b[lo].solid_fraction);
    return *s.dP[j][k] + slope * b[k].solid_fraction / (1.0 - s.values[j]);
  };
  if (b.size() == 1 && D == b[0].solid_fraction) return at_fixed_D(0);
  for (std::size_t k = 0; k + 1 < b.size(); ++k) {
    const double D0 = b[k].solid_fraction, D1 = b[k + 1].solid_fraction;
    if (!(D >= D0 && D <= D1)) continue;
    const std::optional<double> v0 = at_fixed_D(k), v1 = at_fixed_D(k + 1);
    if (!v0 || !v1) return std::nullopt;
    const double t = D1 > D0 ? (D - D0) / (D1 - D0) : 0.0;
    return *v0 + t * (*v1 - *v0);
  }
  return std::nullopt;
}

}  // namespace ets
