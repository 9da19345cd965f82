#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "ets/error.h"
#include "ets/io/case_file.h"

using namespace ets;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

const char* const kCylinder = R"(# the demo
[container]
shape = "cylinder"
radius = 5e-3

[particles]
count = 1000
diameter_min = 0.9e-3
diameter_max = 1.1e-3
seed = 1

[material]
hardness = 50e6
bulk_modulus = 7e9
alpha = 5
beta = 3
porosity = 0.25
densification = true

[loading]
target_solid_fraction = 0.9
increments = 50

[solver]
method = "lbfgs"
tolerance = 1e-6
stagger = "converged"
stagger_tol = 1e-6

[output]
dir = "results/mcc_die"
)";

const char* const kBox = R"(
[container]
shape = "box"
size = [4e-3, 4e-3, 6e-3]
[particles]
count = 50
diameter_min = 1e-3
diameter_max = 1e-3
[material]
hardness = 1e6
bulk_modulus = 1e9
[loading]
target_solid_fraction = 0.8
strain_ratio = [1, 1, 0]
)";

/// `text` with the first occurrence of `from` replaced by `to` (which must be there).
std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

CaseSpec parse(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return parse_case(text, "cases/demo.toml", overrides);
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("ets_case_test_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

void write(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

}  // namespace

TEST_CASE("case file: the demo case is read with its defaults", "[io][case]") {
  const CaseSpec s = parse(kCylinder);
  CHECK(s.path == "cases/demo.toml");
  CHECK(s.container.shape == ContainerShape::Cylinder);
  CHECK(s.container.radius == 5e-3);
  CHECK(s.container.z_top == 0.0);
  CHECK(s.particles.count == 1000);
  CHECK(s.particles.diameter_min == 0.9e-3);
  CHECK(s.particles.diameter_max == 1.1e-3);
  CHECK(s.particles.seed == 1);
  CHECK(s.particles.file.empty());
  CHECK(s.material.hardness == 50e6);
  CHECK(s.material.bulk_modulus == 7e9);
  CHECK(s.material.alpha == 5.0);  // an integer where a float is expected
  CHECK(s.material.porosity == 0.25);
  CHECK(s.material.densification);
  CHECK(s.loading.target_solid_fraction == 0.9);
  CHECK(s.loading.increments == 50);
  CHECK(s.solver.method == Method::Lbfgs);
  CHECK(s.solver.stagger == Stagger::Converged);
  CHECK(s.solver.max_passes == 50);
  CHECK(s.solver.max_iterations == 20000);
  CHECK_FALSE(s.solver.linearised_volumes);
  CHECK(s.solver.consistent_newton == 1e-3);
  CHECK(parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\nconsistent_newton = 0"))
            .solver.consistent_newton == 0.0);
  CHECK(s.solver.consistent_relaxation == 5000);
  CHECK(parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\nconsistent_relaxation = 0"))
            .solver.consistent_relaxation == 0);
  CHECK(s.solver.pass_forcing == 0.01);
  CHECK(parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\npass_forcing = 0"))
            .solver.pass_forcing == 0.0);
  CHECK(parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\nlinearised_volumes = true"))
            .solver.linearised_volumes);
  CHECK(s.solver.local_cells);
  CHECK_FALSE(parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\nlocal_cells = false"))
                  .solver.local_cells);
  CHECK(s.solver.cell_topology);
  CHECK_FALSE(parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\ncell_topology = false"))
                  .solver.cell_topology);
  CHECK(s.solver.preconditioner == FeedbackCoupling::exact);
  CHECK(parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\npreconditioner = \"bounded\""))
            .solver.preconditioner == FeedbackCoupling::bounded);
  CHECK(s.output.dir == "results/mcc_die");
  CHECK(s.output.vtk_every == 10);
  CHECK(std::string(to_string(Method::Fire)) == "fire");
  CHECK(std::string(to_string(Stagger::Lagged)) == "lagged");

  const CaseSpec d = parse(edit(kCylinder, "dir = \"results/mcc_die\"", ""));
  CHECK(d.output.dir == "results/demo");
}

