#include "ets/protocol/consistent_newton.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <ostream>

#include <Eigen/Core>

#include "ets/mechanics/potential.h"
#include "ets/mechanics/stiffness.h"
#include "ets/protocol/state_update.h"
#include "ets/solve/gmres.h"
#include "ets/solve/sparse_cholesky.h"

namespace ets {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Halvings of a Newton step before the line search gives up: 2^-12 of a step that was at most
// max_step is below the differences' reach.
constexpr int kMaxHalvings = 12;
// Sufficient decrease of ‖F‖ (Armijo on the merit ‖F‖, Dennis & Schnabel §6.3).
constexpr double kArmijo = 1e-4;

// F at positions x, in units of H̄·length² per particle component, with its state.
class ConsistentForces {
 public:
  ConsistentForces(const Bed& bed, const Container& c, const Material& m,
                   const std::vector<double>& Vpl, double length, double floor,
                   ConsistentNewtonSummary& summary)
      : bed_(bed), container_(c), material_(m), Vpl_(Vpl), length_(length),
        scale_(m.hardness * length * length), floor_(floor), summary_(summary) {}

  /// false when a centre leaves the container, a cell is empty or the potential is invalid.
  bool evaluate(const std::vector<Vec3>& x, ParticleState& state, Eigen::VectorXd& F,
                double& residual_ratio) {
    for (const Vec3& p : x)
      if (!container_.contains(p)) return false;
    Bed b = bed_;
    b.x = x;
    const StateUpdateSummary up = update_state(b, container_, material_, Vpl_, state, nullptr);
    ++summary_.state_updates;
    summary_.seconds_tessellation += up.seconds_tessellation;
    summary_.seconds_geometry += up.seconds_radius;
    if (!up.ok) return false;
    const auto t0 = Clock::now();
    PotentialData data{&container_, &bed_.R0, &state.R, &state.P, nullptr, nullptr, nullptr,
                       floor_};
    const PotentialResult r = evaluate_potential(data, x);
    summary_.seconds_geometry += since(t0);
    if (!r.valid) return false;
    F.resize(3 * static_cast<Eigen::Index>(x.size()));
    for (std::size_t i = 0; i < x.size(); ++i) F.segment<3>(3 * i) = r.force[i] / scale_;
    residual_ratio = r.residual_ratio;
    return true;
  }

  /// The frozen Hessian at x with the volume feedback of `state`, in the units of F per
  /// `length`; false where it cannot be formed.
  bool stiffness(const std::vector<Vec3>& x, const ParticleState& state,
                 Eigen::SparseMatrix<double>& K) {
    const auto t0 = Clock::now();
    PotentialData data{&container_, &bed_.R0, &state.R, &state.P, nullptr, &state.Vt,
                       &state.feedback, floor_};
    const StiffnessResult k = stiffness_matrix(data, x);
    summary_.seconds_geometry += since(t0);
    if (!k.valid) return false;
    K = with_isolated_diagonal(k.K * (length_ / scale_));
    return true;
  }

  std::vector<Vec3> moved(const std::vector<Vec3>& x, const Eigen::VectorXd& p, double a) const {
    std::vector<Vec3> y = x;
    for (std::size_t i = 0; i < x.size(); ++i) y[i] += (a * length_) * p.segment<3>(3 * i);
    return y;
  }

 private:
  const Bed& bed_;
  const Container& container_;
  const Material& material_;
  const std::vector<double>& Vpl_;
  double length_, scale_, floor_;
  ConsistentNewtonSummary& summary_;
};

}  // namespace

