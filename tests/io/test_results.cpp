#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "ets/error.h"
#include "ets/io/json.h"
#include "ets/io/plot.h"
#include "ets/io/results.h"
#include "ets/io/summary.h"
#include "ets/io/vtk.h"

using namespace ets;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("ets_results_test_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Three particles with awkward values (not representable in short decimal).
void tiny_bed(Bed& bed, ParticleState& state) {
  bed.x = {Vec3(0.1, -0.2, 1.0 / 3.0), Vec3(1e-300, 2.5e-3, 7.0 / 9.0),
           Vec3(-0.0, std::nextafter(1.0, 2.0), 3e8)};
  bed.R0 = {1.0 / 7.0, 5e-4, 0.1 + 0.2};
  state.R = {1.1 / 7.0, 5.1e-4, 0.3};
  state.V = {std::sqrt(2.0), 1e-10, 4.0};
  state.P = {5e7, 0.0, 1.5e8 / 3.0};
  state.Vpl = {1.0 / 11.0, 2e-10, 3.0};
  state.filled = {0, 1, 0};
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("results: write_file_atomic replaces the file and leaves no temporary", "[io]") {
  TempDir dir;
  const std::string path = dir / "a.txt";
  write_file_atomic(path, "first\n");
  CHECK(slurp(path) == "first\n");
  write_file_atomic(path, "second");
  CHECK(slurp(path) == "second");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path)) {
    ++files;
    CHECK(entry.path().filename() == "a.txt");
  }
  CHECK(files == 1);
  REQUIRE_THROWS_WITH(write_file_atomic(dir / "missing/b.txt", "x"), Contains("missing/b.txt"));
}

TEST_CASE("results: curve.csv has the header and one row per increment", "[io]") {
  CurveRow r;
  r.increment = 3;
  r.solid_fraction = 0.123456789012345;
  r.upper_punch_pressure = 1.5e7;
  r.passes = 4;
  r.iterations = 120;
  r.evaluations = 130;
  const std::string csv = curve_csv({r, r});
  std::istringstream in(csv);
  std::string header, row;
  std::getline(in, header);
  CHECK(header ==
        "increment,punch_position,solid_fraction,granule_fraction,upper_punch_pressure,"
        "lower_punch_pressure,die_wall_pressure,residual_ratio,solve_residual_ratio,"
        "stagger_change,passes,iterations,evaluations,seconds");
  std::getline(in, row);
  CHECK(row == "3,0,0.123456789012,0,15000000,0,0,0,0,0,4,120,130,0");
  CHECK(count(csv, "\n") == 3);
}

TEST_CASE("results: particles.csv reads back bit for bit", "[io]") {
  TempDir dir;
  Bed bed;
  ParticleState state;
  tiny_bed(bed, state);
  const std::string path = dir / "particles.csv";
  write_file_atomic(path, particles_csv(bed, state));
  const ParticleTable t = read_particles_csv(path);
  REQUIRE(t.bed.size() == 3);
  REQUIRE(t.state.size() == 3);
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k)
      CHECK(std::memcmp(&t.bed.x[i][k], &bed.x[i][k], sizeof(double)) == 0);
    CHECK(t.bed.R0[i] == bed.R0[i]);
    CHECK(t.state.R[i] == state.R[i]);
    CHECK(t.state.V[i] == state.V[i]);
    CHECK(t.state.P[i] == state.P[i]);
    CHECK(t.state.Vpl[i] == state.Vpl[i]);
    CHECK(t.state.filled[i] == state.filled[i]);
  }
}

TEST_CASE("results: a particle file may order columns freely and omit the state", "[io]") {
  TempDir dir;
  const std::string path = dir / "bed.csv";
  write_file_atomic(path, "R0, z,note,x,y\r\n5e-4,1,a,2,3\r\n\n6e-4,4,b,5,6\n");
  const ParticleTable t = read_particles_csv(path);
  REQUIRE(t.bed.size() == 2);
  CHECK(t.bed.x[1] == Vec3(5, 6, 4));
  CHECK(t.bed.R0[0] == 5e-4);
  CHECK(t.state.size() == 0);
}