TEST_CASE("case file: the effective text reads back to the same case", "[io][case]") {
  for (const char* text : {kCylinder, kBox}) {
    const CaseSpec a = parse(text);
    const CaseSpec b = parse(a.text);
    CHECK(b.text == a.text);
    CHECK(b.container.shape == a.container.shape);
    CHECK(b.container.radius == a.container.radius);
    CHECK(b.container.size == a.container.size);
    CHECK(b.particles.count == a.particles.count);
    CHECK(b.particles.diameter_min == a.particles.diameter_min);
    CHECK(b.material.hardness == a.material.hardness);
    CHECK(b.material.densification == a.material.densification);
    CHECK(b.loading.target_solid_fraction == a.loading.target_solid_fraction);
    CHECK(b.loading.strain_ratio == a.loading.strain_ratio);
    CHECK(b.solver.method == a.solver.method);
  }
  const CaseSpec box = parse(kBox);
  CHECK(box.container.size == Vec3(4e-3, 4e-3, 6e-3));
  CHECK(box.loading.strain_ratio == Vec3(1, 1, 0));
}

TEST_CASE("case file: every error names the key and the value", "[io][case]") {
  SECTION("missing key") {
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "hardness = 50e6", "")),
                        Contains("material.hardness") && Contains("(missing)"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "shape = \"cylinder\"", "")),
                        Contains("container.shape") && Contains("\"box\""));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "radius = 5e-3", "")),
                        Contains("container.radius") && Contains("(missing)"));
    REQUIRE_THROWS_WITH(parse(edit(kBox, "size = [4e-3, 4e-3, 6e-3]", "")),
                        Contains("container.size") && Contains("(missing)"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "count = 1000", "")),
                        Contains("particles.count") && Contains("particles.file"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "target_solid_fraction = 0.9", "")),
                        Contains("loading.target_solid_fraction") && Contains("(missing)"));
  }
  SECTION("wrong type") {
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "hardness = 50e6", "hardness = \"hard\"")),
                        Contains("cases/demo.toml") && Contains("material.hardness") &&
                            Contains("\"hard\"") && Contains("expected a float"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "increments = 50", "increments = 50.0")),
                        Contains("loading.increments") && Contains("50.0") &&
                            Contains("expected an integer"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "densification = true", "densification = 1")),
                        Contains("material.densification") && Contains("boolean"));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\nlinearised_volumes = \"yes\"")),
        Contains("solver.linearised_volumes") && Contains("\"yes\"") && Contains("boolean"));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\nlocal_cells = 1")),
        Contains("solver.local_cells") && Contains("boolean"));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\ncell_topology = \"on\"")),
        Contains("solver.cell_topology") && Contains("boolean"));
    REQUIRE_THROWS_WITH(parse(edit(kBox, "size = [4e-3, 4e-3, 6e-3]", "size = [4e-3, 4e-3]")),
                        Contains("container.size") && Contains("[0.004, 0.004]") &&
                            Contains("3"));
    REQUIRE_THROWS_WITH(
        parse("output = 3\n" + edit(kCylinder, "[output]\ndir = \"results/mcc_die\"\n", "")),
        Contains("output = 3") && Contains("expected a table"));
  }
  SECTION("out of range") {
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "radius = 5e-3", "radius = -5e-3")),
                        Contains("container.radius") && Contains("-0.005") && Contains("> 0"));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "target_solid_fraction = 0.9", "target_solid_fraction = 1.5")),
        Contains("loading.target_solid_fraction") && Contains("1.5") && Contains("(0, 1)"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "tolerance = 1e-6", "tolerance = 0.2")),
                        Contains("solver.tolerance") && Contains("0.2") && Contains("(0, 0.1]"));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\nconsistent_newton = 1")),
        Contains("solver.consistent_newton") && Contains("1") && Contains("[0, 1)"));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\nconsistent_relaxation = -1")),
        Contains("solver.consistent_relaxation") && Contains("-1") && Contains(">= 0"));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\npass_forcing = -0.1")),
        Contains("solver.pass_forcing") && Contains("-0.1") && Contains("[0, 1)"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "increments = 50", "increments = 0")),
                        Contains("loading.increments") && Contains("= 0") &&
                            Contains("[1, 1000000]"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "diameter_max = 1.1e-3", "diameter_max = 0.8e-3")),
                        Contains("particles.diameter_max") && Contains("0.0008"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "seed = 1", "seed = -1")),
                        Contains("particles.seed") && Contains("-1"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "radius = 5e-3", "radius = nan")),
                        Contains("container.radius") && Contains("nan"));
    REQUIRE_THROWS_WITH(parse(edit(kBox, "strain_ratio = [1, 1, 0]", "strain_ratio = [0, 0, 0]")),
                        Contains("loading.strain_ratio") && Contains("[0, 0, 0]"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "bulk_modulus = 7e9", "bulk_modulus = 1e8")),
                        Contains("material.bulk_modulus") && Contains("1e+08"));
  }
  SECTION("unknown key") {
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "hardness = 50e6", "hardness = 50e6\nhardnes = 1")),
                        Contains("material.hardnes = 1") && Contains("hardness, bulk_modulus"));
  }
  SECTION("unknown section") {
    REQUIRE_THROWS_WITH(parse(std::string(kCylinder) + "[outputs]\nvtk = 1\n"),
                        Contains("outputs") && Contains("container, particles"));
  }
  SECTION("bad enum word") {
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "\"lbfgs\"", "\"bfgs\"")),
                        Contains("solver.method") && Contains("\"bfgs\"") &&
                            Contains("\"fire\", \"lbfgs\", \"newton\", \"auto\""));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "\"converged\"", "\"lag\"")),
                        Contains("solver.stagger") && Contains("\"lag\"") &&
                            Contains("\"converged\", \"lagged\""));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "stagger_tol = 1e-6", "stagger_tol = 1e-6\npreconditioner = \"ilu\"")),
        Contains("solver.preconditioner") && Contains("\"ilu\"") &&
            Contains("\"exact\", \"bounded\""));
  }
  SECTION("both a particle file and a fill") {
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "seed = 1", "seed = 1\nfile = \"bed.csv\"")),
                        Contains("particles.count") && Contains("1000") &&
                            Contains("particles.file"));
  }
  SECTION("a settle budget out of range, or without a fill") {
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "seed = 1", "seed = 1\nsettle_iterations = 0")),
                        Contains("particles.settle_iterations") && Contains("0") &&
                            Contains(">= 1"));
    const std::string file_bed =
        edit(edit(edit(kCylinder, "count = 1000\n", ""), "diameter_min = 0.9e-3\n", ""),
             "diameter_max = 1.1e-3\n", "file = \"bed.csv\"\n");
    REQUIRE_NOTHROW(parse(file_bed));
    REQUIRE_THROWS_WITH(parse(edit(file_bed, "seed = 1", "seed = 1\nsettle_iterations = 100")),
                        Contains("particles.settle_iterations") && Contains("100") &&
                            Contains("particles.file"));
    REQUIRE_THROWS_WITH(parse(edit(file_bed, "seed = 1", "seed = 1\nlevel = true")),
                        Contains("particles.level") && Contains("true") && Contains("particles.file"));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "seed = 1", "seed = 1\nlevel = 1")),
                        Contains("particles.level") && Contains("1"));
  }
  SECTION("a key of the other shape") {
    REQUIRE_THROWS_WITH(parse(edit(kBox, "[particles]", "radius = 1e-3\n[particles]")),
                        Contains("container.radius") && Contains("0.001") &&
                            Contains("\"cylinder\""));
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "radius = 5e-3", "radius = 5e-3\nsize = [1, 1, 1]")),
                        Contains("container.size") && Contains("[1, 1, 1]") &&
                            Contains("\"box\""));
    REQUIRE_THROWS_WITH(
        parse(edit(kCylinder, "increments = 50", "increments = 50\nstrain_ratio = [0, 0, 1]")),
        Contains("loading.strain_ratio") && Contains("\"box\""));
  }
  SECTION("bad --set") {
    REQUIRE_THROWS_WITH(parse(kCylinder, {"solver.method"}),
                        Contains("--set") && Contains("solver.method"));
    REQUIRE_THROWS_WITH(parse(kCylinder, {"solver.metod=fire"}),
                        Contains("--set") && Contains("solver.metod = fire") &&
                            Contains("tolerance"));
    REQUIRE_THROWS_WITH(parse(kCylinder, {"solvers.method=fire"}),
                        Contains("--set") && Contains("solvers.method"));
    REQUIRE_THROWS_WITH(parse(kCylinder, {"loading.increments=0"}),
                        Contains("--set: loading.increments = 0"));
    try {
      parse(kCylinder, {"solver=fire"});
      FAIL("no InputError");
    } catch (const InputError& e) {
      CHECK(e.file() == "--set");
      CHECK(e.key() == "solver");
    }
  }
  SECTION("TOML syntax") {
    REQUIRE_THROWS_WITH(parse(edit(kCylinder, "radius = 5e-3", "radius = = 5e-3")),
                        Contains("line 4") && Contains("radius = = 5e-3"));
  }
  SECTION("the error carries file and key") {
    try {
      parse(edit(kCylinder, "porosity = 0.25", "porosity = 1.0"));
      FAIL("no InputError");
    } catch (const InputError& e) {
      CHECK(e.file() == "cases/demo.toml");
      CHECK(e.key() == "material.porosity");
    }
  }
}

