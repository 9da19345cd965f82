#include "ets/protocol/consistent_newton.h"

#include <cassert>
#include <chrono>
#include <limits>
#include <ostream>
#include <string>

#include <Eigen/Core>

#include "ets/mechanics/potential.h"
#include "ets/mechanics/stiffness.h"
#include "ets/number_text.h"
#include "ets/protocol/consistent_forces.h"
#include "ets/solve/sparse_cholesky.h"

namespace ets {
namespace {

using Clock = std::chrono::steady_clock;
// A solve that does not converge still returns its best point when that is this much better
// than the start.
constexpr double kImproved = 0.1;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Newton–Krylov's view of F (consistent_forces.h). Keeps S of the last checked point (the
// current one) for the R guesses of the next updates and for the preconditioner.
class NewtonProblem {
 public:
  NewtonProblem(ScaledConsistentForces& forces, const ParticleState& start, double target,
                FeedbackCoupling coupling, ConsistentNewtonSummary& summary)
      : forces_(forces), target_(target), coupling_(coupling), current_(start), trial_(start),
        summary_(summary) {}

  NewtonKrylovProblem problem() {
    NewtonKrylovProblem p;
    p.residual = [this](const Eigen::VectorXd& z, Eigen::VectorXd& F) {
      trial_ = current_;
      return forces_.evaluate(z, trial_, F, trial_rr_);
    };
    p.check = [this](const Eigen::VectorXd& z, const Eigen::VectorXd&) {
      current_ = trial_;
      rr_ = trial_rr_;
      summary_.history.push_back(rr_);
      if (rr_ < best_rr_) {
        best_rr_ = rr_;
        best_z_ = z;
        best_ = current_;
      }
      return rr_ <= target_;
    };
    p.prepare = [this](const Eigen::VectorXd& z) { return factorise(z); };
    p.precondition = [this](const Eigen::VectorXd& v) {
      const auto t0 = Clock::now();
      Eigen::VectorXd y = cholesky_.solve(v);
      summary_.seconds_factorization += since(t0);
      return y;
    };
    return p;
  }

  const ParticleState& state() const { return current_; }  ///< S of the last checked point
  double residual_ratio() const { return rr_; }
  /// The checked point of lowest residual ratio (the start included), its S and ratio.
  const Eigen::VectorXd& best_z() const { return best_z_; }
  const ParticleState& best_state() const { return best_; }
  double best_residual_ratio() const { return best_rr_; }

 private:
  // The frozen Hessian at the current point with the volume feedback of its state (coupled
  // as coupling_ says), in the units of F per unit of z, factorised.
  bool factorise(const Eigen::VectorXd& z) {
    const auto t0 = Clock::now();
    const std::vector<Vec3> x = forces_.positions(z);
    PotentialData data{&forces_.container(), &forces_.bed().R0, &current_.R, &current_.P,
                       nullptr, &current_.Vt, &current_.feedback, forces_.force_floor()};
    const StiffnessResult k = stiffness_matrix(data, x, coupling_);
    bool ok = k.valid;
    if (ok) {
      const Eigen::SparseMatrix<double> K =
          with_isolated_diagonal(k.K * (forces_.length() / forces_.force_scale()));
      double shift = 0.0;
      ok = cholesky_.factorize(K, first_shift(K), shift);
    }
    summary_.seconds_factorization += since(t0);
    return ok;
  }

  ScaledConsistentForces& forces_;
  double target_;
  FeedbackCoupling coupling_;
  ParticleState current_, trial_, best_;
  double trial_rr_ = 0.0, rr_ = 0.0;
  double best_rr_ = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_z_;
  SparseCholesky cholesky_;
  ConsistentNewtonSummary& summary_;
};

}  // namespace

ConsistentNewtonSummary solve_consistent(Bed& bed, const Container& container,
                                         const Material& material,
                                         const std::vector<double>& Vpl_committed,
                                         ParticleState& state, double length, double force_floor,
                                         const ConsistentNewtonOptions& o) {
  assert(o.target > 0.0 && o.progress_seconds >= 0.0 && o.max_seconds >= 0.0 && length > 0.0);
  const auto start = Clock::now();
  ConsistentNewtonSummary summary;
  ScaledConsistentForces forces(bed, container, material, Vpl_committed, length, force_floor,
                                o.local_cells, o.cell_topology);
  NewtonProblem newton_problem(forces, state, o.target, o.preconditioner, summary);
  NewtonKrylovProblem problem = newton_problem.problem();
  problem.on_step = [&](int step, int vectors, double krylov_residual) {
    const double elapsed = since(start);
    if (o.progress && elapsed > o.progress_seconds)
      *o.progress << "ets:   consistent Newton step " << step << ": residual ratio "
                  << newton_problem.residual_ratio() << ", " << vectors
                  << " Krylov vectors (relative residual " << krylov_residual << "), "
                  << forces.state_updates() << " state updates, " << static_cast<int>(elapsed)
                  << " s" << std::endl;
  };
  bool timed_out = false;
  if (o.max_seconds > 0.0)
    problem.stop = [&] { return timed_out = since(start) > o.max_seconds; };
  Eigen::VectorXd z = forces.scaled(bed.x);
  const NewtonKrylovResult r = newton_krylov(problem, z, o.newton);
  summary.steps = r.steps;
  summary.factorizations = r.preparations;
  summary.state_updates = forces.state_updates();
  summary.tessellations = forces.tessellations();
  summary.cells_rebuilt = forces.cells_rebuilt();
  summary.seconds_tessellation = forces.seconds_tessellation();
  summary.seconds_geometry = forces.seconds_geometry();
  summary.residual_ratio =
      summary.history.empty() ? std::numeric_limits<double>::infinity() : summary.history.front();
  if (!r.converged) {
    summary.message = timed_out ? "time limit of " + format_g(o.max_seconds) +
                                      " s reached before step " + std::to_string(r.steps + 1)
                                : r.message;
    // Steps that lowered the residual ratio tenfold are not thrown away (the demo's wall: from
    // 9.8e-4 to 7.0e-7 in the 8 steps, against the target 5e-7).
    if (newton_problem.best_residual_ratio() <= kImproved * summary.residual_ratio) {
      bed.x = forces.positions(newton_problem.best_z());
      state = newton_problem.best_state();
      summary.residual_ratio = newton_problem.best_residual_ratio();
      summary.improved = true;
    }
    return summary;
  }
  bed.x = forces.positions(z);
  state = newton_problem.state();
  summary.residual_ratio = newton_problem.residual_ratio();
  summary.converged = true;
  return summary;
}

}  // namespace ets
