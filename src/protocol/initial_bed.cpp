#include "ets/protocol/initial_bed.h"

#include <algorithm>
#include <sstream>
#include <utility>

#include "ets/error.h"
#include "ets/io/results.h"
#include "ets/protocol/state_update.h"
#include "ets/solve/make_minimizer.h"

namespace ets {
namespace {

// Residual ratio of the settled bed. A poured bed needs balance, not precision: its forces are
// the weights, ~1e-7 of the compaction forces, so any error is wiped out by the first
// increment, which is solved to the case tolerance.
constexpr double kSettleTolerance = 1e-3;

}  // namespace

Container initial_container(const ContainerSpec& spec, double z_top) {
  if (spec.shape == ContainerShape::Cylinder) return Container::cylinder(spec.radius, 0.0, z_top);
  const Vec3& L = spec.size;
  return Container::box(Vec3(-0.5 * L.x(), -0.5 * L.y(), 0.0), Vec3(0.5 * L.x(), 0.5 * L.y(), L.z()));
}

InitialBed make_initial_bed(const CaseSpec& spec, std::ostream* progress) {
  InitialBed out;
  if (spec.particles.file.empty()) {
    FillOptions o;
    o.count = spec.particles.count;
    o.diameter_min = spec.particles.diameter_min;
    o.neighbor_skin = spec.solver.neighbor_skin;
    o.diameter_max = spec.particles.diameter_max;
    o.seed = spec.particles.seed;
    o.height = spec.particles.fill_height;
    o.level = spec.particles.level;
    o.progress = progress;
    // Settling starts without contacts, where Newton's quadratic model is empty (Π is linear
    // in a falling particle's height): Newton and auto settle with L-BFGS.
    const Method method = spec.solver.method == Method::Fire ? Method::Fire : Method::Lbfgs;
    // Its own budget: the poured bed does not depend on the passes' solver.max_iterations.
    const auto settle = make_minimizer(method, kSettleTolerance, spec.particles.settle_iterations);
    out.container = initial_container(spec.container, spec.container.size.z());
    out.fill = fill_bed(o, spec.material, *settle, out.container, out.bed);
    out.may_start_loaded = o.level;
    if (spec.container.z_top > 0.0) out.container.hi.z() = spec.container.z_top;
    return out;
  }

  ParticleTable table = read_particles_csv(spec.particles.file);
  out.bed = std::move(table.bed);
  if (table.state.size() == out.bed.size()) {
    // V0 written with 17 digits reads back within a few ulps of initial_volume(R0): such a
    // value is V0 exactly, so that a poured bed's file starts bit for bit as its fill did.
    constexpr double kReadBack = 1e-12;
    std::vector<double> Vpl = std::move(table.state.Vpl);
    for (int i = 0; i < out.bed.size(); ++i) {
      const double V0 = initial_volume(out.bed.R0[i]);
      if (!(Vpl[i] > 0.0 && Vpl[i] <= V0 * (1.0 + kReadBack))) {
        std::ostringstream v;
        v.precision(17);
        v << Vpl[i];
        throw InputError(spec.particles.file, "line " + std::to_string(table.line[i]) + ", column V_pl", v.str(),
                         "must be in (0, V0] with V0 = 4/3 pi R0^3 (m^3)");
      }
      if (Vpl[i] >= V0 * (1.0 - kReadBack)) Vpl[i] = V0;
    }
    out.Vpl = std::move(Vpl);
    out.may_start_loaded = true;
  }
  const double z_top = spec.container.shape == ContainerShape::Box
                           ? spec.container.size.z()
                           : (spec.container.z_top > 0.0 ? spec.container.z_top : top_of(out.bed));
  out.container = initial_container(spec.container, z_top);
  for (int i = 0; i < out.bed.size(); ++i) {
    if (out.container.contains(out.bed.x[i])) continue;
    std::ostringstream v;
    v << "(" << out.bed.x[i].x() << ", " << out.bed.x[i].y() << ", " << out.bed.x[i].z() << ")";
    throw InputError(spec.particles.file, "line " + std::to_string(table.line[i]) + ", columns x,y,z", v.str(),
                     "the centre must lie inside the container");
  }
  return out;
}

}  // namespace ets
