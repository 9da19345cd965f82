#include "ets/app/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ostream>
#include <set>
#include <sstream>

#include <Eigen/Dense>

#include "ets/app/curve_measures.h"
#include "ets/app/run_case.h"
#include "ets/app/scan_grid.h"
#include "ets/app/shared_bed.h"
#include "ets/error.h"
#include "ets/parallel.h"
#include "ets/number_text.h"
#include "ets/io/case_file.h"
#include "ets/io/json.h"
#include "ets/io/plot.h"
#include "ets/io/results.h"
#include "ets/protocol/warm_start.h"
#include "ets/solve/bounded_search.h"

namespace ets {
namespace {

namespace fs = std::filesystem;

// Levenberg–Marquardt: the damping starts small (Gauss–Newton is right near a fit), divides by
// 3 after a decrease, multiplies by 4 after an increase; the search ends when a decrease is
// below kMisfitStall of the misfit or the damping has grown past kMarquardtGiveUp.
constexpr double kMarquardtStart = 1e-3;
constexpr double kMarquardtGiveUp = 1e6;
constexpr double kMisfitStall = 1e-6;

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string s; std::getline(ss, s, ',');) {
    while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.pop_back();
    while (!s.empty() && s.front() == ' ') s.erase(s.begin());
    f.push_back(s);
  }
  return f;
}

/// The search box of θ (log scale) from its start and the material's constraints (§1).
void bounds(const std::string& name, const Material& m, double& lo, double& hi) {
  const double theta = material_parameter(m, name);
  lo = theta / kFitRange;
  hi = theta * kFitRange;
  if (name == "alpha" || name == "beta") lo = std::max(lo, 1.0 + 1e-6);
  if (name == "porosity") hi = std::min(hi, 0.99);
  // κ > β·H̄ over the box where both are fitted or one is fixed: hardness below κ/β, bulk
  // modulus above β·H̄ (of the start; a fitted pair outside is an invalid point of the search).
  if (name == "hardness") hi = std::min(hi, m.bulk_modulus / m.beta * (1.0 - 1e-9));
  if (name == "bulk_modulus") lo = std::max(lo, m.beta * m.hardness * (1.0 + 1e-9));
}

}  // namespace

std::vector<MeasuredPoint> read_measured_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "--data", path, "a readable csv with columns solid_fraction,pressure");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path, "line 1", "(empty file)", "a header with solid_fraction,pressure");
  const std::vector<std::string> header = split_csv(line);
  int cD = -1, cP = -1;
  for (int k = 0; k < static_cast<int>(header.size()); ++k) {
    if (header[k] == "solid_fraction") cD = k;
    if (header[k] == "pressure") cP = k;
  }
  if (cD < 0 || cP < 0) throw InputError(path, "line 1", line, "a header with the columns solid_fraction and pressure");
  std::vector<MeasuredPoint> data;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> f = split_csv(line);
    auto value = [&](int c, const char* name) {
      const std::string key = "line " + std::to_string(n) + ", " + name;
      if (c >= static_cast<int>(f.size())) throw InputError(path, key, "(missing)", "a number");
      char* end = nullptr;
      const double v = std::strtod(f[c].c_str(), &end);
      if (f[c].empty() || end != f[c].c_str() + f[c].size() || !std::isfinite(v))
        throw InputError(path, key, f[c], "a finite number");
      return v;
    };
    MeasuredPoint p{value(cD, "solid_fraction"), value(cP, "pressure")};
    if (!(p.solid_fraction > 0.0 && p.solid_fraction < 1.0))
      throw InputError(path, "line " + std::to_string(n) + ", solid_fraction", format_g(p.solid_fraction), "must be in (0, 1)");
    if (!(p.pressure > 0.0))
      throw InputError(path, "line " + std::to_string(n) + ", pressure", format_g(p.pressure), "must be > 0 (Pa)");
    data.push_back(p);
  }
  if (data.empty()) throw InputError(path, "rows", "(none)", "one or more rows solid_fraction,pressure");
  return data;
}

