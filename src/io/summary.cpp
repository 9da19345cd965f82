#include "ets/io/summary.h"

#include "ets/io/json.h"

namespace ets {

std::string summary_json(const RunSummary& s) {
  JsonWriter w;
  w.begin_object();
  w.key("status").value(s.status);
  w.key("message").value(s.message);

  const Container& c = s.container;
  w.key("container").begin_object();
  if (c.shape == ContainerShape::Cylinder) {
    w.key("shape").value("cylinder");
    w.key("radius").value(c.radius);
    w.key("z_bottom").value(c.lo.z());
    w.key("z_top").value(c.hi.z());
  } else {
    w.key("shape").value("box");
    const char* axes[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k)
      w.key(axes[k]).begin_array().value(c.lo[k]).value(c.hi[k]).end_array();
  }
  w.end_object();

  const Material& m = s.material;
  w.key("material").begin_object();
  w.key("hardness").value(m.hardness);
  w.key("bulk_modulus").value(m.bulk_modulus);
  w.key("alpha").value(m.alpha);
  w.key("beta").value(m.beta);
  w.key("porosity").value(m.porosity);
  w.key("densification").value(m.densification);
  w.end_object();

  w.key("final");
  if (s.has_final) {
    const CurveRow& f = s.final;
    w.begin_object();
    w.key("solid_fraction").value(f.solid_fraction);
    w.key("granule_fraction").value(f.granule_fraction);
    w.key("upper_punch_pressure").value(f.upper_punch_pressure);
    w.key("lower_punch_pressure").value(f.lower_punch_pressure);
    w.key("die_wall_pressure").value(f.die_wall_pressure);
    w.key("residual_ratio").value(f.residual_ratio);
    w.key("stagger_change").value(f.stagger_change);
    w.key("increment").value(f.increment);
    w.end_object();
  } else {
    w.null();
  }

  w.key("increments").begin_object();
  w.key("done").value(s.increments_done);
  w.key("rejected").value(s.increments_rejected);
  w.key("polished_passes").value(s.polished_passes);
  w.key("consistent_newton_runs").value(s.consistent_newton_runs);
  w.key("consistent_newton_converged").value(s.consistent_newton_converged);
  w.key("consistent_newton_improved").value(s.consistent_newton_improved);
  w.key("consistent_newton_steps").value(s.consistent_newton_steps);
  w.key("consistent_newton_factorizations").value(s.consistent_newton_factorizations);
  w.key("consistent_relaxations").value(s.consistent_relaxations);
  w.key("consistent_relaxations_converged").value(s.consistent_relaxations_converged);
  w.key("consistent_relaxation_steps").value(s.consistent_relaxation_steps);
  w.key("fallback_passes").value(s.fallback_passes);
  w.end_object();
  w.key("particles").value(s.particles);

  w.key("solver").begin_object();
  w.key("method").value(s.method);
  w.key("tolerance").value(s.tolerance);
  w.key("stagger").value(s.stagger);
  w.key("evaluations").value(s.evaluations);
  w.key("hessians").value(s.hessians);
  w.key("neighbor_builds").value(s.neighbor_builds);
  w.key("symbolic_analyses").value(s.symbolic_analyses);
  w.key("cells_skipped").value(s.cells_skipped);
  w.key("cells_exact").value(s.cells_exact);
  w.key("tessellations").value(s.tessellations);
  w.key("local_updates").value(s.local_updates);
  w.key("cells_rebuilt").value(s.cells_rebuilt);
  w.end_object();

  w.key("seconds").begin_object();
  w.key("total").value(s.seconds.total);
  w.key("fill").value(s.seconds.fill);
  w.key("tessellation").value(s.seconds.tessellation);
  w.key("geometry").value(s.seconds.geometry);
  w.key("minimisation").value(s.seconds.minimisation);
  w.key("factorization").value(s.seconds.factorization);
  w.key("output").value(s.seconds.output);
  w.end_object();

  w.key("case").begin_object();
  w.key("path").value(s.case_path);
  w.key("text").value(s.case_text);
  w.end_object();

  w.end_object();
  return w.str();
}

}  // namespace ets