TEST_CASE("case file: --set overrides apply and appear in the text", "[io][case]") {
  const CaseSpec s = parse(kCylinder, {"solver.method=fire", "loading.increments=10",
                                       "output.dir=out/run 1", "particles.fill_height = 0.02",
                                       "material.densification=false"});
  CHECK(s.solver.method == Method::Fire);
  CHECK(s.loading.increments == 10);
  CHECK(s.output.dir == "out/run 1");
  CHECK(s.particles.fill_height == 0.02);
  CHECK(s.particles.settle_iterations == 20000);
  CHECK(parse(kCylinder, {"particles.settle_iterations=80000"}).particles.settle_iterations == 80000);
  CHECK_FALSE(s.particles.level);
  CHECK(parse(kCylinder, {"particles.level=true"}).particles.level);
  CHECK_FALSE(s.material.densification);
  CHECK_THAT(s.text, Contains("method = \"fire\"") && Contains("increments = 10") &&
                         Contains("dir = \"out/run 1\"") && Contains("fill_height = 0.02") &&
                         Contains("densification = false"));
  // An override may add a key to a section the file does not have.
  const CaseSpec z = parse(edit(kCylinder, "[output]\ndir = \"results/mcc_die\"", ""),
                           {"output.vtk_every=0"});
  CHECK(z.output.vtk_every == 0);
  CHECK_THAT(z.text, Contains("[output]\nvtk_every = 0"));
}