ConsistentNewtonSummary solve_consistent(Bed& bed, const Container& container,
                                         const Material& material,
                                         const std::vector<double>& Vpl_committed,
                                         ParticleState& state, double length, double force_floor,
                                         const ConsistentNewtonOptions& o) {
  assert(o.target > 0.0 && o.max_steps >= 1 && o.krylov_vectors >= 1 && o.max_step > 0.0 &&
         o.difference_step > 0.0 && o.progress_seconds >= 0.0 && length > 0.0);
  const auto start = Clock::now();
  ConsistentNewtonSummary summary;
  ConsistentForces forces(bed, container, material, Vpl_committed, length, force_floor, summary);
  Eigen::VectorXd F;
  double rr = 0.0;
  if (!forces.evaluate(bed.x, state, F, rr)) {
    summary.message = "no valid state at the start";
    return summary;
  }
  summary.history.push_back(rr);
  SparseCholesky cholesky;
  GmresOptions krylov;
  krylov.max_iterations = o.krylov_vectors;
  krylov.tolerance = o.krylov_tolerance;
  for (;;) {
    summary.residual_ratio = rr;
    if (rr <= o.target) {
      summary.converged = true;
      return summary;
    }
    if (summary.steps >= o.max_steps) {
      summary.message = std::to_string(o.max_steps) + " Newton steps";
      return summary;
    }
    Eigen::SparseMatrix<double> K;
    double shift = 0.0;
    const auto t0 = Clock::now();
    const bool factorised = forces.stiffness(bed.x, state, K) &&
                            cholesky.factorize(K, first_shift(K), shift);
    summary.seconds_factorization += since(t0);
    if (!factorised) {
      summary.message = "the frozen Hessian could not be factorised";
      return summary;
    }
    // J·v = −(F(x + εv) − F(x))/ε, ε scaled so that the largest displacement is difference_step.
    auto apply = [&](const Eigen::VectorXd& v, Eigen::VectorXd& Jv) {
      const double vmax = v.lpNorm<Eigen::Infinity>();
      if (!(vmax > 0.0)) {
        Jv = Eigen::VectorXd::Zero(v.size());
        return true;
      }
      const double eps = o.difference_step / vmax;
      ParticleState probe = state;
      Eigen::VectorXd Fp;
      double unused = 0.0;
      if (!forces.evaluate(forces.moved(bed.x, v, eps), probe, Fp, unused)) return false;
      Jv = -(Fp - F) / eps;
      return true;
    };
    auto precondition = [&](const Eigen::VectorXd& v) {
      const auto t1 = Clock::now();
      Eigen::VectorXd z = cholesky.solve(v);
      summary.seconds_factorization += since(t1);
      return z;
    };
    const GmresResult g = gmres(apply, precondition, F, krylov);
    Eigen::VectorXd p = g.y;
    const double pmax = p.lpNorm<Eigen::Infinity>();
    if (!(pmax > 0.0)) {
      summary.message = "GMRES gave no step";
      return summary;
    }
    // The share of the Newton step taken at α = 1: a capped step predicts only that share
    // of the decrease, and the sufficient-decrease test must ask for no more.
    const double share = std::min(1.0, o.max_step / pmax);
    p *= share;
    const double norm = F.norm();
    bool accepted = false;
    double a = 1.0;
    for (int h = 0; h <= kMaxHalvings && !accepted; ++h, a *= 0.5) {
      ParticleState trial = state;
      Eigen::VectorXd Ft;
      double rt = 0.0;
      const std::vector<Vec3> xt = forces.moved(bed.x, p, a);
      if (forces.evaluate(xt, trial, Ft, rt) && Ft.norm() <= (1.0 - kArmijo * share * a) * norm) {
        bed.x = xt;
        state = std::move(trial);
        F = std::move(Ft);
        rr = rt;
        accepted = true;
      }
    }
    if (!accepted) {
      // `state` is still S(bed.x): the last trial did not replace it.
      summary.message = "no step lowered |F| (GMRES residual " +
                        std::to_string(g.relative_residual) + " in " +
                        std::to_string(g.iterations) + " vectors, Newton step " +
                        std::to_string(pmax) + " R0)";
      return summary;
    }
    ++summary.steps;
    summary.history.push_back(rr);
    const double elapsed = since(start);
    if (o.progress && elapsed > o.progress_seconds)
      *o.progress << "ets:   consistent Newton step " << summary.steps << ": residual ratio " << rr
                  << ", " << g.iterations << " Krylov vectors, " << summary.state_updates
                  << " state updates, " << static_cast<int>(elapsed) << " s" << std::endl;
  }
}

}  // namespace ets
