// Frenning's linearised cell volumes (linearised_volume.h): the derivative against finite
// differences of exact cells, and the error bound against exact recomputation after real
// displacements, on a poured die bed of the demo's granules squeezed until cells are small.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "ets/geometry/cell.h"
#include "ets/geometry/laguerre.h"
#include "ets/geometry/linearised_volume.h"
#include "ets/io/case_file.h"
#include "ets/protocol/initial_bed.h"
#include "ets/protocol/state_update.h"

using namespace ets;

namespace {

// 150 of the demo's granules poured into a die scaled to keep the demo's aspect ratio, then
// squeezed affinely to 70 % of the bed height (as in test_parallel.cpp).
struct Scene {
  Bed bed;
  Container die;
};

Scene squeezed_die_bed() {
  constexpr int kGranules = 150;
  const double radius = 5.0e-3 * std::cbrt(kGranules / 1000.0);
  const CaseSpec spec = read_case(std::string(ETS_SOURCE_DIR) + "/cases/mcc_die.toml",
                                  {"particles.count=" + std::to_string(kGranules),
                                   "container.radius=" + std::to_string(radius)});
  InitialBed initial = make_initial_bed(spec);
  Scene s{initial.bed, initial.container};
  constexpr double kSqueeze = 0.7;
  s.die.hi.z() *= kSqueeze;
  for (Vec3& p : s.bed.x) p.z() *= kSqueeze;
  return s;
}

std::vector<VolumeReference> references(const Scene& s) {
  LaguerreCells cells = laguerre_cells(s.bed.x, s.bed.R0, s.die);
  std::vector<VolumeReference> refs;
  for (int i = 0; i < s.bed.size(); ++i)
    refs.push_back(volume_reference(
        i, s.bed.x, CellGeometry{cells.volume[i], cells.circumradius[i], std::move(cells.faces[i]),
                     std::move(cells.vertices[i])},
        s.die));
  return refs;
}

bool has_face(const VolumeReference& r, Wall w) {
  return std::any_of(r.cell.faces.begin(), r.cell.faces.end(),
                     [&](const CellFace& f) { return f.id == wall_id(w); });
}

}  // namespace

TEST_CASE("linearised volume: Frenning's derivative matches finite differences of exact cells",
          "[geometry][linearised_volume]") {
  // Central differences of step ε = 1e-4·R0: the truncation error is O(ε²) ≈ 1e-8 relative and
  // the polyhedron's on-plane snapping (1e-12 of the size) adds ≈ 1e-12·R0³/ε = 1e-8·R0², so
  // kDerivative = 1e-6·R0² is a hundred times above both and far below the derivatives
  // themselves (≈ A_f ≈ R0²).
  const Scene s = squeezed_die_bed();
  const std::vector<VolumeReference> refs = references(s);
  const double R0 = s.bed.R0[0];
  const double eps = 1e-4 * R0;
  const double kDerivative = 1e-6 * R0 * R0;

  // A particle on the die wall, one under the upper punch, one with no wall face.
  int die_i = -1, top_i = -1, inner_i = -1;
  for (int i = 0; i < s.bed.size(); ++i) {
    const bool die = has_face(refs[i], Wall::Die), top = has_face(refs[i], Wall::Top),
               bottom = has_face(refs[i], Wall::Bottom);
    if (die && !top && die_i < 0) die_i = i;
    if (top && top_i < 0) top_i = i;
    if (!die && !top && !bottom && inner_i < 0) inner_i = i;
  }
  REQUIRE(die_i >= 0);
  REQUIRE(top_i >= 0);
  REQUIRE(inner_i >= 0);

  auto exact = [&](int i, const std::vector<Vec3>& x, const Container& c) {
    return laguerre_cells(x, s.bed.R0, c).volume[i];
  };
  int checked = 0;
  for (int i : {die_i, top_i, inner_i}) {
    const VolumeReference& ref = refs[i];
    std::vector<int> moved{i};
    for (const CellFace& f : ref.cell.faces)
      if (f.id >= 0) moved.push_back(f.id);
    for (int j : moved)
      for (int a = 0; a < 3; ++a) {
        std::vector<Vec3> plus = s.bed.x, minus = s.bed.x;
        plus[j][a] += eps;
        minus[j][a] -= eps;
        const double fd = (exact(i, plus, s.die) - exact(i, minus, s.die)) / (2 * eps);
        const double lin = (linearise_volume(ref, plus[i], plus, s.die).volume - ref.cell.volume) / eps;
        INFO("particle " << i << ", moving " << j << " along axis " << a);
        CHECK(std::abs(lin - fd) <= kDerivative);
        ++checked;
      }
    // The upper punch.
    Container up = s.die, down = s.die;
    up.hi.z() += eps;
    down.hi.z() -= eps;
    const double fd = (exact(i, s.bed.x, up) - exact(i, s.bed.x, down)) / (2 * eps);
    const double lin = (linearise_volume(ref, s.bed.x[i], s.bed.x, up).volume - ref.cell.volume) / eps;
    INFO("particle " << i << ", moving the upper punch");
    CHECK(std::abs(lin - fd) <= kDerivative);
  }
  CHECK(checked > 3 * 3 * 8);
}

