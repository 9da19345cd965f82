#include "ets/protocol/consistent_newton.h"

#include <cassert>
#include <chrono>
#include <limits>
#include <ostream>

#include <Eigen/Core>

#include "ets/mechanics/potential.h"
#include "ets/mechanics/stiffness.h"
#include "ets/protocol/consistent_forces.h"
#include "ets/solve/sparse_cholesky.h"

namespace ets {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// F(z) = f(x; S(x)) with x = length·z, in units of H̄·length² per component. Keeps S of the
// last checked point (the current one) for the R guesses of the next updates and for the
// preconditioner.
class NewtonProblem {
 public:
  NewtonProblem(const Bed& bed, const Container& c, const Material& m,
                const std::vector<double>& Vpl, const ParticleState& start, double length,
                double floor, double target, ConsistentNewtonSummary& summary)
      : bed_(bed), container_(c), material_(m), Vpl_(Vpl), length_(length),
        scale_(m.hardness * length * length), floor_(floor), target_(target),
        current_(start), trial_(start), summary_(summary) {}

  NewtonKrylovProblem problem() {
    NewtonKrylovProblem p;
    p.residual = [this](const Eigen::VectorXd& z, Eigen::VectorXd& F) {
      trial_ = current_;
      return evaluate(z, trial_, F, trial_rr_);
    };
    p.check = [this](const Eigen::VectorXd&, const Eigen::VectorXd&) {
      current_ = trial_;
      rr_ = trial_rr_;
      summary_.history.push_back(rr_);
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

  Eigen::VectorXd scaled(const std::vector<Vec3>& x) const {
    Eigen::VectorXd z(3 * x.size());
    for (std::size_t i = 0; i < x.size(); ++i) z.segment<3>(3 * i) = x[i] / length_;
    return z;
  }
  std::vector<Vec3> positions(const Eigen::VectorXd& z) const {
    std::vector<Vec3> x(bed_.x.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = length_ * z.segment<3>(3 * i);
    return x;
  }
  const ParticleState& state() const { return current_; }  ///< S of the last checked point
  double residual_ratio() const { return rr_; }

 private:
  // false when a centre leaves the container, a cell is empty or the potential is invalid.
  bool evaluate(const Eigen::VectorXd& z, ParticleState& state, Eigen::VectorXd& F,
                double& residual_ratio) {
    const ConsistentForces c =
        consistent_forces(bed_, positions(z), container_, material_, Vpl_, floor_, state);
    summary_.state_updates += c.updated;
    summary_.seconds_tessellation += c.seconds_tessellation;
    summary_.seconds_geometry += c.seconds_geometry;
    if (!c.valid) return false;
    F.resize(3 * static_cast<Eigen::Index>(bed_.x.size()));
    for (std::size_t i = 0; i < bed_.x.size(); ++i) F.segment<3>(3 * i) = c.potential.force[i] / scale_;
    residual_ratio = c.potential.residual_ratio;
    return true;
  }

  // The frozen Hessian at the current point with the volume feedback of its state, in the
  // units of F per unit of z, factorised.
  bool factorise(const Eigen::VectorXd& z) {
    const auto t0 = Clock::now();
    const std::vector<Vec3> x = positions(z);
    PotentialData data{&container_, &bed_.R0, &current_.R, &current_.P, nullptr, &current_.Vt,
                       &current_.feedback, floor_};
    const StiffnessResult k = stiffness_matrix(data, x);
    bool ok = k.valid;
    if (ok) {
      const Eigen::SparseMatrix<double> K = with_isolated_diagonal(k.K * (length_ / scale_));
      double shift = 0.0;
      ok = cholesky_.factorize(K, first_shift(K), shift);
    }
    summary_.seconds_factorization += since(t0);
    return ok;
  }

  const Bed& bed_;
  const Container& container_;
  const Material& material_;
  const std::vector<double>& Vpl_;
  double length_, scale_, floor_, target_;
  ParticleState current_, trial_;
  double trial_rr_ = 0.0, rr_ = 0.0;
  SparseCholesky cholesky_;
  ConsistentNewtonSummary& summary_;
};

}  // namespace

ConsistentNewtonSummary solve_consistent(Bed& bed, const Container& container,
                                         const Material& material,
                                         const std::vector<double>& Vpl_committed,
                                         ParticleState& state, double length, double force_floor,
                                         const ConsistentNewtonOptions& o) {
  assert(o.target > 0.0 && o.progress_seconds >= 0.0 && length > 0.0);
  const auto start = Clock::now();
  ConsistentNewtonSummary summary;
  NewtonProblem newton_problem(bed, container, material, Vpl_committed, state, length,
                               force_floor, o.target, summary);
  NewtonKrylovProblem problem = newton_problem.problem();
  problem.on_step = [&](int step, int vectors, double krylov_residual) {
    const double elapsed = since(start);
    if (o.progress && elapsed > o.progress_seconds)
      *o.progress << "ets:   consistent Newton step " << step << ": residual ratio "
                  << newton_problem.residual_ratio() << ", " << vectors << " Krylov vectors (relative residual "
                  << krylov_residual << "), " << summary.state_updates << " state updates, "
                  << static_cast<int>(elapsed) << " s" << std::endl;
  };
  Eigen::VectorXd z = newton_problem.scaled(bed.x);
  const NewtonKrylovResult r = newton_krylov(problem, z, o.newton);
  summary.steps = r.steps;
  summary.residual_ratio =
      summary.history.empty() ? std::numeric_limits<double>::infinity() : summary.history.front();
  if (!r.converged) {
    summary.message = r.message;
    return summary;
  }
  bed.x = newton_problem.positions(z);
  state = newton_problem.state();
  summary.residual_ratio = newton_problem.residual_ratio();
  summary.converged = true;
  return summary;
}

}  // namespace ets
