// `ets verify` through the real binary: a finished run verifies (exit 0), a run whose
// particles.csv was edited no longer reproduces (exit 1), and a malformed one is bad input (2).
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "support/cli.h"

using ets::test::quoted;
using ets::test::run_command;
using ets::test::ScratchDir;
using ets::test::slurp;
using ets::test::split_commas;

namespace {

std::string join_commas(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t k = 0; k < fields.size(); ++k) line += (k ? "," : "") + fields[k];
  return line;
}

/// Rewrites field `column` of the particle row with id `id` in particles.csv through `edit`.
template <class Edit>
void edit_particle(const std::string& path, int id, const std::string& column, Edit edit) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  in.close();
  REQUIRE(lines.size() > 1);
  const std::vector<std::string> header = split_commas(lines[0]);
  std::size_t cid = header.size(), ccol = header.size();
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == "id") cid = k;
    if (header[k] == column) ccol = k;
  }
  REQUIRE(cid < header.size());
  REQUIRE(ccol < header.size());
  bool found = false;
  for (std::size_t l = 1; l < lines.size(); ++l) {
    std::vector<std::string> fields = split_commas(lines[l]);
    if (fields.size() != header.size() || std::stoi(fields[cid]) != id) continue;
    fields[ccol] = edit(fields[ccol]);
    lines[l] = join_commas(fields);
    found = true;
  }
  REQUIRE(found);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  for (const std::string& line : lines) out << line << '\n';
  REQUIRE(out.good());
}

struct Verify {
  int rc;
  std::string log, err;
};

Verify verify(const ScratchDir& tmp, const std::string& dir) {
  const std::string command = quoted(ETS_BINARY) + " verify " + quoted(dir) + " > " +
                              quoted(tmp / "verify.log") + " 2> " + quoted(tmp / "verify.err");
  Verify v;
  v.rc = run_command(command);
  v.log = slurp(tmp / "verify.log");
  v.err = slurp(tmp / "verify.err");
  return v;
}

// `ets run` of cases/`case_file` into `out` with `sets`; it must succeed.
void run_case(const ScratchDir& tmp, const std::string& case_file, const std::string& out,
              const std::string& sets) {
  const std::string run = quoted(ETS_BINARY) + " run " +
                          quoted(std::string(ETS_SOURCE_DIR) + "/cases/" + case_file) +
                          " --out " + quoted(out) + " " + sets + " > " + quoted(tmp / "run.log") +
                          " 2> " + quoted(tmp / "run.err");
  const int rc = run_command(run);
  INFO(run << "\nstdout:\n" << slurp(tmp / "run.log") << "stderr:\n" << slurp(tmp / "run.err"));
  REQUIRE(rc == 0);
}

}  // namespace

TEST_CASE("ets verify passes a finished run, fails an edited one, rejects a malformed one",
          "[app][verify]") {
  ScratchDir tmp("verify");
  const std::string out = tmp / "out";
  // The sc lattice in five increments to D = 0.6: every granule is in contact (P̄ = H), so
  // both the forces and the cells depend on each position.
  run_case(tmp, "sc_lattice_box.toml", out,
           "--set loading.target_solid_fraction=0.6 --set loading.increments=5");

  {
    const Verify v = verify(tmp, out);
    INFO("verify of the finished run:\n" << v.log << v.err);
    CHECK(v.rc == 0);
    // Its final.toml given instead of the folder: the same check.
    const Verify f = verify(tmp, out + "/final.toml");
    INFO("verify of its final.toml:\n" << f.log << f.err);
    CHECK(f.rc == 0);
    CHECK(f.log.find("passed: equilibrium verified") != std::string::npos);
    // A folder without a run: the missing file is named.
    const Verify m = verify(tmp, tmp / "nowhere");
    CHECK(m.rc == 2);
    CHECK(m.err.find("final.toml") != std::string::npos);
  }

  const std::string particles = out + "/particles.csv";
  const std::string original = slurp(particles);

  SECTION("moving one particle by 1 % of R0 fails verification") {
    // Particle 13 is the centre of the 3×3×3 lattice (R0 = 0.5 mm). A shift of 5 µm moves its
    // x faces by 2.5 µm, changing its x neighbours' V_cell by ~3e-3 relative (cell width ~0.86
    // mm at D = 0.6): far beyond verify's 1e-9 reproduction limit.
    const double R0 = 0.5e-3;
    edit_particle(particles, 13, "x", [&](const std::string& text) {
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "%.17g", std::stod(text) + 0.01 * R0);
      return std::string(buffer);
    });
    REQUIRE(slurp(particles) != original);
    const Verify v = verify(tmp, out);
    INFO("verify of the edited run:\n" << v.log << v.err);
    CHECK(v.rc == 1);
    CHECK(v.log.find("FAILED") != std::string::npos);
  }

  SECTION("a non-numeric field is bad input") {
    edit_particle(particles, 13, "x", [](const std::string&) { return std::string("abc"); });
    const Verify v = verify(tmp, out);
    INFO("verify of the corrupted run:\n" << v.log << v.err);
    CHECK(v.rc == 2);
    CHECK(v.err.find("particles.csv") != std::string::npos);
    CHECK(v.err.find("column x = abc") != std::string::npos);
  }
}

TEST_CASE("ets verify says why a lagged run is out of balance", "[app][verify]") {
  // A lagged run of a poured bed: each increment balances its frozen pass; the state updated
  // after it, which final.toml holds, is off by about the increment. Verify fails it and says so.
  ScratchDir tmp("verify_lagged");
  const std::string out = tmp / "out";
  run_case(tmp, "mcc_die.toml", out,
           "--set particles.count=40 --set container.radius=1.71e-3"
           " --set loading.target_solid_fraction=0.6 --set loading.increments=5"
           " --set 'solver.stagger=\"lagged\"'");
  const Verify v = verify(tmp, out);
  INFO("verify of the lagged run:\n" << v.log << v.err);
  CHECK(v.rc == 1);
  CHECK(v.log.find("FAILED: residual ratio above the tolerance; a lagged run") != std::string::npos);
  CHECK(v.log.find("does not follow") == std::string::npos);  // its state still reproduces
}