TEST_CASE("case file: particles.file is resolved against the case folder", "[io][case]") {
  TempDir dir;
  fs::create_directories(dir.path / "cases");
  const std::string text =
      edit(edit(edit(kCylinder, "count = 1000\n", ""), "diameter_min = 0.9e-3\n", ""),
           "diameter_max = 1.1e-3\n", "file = \"../beds/bed.csv\"\n");
  write(dir.path / "cases" / "c.toml", text);
  const CaseSpec s = read_case((dir.path / "cases" / "c.toml").string());
  CHECK(fs::path(s.particles.file) == (dir.path / "beds" / "bed.csv").lexically_normal());
  CHECK(s.particles.count == 0);

  REQUIRE_THROWS_WITH(read_case((dir.path / "none.toml").string()), Contains("none.toml"));
}

TEST_CASE("case file: final_case_text rebuilds the final state", "[io][case]") {
  TempDir dir;
  SECTION("cylinder") {
    const CaseSpec spec = parse(kCylinder, {"solver.stagger=lagged", "solver.max_passes=7",
                                            "solver.preconditioner=bounded"});
    const Container final_container = Container::cylinder(5e-3, 0.0, 7.123456789012345e-3);
    write(dir.path / "final.toml", final_case_text(spec, final_container, "particles.csv"));
    const CaseSpec f = read_case((dir.path / "final.toml").string());
    CHECK(f.container.shape == ContainerShape::Cylinder);
    CHECK(f.container.radius == 5e-3);
    CHECK(f.container.z_top == 7.123456789012345e-3);
    CHECK(fs::path(f.particles.file) == (dir.path / "particles.csv").lexically_normal());
    CHECK(f.material.hardness == spec.material.hardness);
    CHECK(f.material.bulk_modulus == spec.material.bulk_modulus);
    CHECK(f.material.alpha == spec.material.alpha);
    CHECK(f.material.beta == spec.material.beta);
    CHECK(f.material.porosity == spec.material.porosity);
    CHECK(f.material.densification == spec.material.densification);
    CHECK(f.solver.method == spec.solver.method);
    CHECK(f.solver.tolerance == spec.solver.tolerance);
    CHECK(f.solver.stagger == Stagger::Lagged);
    CHECK(f.solver.stagger_tol == spec.solver.stagger_tol);
    CHECK(f.solver.max_passes == 7);
    CHECK(f.solver.preconditioner == FeedbackCoupling::bounded);
    CHECK(f.solver.max_iterations == spec.solver.max_iterations);
    CHECK(f.loading.target_solid_fraction == spec.loading.target_solid_fraction);
    CHECK(f.output.dir == spec.output.dir);
  }
  SECTION("box") {
    const CaseSpec spec = parse(kBox);
    const Vec3 hi(1.7e-3, 1.9e-3, 5.1e-3);
    const Container final_container = Container::box(Vec3(-hi.x(), -hi.y(), 0.0), hi);
    write(dir.path / "final.toml", final_case_text(spec, final_container, "particles.csv"));
    const CaseSpec f = read_case((dir.path / "final.toml").string());
    CHECK(f.container.shape == ContainerShape::Box);
    CHECK(f.container.size == Vec3(2 * hi.x(), 2 * hi.y(), hi.z()));
    CHECK(f.loading.strain_ratio == spec.loading.strain_ratio);
    CHECK(f.particles.count == 0);
    CHECK(f.output.dir == "results/demo");
  }
}