TEST_CASE("linearised volume: exact recomputation after displacements lies within the bound",
          "[geometry][linearised_volume]") {
  // Every particle moves by a random vector of up to `jitter`·R0 per component and the upper
  // punch comes down by jitter·R0: each cell's reference faces shift relative to it by about
  // 2·jitter·R0. The claim: |V_exact − V_lin| <= bound + unseen-plane bound, wherever the
  // shift is within kMaxRelativeShift (elsewhere the state update recomputes the cell).
  const Scene s = squeezed_die_bed();
  const std::vector<VolumeReference> refs = references(s);
  const double R0 = s.bed.R0[0];
  for (double jitter : {0.003, 0.01, 0.02}) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-jitter * R0, jitter * R0);
    std::vector<Vec3> x = s.bed.x;
    for (Vec3& p : x) p += Vec3(u(rng), u(rng), u(rng));
    Container die = s.die;
    die.hi.z() -= jitter * R0;
    const LaguerreCells cells = laguerre_cells(x, s.bed.R0, die);
    int within = 0, violated = 0, rho_violated = 0, appeared = 0;
    std::vector<double> ratio;
    double worst_error = 0.0;
    for (int i = 0; i < s.bed.size(); ++i) {
      const LinearisedVolume lin = linearise_volume(refs[i], x[i], x, die);
      if (lin.max_shift > kMaxRelativeShift * s.bed.R0[i]) continue;
      ++within;
      std::vector<ClipPlane> planes;
      for (int j = 0; j < s.bed.size(); ++j)
        if (j != i) planes.push_back(radical_plane(x[i], s.bed.R0[i], x[j], s.bed.R0[j], j));
      die.wall_planes(x[i], lin.circumradius, planes);
      const double bound = lin.bound + unseen_plane_bound(refs[i], lin, planes);
      const double error = std::abs(cells.volume[i] - lin.volume);
      // A face that the reference lacks: the unseen-plane part of the bound has work to do.
      appeared += std::any_of(cells.faces[i].begin(), cells.faces[i].end(), [&](const CellFace& f) {
        return std::none_of(refs[i].cell.faces.begin(), refs[i].cell.faces.end(),
                            [&](const CellFace& g) { return g.id == f.id; });
      });
      violated += !(error <= bound);
      rho_violated += !(cells.circumradius[i] <= lin.circumradius);
      worst_error = std::max(worst_error, error / cells.volume[i]);
      if (error > 0.0) ratio.push_back(bound / error);
    }
    std::sort(ratio.begin(), ratio.end());
    const double median = ratio.empty() ? 0.0 : ratio[ratio.size() / 2];
    WARN("jitter " << jitter << " R0: " << within << " of " << s.bed.size()
                   << " cells within the shift limit (" << appeared
                   << " with a new face), worst |V - V_lin|/V " << worst_error
                   << ", median bound/error " << median);
    CHECK(within > s.bed.size() / 2);
    if (jitter >= 0.01) CHECK(appeared > 0);
    CHECK(violated == 0);
    CHECK(rho_violated == 0);
    // A conservative estimate (numerics.md): random shifts partly cancel in the second-order
    // term, which the bound adds up in magnitude; it measured 1500–5000× the error. Looser than
    // 1e4× would make the skip recompute cells it need not.
    CHECK(median >= 1.0);
    CHECK(median < 1e4);
  }
}
