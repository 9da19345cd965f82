#include "ets/app/sensitivity.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <set>

#include "ets/app/scan_grid.h"
#include "ets/app/shared_bed.h"
#include "ets/error.h"
#include "ets/parallel.h"
#include "ets/number_text.h"
#include "ets/io/case_file.h"
#include "ets/io/results.h"

namespace ets {
namespace {


}  // namespace

void SensitivityOptions::validate() const {
  if (params.empty()) throw InputError("sensitivity", "--params", "(missing)", "one or more of hardness, bulk_modulus, alpha, beta, porosity");
  std::set<std::string> seen;
  for (const std::string& p : params) {
    material_parameter(Material{}, p);  // throws on an unknown name
    if (!seen.insert(p).second) throw InputError("sensitivity", "--params", p, "each parameter once");
  }
  if (!(epsilon > 0.0 && epsilon <= 0.1)) throw InputError("sensitivity", "--epsilon", format_g(epsilon), "a relative step in (0, 0.1]");
  if (jobs < 0) throw InputError("sensitivity", "--jobs", std::to_string(jobs), "an integer >= 0 (0: all cores)");
  if (out_dir.empty()) throw InputError("sensitivity", "--out", "(missing)", "a folder for sensitivity.csv");
}

std::string sensitivity_csv(const PathSensitivity& s) {
  std::string out = "increment,solid_fraction,upper_punch_pressure";
  for (const std::string& n : s.names) out += ",dP_d" + n + ",elasticity_" + n;
  out += "\n";
  for (std::size_t k = 0; k < s.base.size(); ++k) {
    const CurveRow& r = s.base[k];
    out += std::to_string(r.increment) + "," + format_g(r.solid_fraction, kTableDigits) + "," + format_g(r.upper_punch_pressure, kTableDigits);
    for (std::size_t j = 0; j < s.names.size(); ++j) {
      const auto& d = s.dP[j][k];
      out += "," + (d ? format_g(*d, kTableDigits) : std::string());
      out += "," + (d && r.upper_punch_pressure > 0.0 ? format_g(s.values[j] / r.upper_punch_pressure * *d, kTableDigits) : std::string());
    }
    out += "\n";
  }
  return out;
}

PathSensitivity run_sensitivity(const SensitivityOptions& o, std::ostream& out) {
  o.validate();
  const CaseSpec base = read_case(o.case_path, o.sets);
  for (const std::string& name : o.params) perturbation(base, name, o.epsilon);  // valid before any run
  const SharedBed bed = write_shared_bed(base, o.out_dir, &out);
  const int jobs = jobs_or_cores(o.jobs);
  out << "sensitivity: " << o.case_path << ", " << bed.particles << " granules, epsilon "
      << o.epsilon << "; base path, then " << o.params.size() << " perturbed paths from it\n" << std::flush;
  const PathSensitivity s = path_sensitivity(bed, {}, o.params, o.epsilon, jobs, out);
  const std::filesystem::path csv = std::filesystem::path(o.out_dir) / "sensitivity.csv";
  write_file_atomic(csv.string(), sensitivity_csv(s));
  int evaluations = 0;
  for (const RunSummary& p : s.perturbed) evaluations += p.evaluations;
  char line[300];
  std::snprintf(line, sizeof line,
                "cost: base path %.3g s, %d evaluations; %zu perturbed paths %.3g s (wall, %d at "
                "once), %d evaluations; total / base = %.3g (wall), %.3g (evaluations)",
                s.seconds_base, s.base_summary.evaluations, s.perturbed.size(), s.seconds_perturbed,
                std::min<int>(jobs, static_cast<int>(s.perturbed.size())), evaluations,
                (s.seconds_base + s.seconds_perturbed) / s.seconds_base,
                static_cast<double>(s.base_summary.evaluations + evaluations) / std::max(1, s.base_summary.evaluations));
  out << line << "\nwrote " << csv.string() << "\n";
  return s;
}

}  // namespace ets
