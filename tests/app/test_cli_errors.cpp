// Bad input through the real `ets` binary: each defect stops `ets run` with exit code 2, one
// error line on stderr naming the key (and the value as written), and no output folder at all.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/cli.h"

namespace fs = std::filesystem;
using ets::test::quoted;
using ets::test::run_command;
using ets::test::ScratchDir;
using ets::test::slurp;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

/// A valid, fast case: a die of radius 2 mm with four touching granules (R0 = 0.5 mm) in a
/// square at z = R0, compacted axially from D = 1/6 to 0.18 in four increments.
const char* const kCase = R"(# four granules in a small die
[container]
shape = "cylinder"
radius = 2e-3

[particles]
file = "bed.csv"

[material]
hardness = 1e8
bulk_modulus = 1e10
alpha = 5
beta = 3
porosity = 0
densification = false

[loading]
target_solid_fraction = 0.18
increments = 4

[solver]
method = "lbfgs"
tolerance = 1e-6
stagger = "converged"
)";

const char* const kBed =
    "x,y,z,R0\n"
    "-0.5e-3,-0.5e-3,0.5e-3,0.5e-3\n"
    "0.5e-3,-0.5e-3,0.5e-3,0.5e-3\n"
    "-0.5e-3,0.5e-3,0.5e-3,0.5e-3\n"
    "0.5e-3,0.5e-3,0.5e-3,0.5e-3\n";

/// `text` with its first occurrence of `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

struct Outcome {
  int rc;
  std::string err, log;
  bool out_exists, running_exists;
};

/// Writes case.toml and bed.csv into a fresh folder and runs `ets run case.toml --out DIR/out`.
Outcome run_case_text(const ScratchDir& dir, const std::string& case_text, const std::string& bed,
                      const std::string& extra_args = "") {
  write_text(dir / "case.toml", case_text);
  write_text(dir / "bed.csv", bed);
  const std::string out = dir / "out";
  const std::string command = quoted(ETS_BINARY) + " run " + quoted(dir / "case.toml") +
                              " --out " + quoted(out) + extra_args + " > " +
                              quoted(dir / "run.log") + " 2> " + quoted(dir / "run.err");
  Outcome o;
  o.rc = run_command(command);
  o.err = slurp(dir / "run.err");
  o.log = slurp(dir / "run.log");
  o.out_exists = fs::exists(out);
  o.running_exists = fs::exists(out + ".running");
  return o;
}

struct BadInput {
  const char* what;
  std::string case_text, bed, extra_args;
  std::vector<std::string> expected;  ///< fragments the error line must contain
};

}  // namespace

TEST_CASE("the four-granule base case of the error tests runs", "[app][cli]") {
  // Without this the exit-2 checks below could pass for a reason other than the defect.
  ScratchDir dir("cli_ok");
  const Outcome o = run_case_text(dir, kCase, kBed);
  INFO("stdout:\n" << o.log << "stderr:\n" << o.err);
  CHECK(o.rc == 0);
  CHECK(o.out_exists);
  CHECK(!o.running_exists);
}

TEST_CASE("ets run rejects bad input with exit code 2 and no output folder", "[app][cli]") {
  const std::string base = kCase;
  const std::vector<BadInput> cases = {
      {"a missing required key", replaced(base, "hardness = 1e8\n", ""), kBed, "",
       {"material.hardness"}},
      {"a wrong type", replaced(base, "hardness = 1e8", "hardness = \"hard\""), kBed, "",
       {"material.hardness", "hard"}},
      {"an out-of-range value", replaced(base, "porosity = 0", "porosity = 1.5"), kBed, "",
       {"material.porosity", "1.5"}},
      // "material.hardnes" is a prefix of the valid key's name, so the check includes " = 1".
      {"an unknown key", replaced(base, "hardness = 1e8\n", "hardness = 1e8\nhardnes = 1\n"), kBed,
       "", {"material.hardnes = 1"}},
      {"an unknown --set key", base, kBed, " --set material.softness=3",
       {"--set", "material.softness", "3"}},
      {"a particle file with a NaN", base,
       replaced(kBed, "\n0.5e-3,-0.5e-3,", "\n0.5e-3,nan,"), "",
       {"bed.csv", "line 3", "column y", "nan"}},
      // Centre at r = 2.55 mm, beyond the die radius of 2 mm.
      {"a particle outside the die", base,
       replaced(kBed, "\n0.5e-3,-0.5e-3,", "\n2.5e-3,-0.5e-3,"), "",
       {"bed.csv", "line 3, columns x,y,z", "0.0025"}},
      // The same after a blank line, which the reader skips: the file's line, not the row's.
      {"a particle outside the die, after a blank line", base,
       replaced(kBed, "\n0.5e-3,-0.5e-3,", "\n\n2.5e-3,-0.5e-3,"), "",
       {"bed.csv", "line 4, columns x,y,z", "0.0025"}},
  };

  for (const BadInput& bad : cases) {
    DYNAMIC_SECTION(bad.what) {
      ScratchDir dir("cli_bad");
      const Outcome o = run_case_text(dir, bad.case_text, bad.bed, bad.extra_args);
      INFO(bad.what << "\nstdout:\n" << o.log << "stderr:\n" << o.err);
      CHECK(o.rc == 2);
      for (const std::string& fragment : bad.expected) {
        INFO("expected in stderr: " << fragment);
        CHECK(o.err.find(fragment) != std::string::npos);
      }
      CHECK(!o.out_exists);
      CHECK(!o.running_exists);
    }
  }
}

TEST_CASE("ets scan|sensitivity|fit reject bad input with exit code 2 before any run", "[app][cli]") {
  ScratchDir dir("cli_many");
  const std::string case_path = (dir.path / "case.toml").string();
  write_text(case_path, kCase);
  write_text((dir.path / "bed.csv").string(), kBed);
  write_text((dir.path / "empty.csv").string(), "");
  const std::string out = (dir.path / "out").string();
  const std::string err = (dir.path / "err.txt").string();
  struct Bad {
    std::string args, fragment;
  };
  const std::vector<Bad> cases = {
      {"scan " + quoted(case_path) + " --grid material.hardness=1e8,abc", "material.hardness = abc"},
      {"scan " + quoted(case_path) + " --grid material.hardnes=1e8,2e8", "material.hardnes"},
      {"scan " + quoted(case_path) + " --grid material.hardness=1e8,4e9", "material.bulk_modulus"},
      {"scan " + quoted(case_path) + " --grid particles.count=4,8", "particles.count"},
      {"scan " + quoted(case_path) + " --grid material.alpha=2,3 --shard 2/2", "--shard"},
      {"sensitivity " + quoted(case_path) + " --params hardness,hardnes", "hardnes"},
      {"fit " + quoted(case_path) + " --data " + quoted((dir.path / "empty.csv").string()) +
           " --params hardness", "empty"},
      {"fit " + quoted(case_path) + " --data " + quoted((dir.path / "none.csv").string()) +
           " --params hardness", "none.csv"},
  };
  for (const Bad& b : cases) {
    INFO(b.args);
    const int rc = run_command(std::string(ETS_BINARY) + " " + b.args + " --out " + quoted(out) +
                               " >/dev/null 2>" + quoted(err));
    CHECK(rc == 2);
    CHECK(slurp(err).find(b.fragment) != std::string::npos);
    CHECK(!fs::exists(fs::path(out) / "bed.csv"));  // nothing was filled or run
  }
}