TEST_CASE("case file: force control needs a target pressure and no target solid fraction",
          "[io][case]") {
  const std::string force = edit(kCylinder, "target_solid_fraction = 0.9",
                                 "control = \"force\"\ntarget_pressure = 40e6");
  const CaseSpec c = parse(force);
  CHECK(c.loading.control == Control::Force);
  CHECK(c.loading.target_pressure == 40e6);
  CHECK(parse(c.text).loading.target_pressure == 40e6);  // the effective text keeps it
  REQUIRE_THROWS_WITH(parse(edit(force, "target_pressure = 40e6", "")),
                      Contains("loading.target_pressure") && Contains("required"));
  REQUIRE_THROWS_WITH(parse(edit(force, "target_pressure = 40e6", "target_pressure = -1")),
                      Contains("loading.target_pressure") && Contains("-1"));
  REQUIRE_THROWS_WITH(parse(edit(force, "increments", "target_solid_fraction = 0.9\nincrements")),
                      Contains("loading.target_solid_fraction") && Contains("force"));
  REQUIRE_THROWS_WITH(parse(edit(kCylinder, "increments", "target_pressure = 1e6\nincrements")),
                      Contains("loading.target_pressure") && Contains("only with"));
  REQUIRE_THROWS_WITH(parse(edit(kCylinder, "increments", "control = \"servo\"\nincrements")),
                      Contains("loading.control") && Contains("\"servo\""));
}

TEST_CASE("case file: adaptive increments need their step bounds", "[io][case]") {
  const std::string adaptive =
      edit(kCylinder, "increments = 50", "increments = 50\nadaptive = true\nmin_step = 0.002\nmax_step = 0.02");
  const CaseSpec c = parse(adaptive);
  CHECK(c.loading.adaptive);
  CHECK(c.loading.min_step == 0.002);
  CHECK(c.loading.max_step == 0.02);
  CHECK(parse(c.text).loading.max_step == 0.02);
  REQUIRE_THROWS_WITH(parse(edit(adaptive, "min_step = 0.002\n", "")),
                      Contains("loading.min_step") && Contains("required"));
  REQUIRE_THROWS_WITH(parse(edit(adaptive, "max_step = 0.02", "max_step = 0.001")),
                      Contains("loading.max_step") && Contains("0.001") && Contains(">= loading.min_step"));
  REQUIRE_THROWS_WITH(parse(edit(kCylinder, "increments = 50", "increments = 50\nmax_step = 0.02")),
                      Contains("loading.max_step") && Contains("only with loading.adaptive"));
}