TEST_CASE("results: malformed particle files are rejected naming the line", "[io]") {
  TempDir dir;
  const std::string path = dir / "bad.csv";
  auto read = [&](const std::string& text) {
    write_file_atomic(path, text);
    return read_particles_csv(path);
  };
  REQUIRE_THROWS_WITH(read("x,y,z,R0\n0,0,0,1e-3\n0,nan,0,1e-3\n"),
                      Contains("bad.csv") && Contains("line 3, column y") && Contains("nan"));
  REQUIRE_THROWS_WITH(read("x,y,z,R0\n0,0,0,1e-3\n0,1e999,0,1e-3\n"),
                      Contains("line 3, column y") && Contains("1e999"));
  REQUIRE_THROWS_WITH(read("x,y,z,R0\n0,0,abc,1e-3\n"),
                      Contains("line 2, column z") && Contains("abc"));
  REQUIRE_THROWS_WITH(read("x,y,R0\n0,0,1e-3\n"),
                      Contains("line 1, column z") && Contains("x,y,R0"));
  REQUIRE_THROWS_WITH(read("x,y,z,R0\n0,0,0,1e-3\n1,2,3\n"),
                      Contains("line 3") && Contains("1,2,3") && Contains("found 3"));
  REQUIRE_THROWS_WITH(read("x,y,z,R0\n0,0,0,0\n"),
                      Contains("line 2, column R0") && Contains("> 0"));
  REQUIRE_THROWS_WITH(read(""), Contains("line 1") && Contains("empty"));
  REQUIRE_THROWS_WITH(read("x,y,z,R0\n"), Contains("line 2") && Contains("at least one"));
  REQUIRE_THROWS_WITH(read_particles_csv(dir / "none.csv"), Contains("none.csv"));
}

TEST_CASE("json: nesting, escaping and non-finite numbers", "[io]") {
  JsonWriter w;
  w.begin_object();
  w.key("s").value("a\"b\\c\nd\x01");
  w.key("x").value(0.1);
  w.key("nan").value(std::numeric_limits<double>::quiet_NaN());
  w.key("inf").value(-std::numeric_limits<double>::infinity());
  w.key("list").begin_array().value(1).value(true).null().begin_object().end_object().end_array();
  w.key("empty").begin_array().end_array();
  w.end_object();
  CHECK(w.str() ==
        "{\n"
        "  \"s\": \"a\\\"b\\\\c\\nd\\u0001\",\n"
        "  \"x\": 0.10000000000000001,\n"
        "  \"nan\": null,\n"
        "  \"inf\": null,\n"
        "  \"list\": [\n"
        "    1,\n"
        "    true,\n"
        "    null,\n"
        "    {}\n"
        "  ],\n"
        "  \"empty\": []\n"
        "}\n");
}

TEST_CASE("summary.json has the required keys and null for NaN", "[io]") {
  RunSummary s;
  s.status = "converged";
  s.message = "reached D = 0.9";
  s.container = Container::cylinder(5e-3, 0.0, 8e-3);
  s.material.hardness = 50e6;
  s.material.bulk_modulus = 7e9;
  s.has_final = true;
  s.final.increment = 50;
  s.final.solid_fraction = 0.9;
  s.final.residual_ratio = std::numeric_limits<double>::quiet_NaN();
  s.particles = 1000;
  s.method = "lbfgs";
  s.tolerance = 1e-6;
  s.stagger = "converged";
  s.case_path = "cases/demo.toml";
  s.case_text = "[container]\nshape = \"cylinder\"\n";
  const std::string json = summary_json(s);
  for (const char* key :
       {"\"status\": \"converged\"", "\"message\"", "\"container\"", "\"shape\": \"cylinder\"",
        "\"radius\"", "\"z_bottom\"", "\"z_top\"", "\"material\"", "\"hardness\"",
        "\"bulk_modulus\"", "\"alpha\"", "\"beta\"", "\"porosity\"", "\"densification\"",
        "\"final\"", "\"solid_fraction\"", "\"granule_fraction\"", "\"upper_punch_pressure\"",
        "\"lower_punch_pressure\"", "\"die_wall_pressure\"", "\"residual_ratio\": null",
        "\"stagger_change\"", "\"increment\": 50", "\"increments\"", "\"done\"", "\"rejected\"",
        "\"particles\": 1000", "\"solver\"", "\"method\": \"lbfgs\"", "\"tolerance\"",
        "\"stagger\"", "\"seconds\"", "\"total\"", "\"fill\"", "\"tessellation\"",
        "\"geometry\"", "\"minimisation\"", "\"output\"", "\"case\"",
        "\"path\": \"cases/demo.toml\"", "\"text\": \"[container]\\nshape = \\\"cylinder\\\"\\n\""})
    CHECK_THAT(json, Contains(key));

  s.has_final = false;
  s.container = Container::box(Vec3(-1, -2, 0), Vec3(1, 2, 3));
  const std::string none = summary_json(s);
  CHECK_THAT(none, Contains("\"final\": null") && Contains("\"shape\": \"box\"") &&
                       Contains("\"x\": [\n      -1,\n      1\n    ]"));
}

