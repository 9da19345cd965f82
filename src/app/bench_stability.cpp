#include "ets/app/bench_stability.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "ets/app/run_case.h"
#include "ets/error.h"
#include "ets/io/case_file.h"

namespace ets {
namespace {

namespace fs = std::filesystem;

struct Draw {
  double h_over_k, alpha, beta, size_ratio, target;
  bool densification;
  bool level = false;  // a levelled fill (particles.level)
  int increments;
  std::string method;
};

// H/κ log-uniform in [1e-4, 0.1]; α, β, size ratio, densification and method from their sets;
// increments uniform in [10, max]; the target uniform in [0.6, 0.98]. (`level` is set by the caller.)
Draw draw(std::mt19937_64& rng, int max_increments) {
  auto pick = [&](auto const& set) { return set[std::uniform_int_distribution<std::size_t>(0, set.size() - 1)(rng)]; };
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Draw d;
  d.h_over_k = std::pow(10.0, -4.0 + 3.0 * u(rng));
  d.alpha = pick(std::vector<double>{1.5, 5.0, 10.0});
  d.beta = pick(std::vector<double>{1.5, 3.0, 10.0});
  d.size_ratio = pick(std::vector<double>{1.0, 2.0, 3.0});
  d.densification = u(rng) < 0.5;
  d.increments = std::uniform_int_distribution<int>(10, std::max(10, max_increments))(rng);
  d.target = 0.6 + 0.38 * u(rng);
  d.method = pick(std::vector<std::string>{"fire", "lbfgs", "newton", "auto"});
  return d;
}

std::string case_text(const Draw& d, int particles, std::uint64_t seed, double max_seconds) {
  const double d_max = 1.0e-3, hardness = 50e6;
  std::ostringstream t;
  t.precision(17);
  t << "[container]\nshape = \"cylinder\"\nradius = " << 2.0 * d_max * std::cbrt(particles / 30.0)
    << "\n[particles]\ncount = " << particles << "\ndiameter_min = " << d_max / d.size_ratio
    << "\ndiameter_max = " << d_max << "\nseed = " << seed << "\nlevel = " << (d.level ? "true" : "false")
    << "\n[material]\nhardness = " << hardness
    << "\nbulk_modulus = " << hardness / d.h_over_k << "\nalpha = " << d.alpha << "\nbeta = " << d.beta
    << "\nporosity = " << (d.densification ? 0.25 : 0.0)
    << "\ndensification = " << (d.densification ? "true" : "false")
    << "\n[loading]\ntarget_solid_fraction = " << d.target << "\nincrements = " << d.increments
    << "\n[solver]\nmethod = \"" << d.method << "\"\nmax_iterations = 5000\nmax_seconds = "
    << max_seconds << "\n";
  return t.str();
}

// True when a written file holds no NaN or Inf text.
bool finite_file(const fs::path& p) {
  std::ifstream in(p);
  std::string word;
  while (in >> word)
    for (const char* bad : {"nan", "NaN", "inf", "Inf"})
      if (word.find(bad) != std::string::npos) return false;
  return true;
}

int data_rows(const fs::path& curve) {
  std::ifstream in(curve);
  std::string line;
  int n = -1;  // header
  while (std::getline(in, line))
    if (!line.empty()) ++n;
  return std::max(n, 0);
}

struct Tally {
  int converged = 0, reported = 0, failures = 0;
};

}  // namespace

StabilityReport run_stability(const StabilityOptions& o, std::ostream& out) {
  const fs::path root = o.out_dir.empty() ? fs::temp_directory_path() / ("ets_stability_" + std::to_string(o.seed))
                                          : fs::path(o.out_dir);
  fs::create_directories(root);
  std::mt19937_64 rng(o.seed);
  StabilityReport report;
  std::map<std::string, Tally> regions;
  for (int r = 0; r < o.runs; ++r) {
    Draw d = draw(rng, o.max_increments);
    const std::uint64_t bed_seed = rng();
    // From a bit the bed's seed (taken mod 1e9+7) leaves alone, so that the other draws, and
    // every unlevelled run, are those of the sweeps before particles.level.
    d.level = (bed_seed >> 63) != 0;
    const std::string text = case_text(d, o.particles, bed_seed % 1000000007u, o.max_seconds);
    char name[32];
    std::snprintf(name, sizeof name, "run_%03d", r);
    const fs::path dir = root / name;
    fs::remove_all(dir);
    std::string outcome, detail;
    try {
      const CaseSpec spec = parse_case(text, (root / (std::string(name) + ".toml")).string());
      std::ofstream(root / (std::string(name) + ".toml")) << text;
      std::ostringstream progress;
      const RunSummary s = run_case(spec, dir.string(), progress);
      const bool finite = finite_file(dir / "curve.csv") && finite_file(dir / "particles.csv") &&
                          finite_file(dir / "summary.json");
      const bool on_disk = data_rows(dir / "curve.csv") == s.increments_done;
      if (s.status == "converged") {
        const bool good = finite && on_disk && s.has_final && s.final.residual_ratio <= spec.solver.tolerance &&
                          s.final.stagger_change <= spec.solver.stagger_tol;
        outcome = good ? "converged" : "failure";
        if (!good) detail = "converged status but residual/stagger/outputs inconsistent";
      } else {
        const bool good = finite && on_disk && !s.message.empty();
        outcome = good ? "reported" : "failure";
        detail = good ? s.message : "stopped without a clear state on disk: " + s.message;
      }
    } catch (const InputError& e) {
      outcome = "reported";  // rejected before any simulation, with the key and its range
      detail = std::string("input rejected: ") + e.what();
    } catch (const std::exception& e) {
      outcome = "failure";
      detail = std::string("exception: ") + e.what();
    }
    ++report.runs;
    auto count = [&](Tally& t) {
      if (outcome == "converged") ++t.converged;
      else if (outcome == "reported") ++t.reported;
      else ++t.failures;
    };
    Tally total;
    count(total);
    report.converged += total.converged;
    report.reported += total.reported;
    report.failures += total.failures;
    std::ostringstream hk;
    hk << "H/kappa 1e" << static_cast<int>(std::floor(std::log10(d.h_over_k)));
    for (const std::string& key : {"method " + d.method, std::string(d.densification ? "densification on" : "densification off"),
                                   "size ratio " + std::to_string(static_cast<int>(d.size_ratio)), hk.str(),
                                   std::string(d.level ? "level on" : "level off"),
                                   std::string(d.target > 0.9 ? "target > 0.9" : "target <= 0.9")})
      count(regions[key]);
    out << name << ": " << outcome << "  (" << d.method << ", H/kappa " << d.h_over_k << ", alpha "
        << d.alpha << ", beta " << d.beta << ", ratio " << d.size_ratio << ", densification "
        << (d.densification ? "on" : "off") << ", level " << (d.level ? "on" : "off") << ", "
        << d.increments << " increments, target "
        << d.target << ")" << (detail.empty() ? "" : "  " + detail) << "\n" << std::flush;
  }
  out << "region: converged / reported / failures\n";
  for (const auto& [key, t] : regions)
    out << "  " << key << ": " << t.converged << " / " << t.reported << " / " << t.failures << "\n";
  out << "stability: " << report.runs << " runs, " << report.converged << " converged, "
      << report.reported << " reported non-convergence, " << report.failures << " failures\n";
  return report;
}

}  // namespace ets