std::vector<double> fit_residuals(const std::vector<CurveRow>& rows, const std::vector<MeasuredPoint>& data) {
  std::vector<double> r;
  for (const MeasuredPoint& p : data) {
    const std::optional<double> P = pressure_at(rows, p.solid_fraction);
    r.push_back(P ? (*P - p.pressure) / p.pressure : kUnreachedResidual);
  }
  return r;
}

void FitOptions::validate() const {
  if (params.empty()) throw InputError("fit", "--params", "(missing)", "one or more of hardness, bulk_modulus, alpha, beta, porosity");
  std::set<std::string> seen;
  for (const std::string& p : params) {
    material_parameter(Material{}, p);
    if (!seen.insert(p).second) throw InputError("fit", "--params", p, "each parameter once");
  }
  if (data_path.empty()) throw InputError("fit", "--data", "(missing)", "a csv with columns solid_fraction,pressure");
  if (out_dir.empty()) throw InputError("fit", "--out", "(missing)", "a folder for fit.json");
  const int n = static_cast<int>(params.size());
  if (max_runs < 2 * n + 2) throw InputError("fit", "--max-runs", std::to_string(max_runs), "must be >= 2n + 2 = " + std::to_string(2 * n + 2));
  if (method != "lm" && method != "bobyqa") throw InputError("fit", "--method", method, "lm or bobyqa");
  if (!(xtol > 0.0 && xtol < 1.0)) throw InputError("fit", "--xtol", format_g(xtol), "must be in (0, 1)");
  if (jobs < 0) throw InputError("fit", "--jobs", std::to_string(jobs), "an integer >= 0 (0: all cores)");
}

