#pragma once
// The case as read from a TOML file: plain values, enums inside (strings only at the edge).
// Every key, unit, default and range is documented in docs/case-format.md.
#include <cstdint>
#include <string>

#include "ets/geometry/container.h"
#include "ets/mechanics/stiffness.h"
#include "ets/model/material.h"

namespace ets {

enum class Method { Fire, Lbfgs, Newton, Auto };
enum class Stagger { Converged, Lagged };
enum class Control { Displacement, Force };
const char* to_string(Method m);
const char* to_string(Stagger s);
const char* to_string(Control c);

struct ContainerSpec {
  ContainerShape shape = ContainerShape::Cylinder;
  double radius = 0.0;           ///< cylinder: die radius, m
  Vec3 size = Vec3::Zero();      ///< box: [Lx, Ly, Lz], m (walls ±Lx/2, ±Ly/2, z = 0, z = Lz)
  double z_top = 0.0;            ///< cylinder: initial upper punch, m (0: the top of the bed)
};

struct ParticlesSpec {
  // Fill (when `file` is empty):
  int count = 0;                 ///< number of granules
  double diameter_min = 0.0;     ///< m
  double diameter_max = 0.0;     ///< m
  std::uint64_t seed = 1;        ///< RNG seed of the random sequential addition
  double fill_height = 0.0;      ///< height of the RSA region, m (0: chosen for a 0.3 fill)
  int settle_iterations = 20000; ///< the settle's evaluation budget, apart from the passes
  bool level = false;            ///< settle under the upper punch too (a flat top; fill.h)
  // ... or read (absolute path, resolved from the case file's folder):
  std::string file;              ///< CSV with columns x,y,z,R0 (m)
};

struct LoadingSpec {
  Control control = Control::Displacement;
  double target_solid_fraction = 0.0;  ///< displacement control: final D, in (initial D, 1)
  double target_pressure = 0.0;        ///< force control: final upper punch pressure, Pa, > 0
  bool adaptive = false;               ///< adaptive increments between min_step and max_step
  double min_step = 0.0, max_step = 0.0;  ///< D (displacement) or Pa (force)
  int increments = 50;                 ///< >= 1
  Vec3 strain_ratio = Vec3(0, 0, 1);   ///< box only: relative shrink rates of x, y, z
};

/// The default Verlet-list skin, in mean initial radii (docs/numerics.md: measured).
inline constexpr double kDefaultNeighborSkin = 0.3;

struct SolverSpec {
  Method method = Method::Lbfgs;
  double tolerance = 1e-6;             ///< residual ratio, (0, 0.1]
  Stagger stagger = Stagger::Converged;
  double stagger_tol = 1e-6;           ///< largest relative change of P̄ and R in a pass
  int max_passes = 50;                 ///< stagger passes per increment
  int max_iterations = 20000;          ///< per minimisation
  double max_seconds = 0.0;            ///< wall-time bound of the compaction, s (0: none)
  // The skips (issue 4): each can be switched off to measure it; results agree either way.
  /// Skin of the minimisers' Verlet list over the mean initial radius, [0, 1] (0: a neighbour
  /// grid per evaluation).
  double neighbor_skin = kDefaultNeighborSkin;
  bool cap_fast_path = true;           ///< closed-form caps where no contact discs meet
  bool reuse_factorization = true;     ///< keep CHOLMOD's symbolic analysis while the pattern holds
  bool linearised_volumes = false;     ///< skip the cells that cannot matter (state_update.h)
  bool local_cells = true;             ///< cells clipped from the grid, seeded (state_update.h)
  bool cell_topology = true;           ///< local cells rebuilt from their last topology
  bool reuse_preconditioner = true;    ///< consistent Newton keeps its factorised Hessian across steps
  /// The volume feedback in consistent Newton's preconditioner: exact, or bounded on the
  /// contacts' pattern (stiffness.h).
  FeedbackCoupling preconditioner = FeedbackCoupling::exact;
  /// Residual ratio of an updated stagger state below which Newton on the consistent forces
  /// takes over (consistent_newton.h), [0, 1); 0: the stagger alone.
  double consistent_newton = 1e-3;
  /// FIRE steps of the consistent relaxation of a failed loaded stagger
  /// (consistent_relaxation.h), >= 0; 0: off.
  int consistent_relaxation = 5000;
  /// Forcing term of the inexact stagger passes (LoadSteppingOptions::pass_forcing), [0, 1);
  /// 0: every pass to the tolerance.
  double pass_forcing = 0.01;
};

struct OutputSpec {
  std::string dir;                     ///< output directory (relative: from the working dir)
  int vtk_every = 10;                  ///< write particles_NNNN.vtu every N increments (0: final only)
};

struct CaseSpec {
  std::string path;                    ///< the case file as given
  std::string text;                    ///< its text after --set overrides (echoed in summary.json)
  ContainerSpec container;
  ParticlesSpec particles;
  Material material;
  LoadingSpec loading;
  SolverSpec solver;
  OutputSpec output;
};

}  // namespace ets
