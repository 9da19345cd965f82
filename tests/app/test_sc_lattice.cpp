// End-to-end check of the §9 simple-cubic table (ets-model.md): cases/sc_lattice_box.toml, a
// 3×3×3 lattice of touching equal granules in a box, compacted isotropically through the real
// `ets` binary to each tabulated solid fraction, then re-checked by `ets verify`.
#include <catch2/catch.hpp>
#include <algorithm>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "ets/io/results.h"
#include "support/approx.h"
#include "support/cli.h"

using ets::test::quoted;
using ets::test::rel_diff;
using ets::test::run_command;
using ets::test::ScratchDir;
using ets::test::slurp;
using ets::test::split_commas;

namespace {

/// The last data row of a CSV file, keyed by the header's column names.
std::map<std::string, double> last_csv_row(const std::string& path) {
  std::ifstream in(path);
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line))
    if (!line.empty() && line != "\r") last = line;
  const std::vector<std::string> names = split_commas(header), values = split_commas(last);
  REQUIRE(!names.empty());
  REQUIRE(names.size() == values.size());
  std::map<std::string, double> row;
  for (std::size_t k = 0; k < names.size(); ++k) row[names[k]] = std::stod(values[k]);
  return row;
}

struct TableRow {
  double D, R_over_R0, P_over_H, sigma_over_H;
};

}  // namespace

TEST_CASE("sc lattice case reproduces the simple-cubic table of ets-model.md §9", "[app][sc]") {
  // ets-model.md §9, simple-cubic cell, isotropic, φ0 = 0, H/κ = 0.01, α = 5, β = 3.
  const TableRow table[] = {
      {0.60, 0.9995, 1.000, 0.0738},
      {0.80, 1.0373, 1.000, 0.3357},
      {0.90, 1.0803, 1.000, 0.5299},
      {0.99, 1.1785, 1.1542, 0.9860},
  };
  const char* const D_text[] = {"0.60", "0.80", "0.90", "0.99"};
  const double H = 1e8;  // material.hardness of cases/sc_lattice_box.toml, Pa

  // The table is printed to 4–5 significant digits; its coarsest entry, 0.0738, is rounded by up
  // to 5e-5, i.e. 6.8e-4 relative. 1e-3 covers the rounding and nothing more.
  const double kTable = 1e-3;
  // Every particle of an isotropically loaded simple-cubic lattice has the same cell (the box
  // walls lie a0/2 beyond the outer layer), so R agrees up to round-off of the R solve (~1e-13).
  const double kSymmetry = 1e-9;
  // Isotropy and the balance of the punches hold up to the equilibrium residual (tolerance 1e-6
  // of the mean contact force), so pressures of different walls agree to that order.
  const double kIsotropy = 1e-6;
  // curve.csv prints 12 significant digits and the run stops exactly at the target.
  const double kTarget = 1e-9;

  for (int t = 0; t < 4; ++t) {
    const TableRow& row = table[t];
    DYNAMIC_SECTION("D = " << D_text[t]) {
      ScratchDir tmp("sc_lattice");
      const std::string out = tmp / "out";
      const std::string command =
          quoted(ETS_BINARY) + " run " + quoted(std::string(ETS_SOURCE_DIR) + "/cases/sc_lattice_box.toml") +
          " --out " + quoted(out) + " --set loading.target_solid_fraction=" + D_text[t] + " > " +
          quoted(tmp / "run.log") + " 2> " + quoted(tmp / "run.err");
      const int rc = run_command(command);
      INFO(command << "\nstdout:\n" << slurp(tmp / "run.log") << "stderr:\n" << slurp(tmp / "run.err"));
      REQUIRE(rc == 0);

      const ets::ParticleTable particles = ets::read_particles_csv(out + "/particles.csv");
      REQUIRE(particles.bed.size() == 27);
      REQUIRE(particles.state.size() == 27);

      // The centre particle: the one nearest the centroid of the lattice (the box centre).
      ets::Vec3 centroid = ets::Vec3::Zero();
      for (const ets::Vec3& x : particles.bed.x) centroid += x / 27.0;
      int centre = 0;
      for (int i = 1; i < 27; ++i)
        if ((particles.bed.x[i] - centroid).norm() < (particles.bed.x[centre] - centroid).norm())
          centre = i;
      const double R0 = particles.bed.R0[centre];
      CHECK(rel_diff(R0, 0.5e-3) < 1e-15);  // R0 is written with 17 digits: read back exactly
      const double R_over_R0 = particles.state.R[centre] / R0;
      INFO("centre particle " << centre << ": R/R0 = " << R_over_R0);
      CHECK(rel_diff(R_over_R0, row.R_over_R0) < kTable);
      for (int i = 0; i < 27; ++i) {
        INFO("particle " << i << ": R = " << particles.state.R[i]);
        CHECK(rel_diff(particles.state.R[i], particles.state.R[centre]) < kSymmetry);
      }
      const double P_over_H = particles.state.P[centre] / H;
      INFO("P/H = " << P_over_H);
      CHECK(rel_diff(P_over_H, row.P_over_H) < kTable);

      const std::map<std::string, double> last = last_csv_row(out + "/curve.csv");
      for (const char* column : {"solid_fraction", "upper_punch_pressure", "lower_punch_pressure",
                                 "die_wall_pressure"})
        REQUIRE(last.count(column) == 1);
      const double upper = last.at("upper_punch_pressure");
      INFO("curve.csv last row: D = " << last.at("solid_fraction") << ", upper " << upper
                                      << " Pa, lower " << last.at("lower_punch_pressure")
                                      << " Pa, side walls " << last.at("die_wall_pressure") << " Pa");
      CHECK(rel_diff(last.at("solid_fraction"), row.D) < kTarget);
      CHECK(rel_diff(upper / H, row.sigma_over_H) < kTable);
      CHECK(rel_diff(last.at("die_wall_pressure"), upper) < kIsotropy);
      CHECK(rel_diff(last.at("lower_punch_pressure"), upper) < kIsotropy);

      const std::string verify = quoted(ETS_BINARY) + " verify " + quoted(out) + " > " +
                                 quoted(tmp / "verify.log") + " 2> " + quoted(tmp / "verify.err");
      const int vrc = run_command(verify);
      INFO(verify << "\nstdout:\n" << slurp(tmp / "verify.log") << "stderr:\n" << slurp(tmp / "verify.err"));
      CHECK(vrc == 0);
    }
  }
}