TEST_CASE("vtu: one vertex per particle and the point-data arrays", "[io]") {
  Bed bed;
  ParticleState state;
  tiny_bed(bed, state);
  const std::string vtu = particles_vtu(bed, state);
  CHECK_THAT(vtu, Contains("<VTKFile type=\"UnstructuredGrid\"") &&
                      Contains("NumberOfPoints=\"3\" NumberOfCells=\"3\"") &&
                      Contains("<PointData Scalars=\"R\">"));
  for (const char* name : {"R", "R0", "V_cell", "P", "V_pl"})
    CHECK_THAT(vtu, Contains("<DataArray type=\"Float64\" Name=\"" + std::string(name) + "\""));
  CHECK_THAT(vtu, Contains("<DataArray type=\"Int32\" Name=\"filled\" format=\"ascii\">\n 0 1 0\n"));
  CHECK_THAT(vtu, Contains("Name=\"types\" format=\"ascii\">\n 1 1 1\n"));
  CHECK_THAT(vtu, Contains("Name=\"offsets\" format=\"ascii\">\n 1 2 3\n"));
  CHECK_THAT(vtu, Contains("Name=\"connectivity\" format=\"ascii\">\n 0 1 2\n"));
  // Well nested: every element opened is closed, in order.
  std::vector<std::string> open;
  for (std::size_t at = vtu.find('<'); at != std::string::npos; at = vtu.find('<', at + 1)) {
    const std::size_t end = vtu.find('>', at);
    REQUIRE(end != std::string::npos);
    const std::string tag = vtu.substr(at + 1, end - at - 1);
    if (tag[0] == '?') continue;
    if (tag[0] == '/') {
      REQUIRE(!open.empty());
      CHECK(tag.substr(1) == open.back());
      open.pop_back();
    } else if (tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find(' ')));
    }
  }
  CHECK(open.empty());
  // The points: three lines of three numbers, the last with 3e8 as z.
  const auto points = vtu.find("NumberOfComponents=\"3\" format=\"ascii\">\n");
  REQUIRE(points != std::string::npos);
  std::istringstream in(vtu.substr(vtu.find('\n', points) + 1));
  double values[9];
  for (double& v : values) REQUIRE(in >> v);
  CHECK(values[8] == 3e8);
  std::string next;
  in >> next;
  CHECK(next == "</DataArray>");
}

TEST_CASE("plot: curve.png from curve.csv, or a reason", "[io]") {
  TempDir dir;
  std::string error;
  CHECK_FALSE(plot_curve(dir / "none.csv", dir / "curve.png", &error));
  CHECK_THAT(error, Contains("none.csv"));
  write_file_atomic(dir / "short.csv", "increment,solid_fraction\n1,0.5\n");
  CHECK_FALSE(plot_curve(dir / "short.csv", dir / "curve.png", &error));
  CHECK_THAT(error, Contains("upper_punch_pressure"));

  std::vector<CurveRow> rows;
  for (int i = 1; i <= 5; ++i) {
    CurveRow r;
    r.increment = i;
    r.solid_fraction = 0.5 + 0.08 * i;
    r.upper_punch_pressure = 2e7 * i * i;
    r.die_wall_pressure = 8e6 * i * i;
    rows.push_back(r);
  }
  write_file_atomic(dir / "curve.csv", curve_csv(rows));
  if (std::system("gnuplot --version >/dev/null 2>&1") != 0) {
    CHECK_FALSE(plot_curve(dir / "curve.csv", dir / "curve.png", &error));
    WARN("gnuplot is not installed: " << error);
    return;
  }
  const bool ok = plot_curve(dir / "curve.csv", dir / "curve.png", &error);
  INFO(error);
  REQUIRE(ok);
  const std::string png = slurp(dir / "curve.png");
  CHECK(png.substr(0, 8) == "\x89PNG\r\n\x1a\n");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path)) files += entry.is_regular_file();
  CHECK(files == 3);  // short.csv, curve.csv, curve.png: no temporary left
}