FitReport run_fit(const FitOptions& o, std::ostream& out) {
  o.validate();
  const std::vector<MeasuredPoint> data = read_measured_csv(o.data_path);
  const int n = static_cast<int>(o.params.size()), m = static_cast<int>(data.size());
  if (m <= n) throw InputError(o.data_path, "rows", std::to_string(m), "more rows than fitted parameters (" + std::to_string(n) + ")");
  const CaseSpec base = read_case(o.case_path, o.sets);
  if (base.loading.control == Control::Displacement)
    for (const MeasuredPoint& p : data)
      if (p.solid_fraction > base.loading.target_solid_fraction)
        throw InputError(o.data_path, "solid_fraction", format_g(p.solid_fraction),
                         "must not exceed the case's loading.target_solid_fraction = " +
                             format_g(base.loading.target_solid_fraction));
  std::vector<double> lo(n), hi(n), x0(n);
  for (int j = 0; j < n; ++j) {
    bounds(o.params[j], base.material, lo[j], hi[j]);
    if (!(lo[j] > 0.0 && hi[j] > lo[j]))
      throw InputError("fit", "material." + o.params[j], format_g(material_parameter(base.material, o.params[j])),
                       "a positive start with room to search (box [" + format_g(lo[j]) + ", " + format_g(hi[j]) + "])");
    x0[j] = std::log(material_parameter(base.material, o.params[j]));
    lo[j] = std::log(lo[j]);
    hi[j] = std::log(hi[j]);
  }
  const SharedBed bed = write_shared_bed(base, o.out_dir, &out);
  out << "fit: " << o.case_path << ", " << bed.particles << " granules, " << m << " measured points, "
      << n << " parameters\n" << std::flush;

  auto overrides = [&](const std::vector<double>& x) {
    std::vector<std::string> ov;
    for (int j = 0; j < n; ++j) ov.push_back("material." + o.params[j] + "=" + toml_number(std::exp(x[j])));
    return ov;
  };
  FitReport report;
  report.names = o.params;
  RecordedPath best_path;
  double best = std::numeric_limits<double>::infinity();
  long evaluations = 0, first_run = 0;
  auto misfit = [&](const std::vector<double>& x) {
    CaseSpec spec;
    try {
      spec = parse_case(bed.case_text, bed.case_path, overrides(x));
    } catch (const InputError&) {
      return std::numeric_limits<double>::infinity();  // outside the constraints (κ > β·H̄ …)
    }
    RecordedPath path;
    std::ostringstream quiet;
    const CaseResult r = compact_case(spec, make_initial_bed(spec), quiet, &path,
                                      best_path.size() ? &best_path : nullptr);
    ++report.simulations;
    evaluations += r.summary.evaluations;
    double S = 0.0;
    for (double e : fit_residuals(r.rows, data)) S += e * e;
    std::string line = "fit: run " + std::to_string(report.simulations) + ":";
    for (int j = 0; j < n; ++j) line += " " + o.params[j] + " = " + format_g(std::exp(x[j]));
    out << line << ": misfit " << format_g(S) << " (" << r.summary.status << ", " << r.summary.evaluations
        << " evaluations)\n" << std::flush;
    if (S < best) best = S, best_path = std::move(path);
    return S;
  };
  const int jobs = jobs_or_cores(o.jobs);
  // J_ij = ∂r_i/∂log θ_j = θ_j·(dP/dθ_j at D_i)/P_i, from path sensitivities.
  auto jacobian = [&](const PathSensitivity& ps) {
    Eigen::MatrixXd J(m, n);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) {
        const std::optional<double> d = sensitivity_at(ps, j, data[i].solid_fraction);
        J(i, j) = d ? *d * ps.values[j] / data[i].pressure : 0.0;
      }
    return J;
  };
  auto residuals = [&](const PathSensitivity& ps) {
    const std::vector<double> r = fit_residuals(ps.base, data);
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(r.data(), m));
  };
  auto sensitivity = [&](const std::vector<double>& x, const WarmStart* start, RecordedPath* record) {
    PathSensitivity ps = path_sensitivity(bed, overrides(x), o.params, kSensitivityEpsilon, jobs, out, start, record);
    report.simulations += 1 + n;
    if (!first_run) first_run = std::max(1, ps.base_summary.evaluations);
    evaluations += ps.base_summary.evaluations;
    for (const RunSummary& p : ps.perturbed) evaluations += p.evaluations;
    return ps;
  };
  std::vector<double> x = x0;
  PathSensitivity s = sensitivity(x, nullptr, &best_path);  // the start, cold
  best = residuals(s).squaredNorm();

  if (o.method == "bobyqa") {
    // BOBYQA runs in y_j = c_j·log θ_j, c_j = ‖∂r/∂log θ_j‖ at the start: a unit step of any
    // y_j then moves the residuals alike, which suits its round trust region.
    const Eigen::MatrixXd J0 = jacobian(s);
    std::vector<double> scale(n), y0(n), ylo(n), yhi(n);
    for (int j = 0; j < n; ++j) {
      scale[j] = J0.col(j).norm() > 0.0 ? J0.col(j).norm() : 1.0;
      y0[j] = scale[j] * x0[j], ylo[j] = scale[j] * lo[j], yhi[j] = scale[j] * hi[j];
    }
    auto unscaled = [&](const std::vector<double>& y) {
      std::vector<double> v(n);
      for (int j = 0; j < n; ++j) v[j] = y[j] / scale[j];
      return v;
    };
    BoundedSearchOptions search;
    search.max_evaluations = o.max_runs;
    search.xtol = o.xtol;
    const BoundedSearchSummary found = minimize_bounded(
        [&](const std::vector<double>& y) { return misfit(unscaled(y)); }, y0, ylo, yhi, search);
    report.termination = found.termination;
    x = unscaled(found.x);
    s = sensitivity(x, &best_path, nullptr);  // the Jacobian at the fit (its base: the best run)
  } else {
    // Levenberg–Marquardt on the relative residuals with the path-sensitivity Jacobian: a trial
    // step costs one run (warm-started from the best); an accepted one a Jacobian (n perturbed
    // paths, each a few iterations from the base).
    Eigen::MatrixXd J = jacobian(s);
    Eigen::VectorXd r = residuals(s);
    double S = r.squaredNorm(), lambda = kMarquardtStart;
    bool jacobian_at_x = true;
    report.termination = "max_runs";
    while (report.simulations < o.max_runs) {
      const Eigen::MatrixXd A = J.transpose() * J;
      Eigen::MatrixXd M = A;
      for (int j = 0; j < n; ++j) M(j, j) += lambda * A(j, j) + 1e-12;
      const Eigen::VectorXd delta = -M.ldlt().solve(J.transpose() * r);
      std::vector<double> trial(n);
      double step = 0.0;
      for (int j = 0; j < n; ++j) {
        trial[j] = std::clamp(x[j] + delta[j], lo[j], hi[j]);
        step = std::max(step, std::abs(trial[j] - x[j]));
      }
      const double S_trial = step > 0.0 ? misfit(trial) : S;
      if (S_trial < S) {
        const double decrease = S - S_trial;
        x = trial;
        S = S_trial;
        lambda = std::max(lambda / 3.0, 1e-9);
        jacobian_at_x = false;
        if (step < o.xtol || decrease <= kMisfitStall * S) {
          report.termination = "converged";
          break;
        }
        s = sensitivity(x, &best_path, nullptr);
        jacobian_at_x = true;
        J = jacobian(s);
        r = residuals(s);
      } else {
        lambda *= 4.0;
        if (lambda > kMarquardtGiveUp || step < o.xtol) {
          report.termination = "converged";  // no step of any length decreases the misfit
          break;
        }
      }
    }
    if (!jacobian_at_x) s = sensitivity(x, &best_path, nullptr);  // the Jacobian at the fit
  }
  const std::vector<double> r_fit = fit_residuals(s.base, data);
  report.misfit = 0.0;
  for (double e : r_fit) report.misfit += e * e;
  report.sigma_residual = std::sqrt(report.misfit / (m - n));
  const Eigen::MatrixXd J = jacobian(s);
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(JtJ);
  for (int j = 0; j < n; ++j) {
    report.values.push_back(std::exp(x[j]));
    // (JᵀJ)⁻¹σ² in log θ; σ_θ = θ·σ_log θ to first order.
    report.sigmas.push_back(lu.isInvertible()
                                ? report.values[j] * std::sqrt(std::max(0.0, lu.inverse()(j, j))) * report.sigma_residual
                                : std::numeric_limits<double>::infinity());
  }
  report.run_equivalents = static_cast<double>(evaluations) / std::max<long>(1, first_run);

  const fs::path root(o.out_dir);
  JsonWriter fit;
  fit.begin_object();
  for (int j = 0; j < n; ++j)
    fit.key(o.params[j]).begin_object().key("value").value(report.values[j]).key("sigma").value(report.sigmas[j]).end_object();
  write_file_atomic((root / "fit.json").string(), fit.end_object().str());
  JsonWriter rep;
  rep.begin_object()
      .key("misfit").value(report.misfit)
      .key("sigma_residual").value(report.sigma_residual)
      .key("measured_points").value(m)
      .key("simulations").value(report.simulations)
      .key("run_equivalents").value(report.run_equivalents)
      .key("termination").value(report.termination)
      .key("fitted_path_status").value(s.base_summary.status);
  write_file_atomic((root / "fit_report.json").string(), rep.end_object().str());
  write_file_atomic((root / "curve.csv").string(), curve_csv(s.base));
  std::string why;
  const bool drawn = plot_fit(o.data_path, (root / "curve.csv").string(), (root / "fit.png").string(), &why);
  for (int j = 0; j < n; ++j)
    out << "fit: " << o.params[j] << " = " << format_g(report.values[j]) << " ± " << format_g(report.sigmas[j]) << "\n";
  out << "fit: misfit " << format_g(report.misfit) << " (rms relative residual " << format_g(report.sigma_residual)
      << "), " << report.simulations << " simulations, " << format_g(report.run_equivalents)
      << " runs' worth of evaluations, search " << report.termination << "\n"
      << "wrote " << (root / "fit.json").string() << (drawn ? " and fit.png" : "; fit.png not drawn: " + why) << "\n";
  return report;
}

}  // namespace ets
