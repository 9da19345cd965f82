#include "ets/protocol/load_stepping.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

#include "ets/error.h"
#include "ets/mechanics/equilibrium_objective.h"
#include "ets/mechanics/potential.h"
#include "ets/protocol/consistent_newton.h"
#include "ets/protocol/consistent_relaxation.h"
#include "ets/protocol/state_update.h"
#include "ets/protocol/warm_start.h"
#include "ets/solve/deadline_objective.h"
#include "ets/solve/progress_objective.h"

namespace ets {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// The wall positions as a function of the load parameter λ in [0, 1]: the upper punch (or the
// box walls, by strain_ratio) moves linearly from the initial container to the one at the
// target solid fraction.
class Schedule {
 public:
  Schedule(const Container& initial, double solid_volume, const LoadSteppingOptions& o)
      : initial_(initial), strain_(o.strain_ratio) {
    const double target_volume = solid_volume / o.target_solid_fraction;
    if (initial.shape == ContainerShape::Cylinder) {
      z_target_ = initial.lo.z() + target_volume / initial.punch_area();
      return;
    }
    // Box: volume(s) = Π_a L_a (1 − e_a s) decreases in s on [0, 1/max e); bisect for s.
    const double s_max = 1.0 / strain_.maxCoeff();
    double lo = 0.0, hi = s_max;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (box_at(mid).volume() > target_volume ? lo : hi) = mid;
    }
    s_target_ = 0.5 * (lo + hi);
  }

  Container at(double lambda) const {
    if (initial_.shape == ContainerShape::Cylinder) {
      Container c = initial_;
      c.hi.z() = initial_.hi.z() + lambda * (z_target_ - initial_.hi.z());
      return c;
    }
    return box_at(lambda * s_target_);
  }

 private:
  Container box_at(double s) const {
    const Vec3 L0 = initial_.hi - initial_.lo;
    const Vec3 L = L0.cwiseProduct(Vec3::Ones() - s * strain_);
    return Container::box(Vec3(-0.5 * L.x(), -0.5 * L.y(), 0.0), Vec3(0.5 * L.x(), 0.5 * L.y(), L.z()));
  }

  Container initial_;
  Vec3 strain_;
  double z_target_ = 0.0, s_target_ = 0.0;
};

// Maps positions affinely from one container to the next: the uniform-strain predictor.
void predict(std::vector<Vec3>& x, const Container& from, const Container& to) {
  for (Vec3& p : x) {
    if (from.shape == ContainerShape::Cylinder) {
      p.z() = to.lo.z() + (p.z() - from.lo.z()) * (to.hi.z() - to.lo.z()) / (from.hi.z() - from.lo.z());
      continue;
    }
    for (int a = 0; a < 3; ++a) {
      const double c0 = 0.5 * (from.lo[a] + from.hi[a]), c1 = 0.5 * (to.lo[a] + to.hi[a]);
      p[a] = c1 + (p[a] - c0) * (to.hi[a] - to.lo[a]) / (from.hi[a] - from.lo[a]);
    }
  }
}

struct Totals {
  double V0 = 0.0, Vtrue = 0.0, mean_R0 = 0.0;
};

// Fills the measured columns of `row` (the counts are the caller's).
void measure(const Container& c, const Totals& totals, const PotentialResult& r, CurveRow& row) {
  row.punch_position = c.hi.z();
  row.solid_fraction = totals.Vtrue / c.volume();
  row.granule_fraction = totals.V0 / c.volume();
  const auto& w = r.wall_force;
  row.upper_punch_pressure = w[static_cast<int>(Wall::Top)] / c.punch_area();
  row.lower_punch_pressure = w[static_cast<int>(Wall::Bottom)] / c.punch_area();
  const double side = c.shape == ContainerShape::Cylinder
                          ? w[static_cast<int>(Wall::Die)]
                          : w[static_cast<int>(Wall::XLow)] + w[static_cast<int>(Wall::XHigh)] +
                                w[static_cast<int>(Wall::YLow)] + w[static_cast<int>(Wall::YHigh)];
  row.die_wall_pressure = side / c.side_wall_area();
  row.residual_ratio = r.residual_ratio;
}

struct Attempt {
  bool ok = false;
  bool timed_out = false;  // max_seconds ran out: stop, do not cut back
  std::string message;
  CurveRow row;  // measurements plus the pass counts of this attempt
};

// Anderson acceleration of the stagger (Anderson 1965; Walker & Ni 2011), the multi-secant
// quasi-Newton update that partitioned fluid-structure codes use for the same kind of
// coupling (IQN-ILS). The plain iteration (state ← update) diverges where R responds to the
// positions more stiffly than the frozen-R contacts do: by a factor R·ΣS/(h·A_free), which
// exceeds 2 once the caps cover a fair part of the sphere and grows without bound near
// filling; a period-2 cycle of R is the first sign. Acceleration changes the iterates, never
// the fixed point; a converged increment stores the unaccelerated, consistent state.
class StaggerAcceleration {
 public:
  /// `frozen` was the state of the pass, `updated` what the state update made of its result;
  /// on return `updated` holds the state for the next pass.
  void apply(const ParticleState& frozen, ParticleState& updated) {
    const Eigen::VectorXd s = pack(frozen), g = pack(updated);
    const Eigen::VectorXd f = g - s;
    if (!history_f_.empty() && history_f_.back().size() != f.size()) reset();
    // Safeguard: when the last accelerated state made the change grow, the secant model is
    // wrong (contacts changed, a cell filled): restart from the plain update.
    if (last_f_.size() == f.size() && f.lpNorm<Eigen::Infinity>() > last_f_.lpNorm<Eigen::Infinity>()) {
      reset();
      last_f_ = f;
      last_g_ = g;
      limit(frozen, updated);
      return;
    }
    if (last_f_.size() == f.size()) {
      history_f_.push_back(f - last_f_);
      history_g_.push_back(g - last_g_);
      if (static_cast<int>(history_f_.size()) > kDepth) {
        history_f_.erase(history_f_.begin());
        history_g_.erase(history_g_.begin());
      }
    }
    last_f_ = f;
    last_g_ = g;
    if (history_f_.empty()) {
      limit(frozen, updated);
      return;
    }
    const int m = static_cast<int>(history_f_.size());
    Eigen::MatrixXd dF(f.size(), m), dG(f.size(), m);
    for (int j = 0; j < m; ++j) {
      dF.col(j) = history_f_[j];
      dG.col(j) = history_g_[j];
    }
    const Eigen::VectorXd gamma = dF.colPivHouseholderQr().solve(f);
    const Eigen::VectorXd next = g - dG * gamma;
    if (!next.allFinite()) {  // plain update
      reset();
      limit(frozen, updated);
      return;
    }
    unpack(next, updated);
    limit(frozen, updated);
  }

 private:
  static constexpr int kDepth = 6;  // secant pairs kept
  static constexpr double kMaxStep = 0.02;  // relative change of R, P̄ per pass

  // The variables are log R and log P̄: a difference is a relative change, as in the stagger
  // test, so that R (m) and P̄ (Pa) weigh alike in the least squares, and R, P̄ stay > 0.
  static Eigen::VectorXd pack(const ParticleState& st) {
    const int n = st.size();
    Eigen::VectorXd v(2 * n);
    for (int i = 0; i < n; ++i) {
      v[i] = std::log(st.R[i]);
      v[n + i] = std::log(st.P[i]);
    }
    return v;
  }
  void unpack(const Eigen::VectorXd& v, ParticleState& st) const {
    const int n = st.size();
    for (int i = 0; i < n; ++i) {
      st.R[i] = std::exp(v[i]);
      st.P[i] = std::exp(v[n + i]);
    }
  }
  // Caps each particle's relative change of R and P̄ in one pass, so that a particle whose
  // update jumps (a near-filled cell: R leaps to the circumradius) moves a little and its
  // positions stay in the same basin, instead of hopping between two configurations.
  static void limit(const ParticleState& frozen, ParticleState& next) {
    for (int i = 0; i < frozen.size(); ++i) {
      next.R[i] = std::clamp(next.R[i], frozen.R[i] * (1.0 - kMaxStep), frozen.R[i] * (1.0 + kMaxStep));
      next.P[i] = std::clamp(next.P[i], frozen.P[i] * (1.0 - kMaxStep), frozen.P[i] * (1.0 + kMaxStep));
    }
  }
  void reset() {
    history_f_.clear();
    history_g_.clear();
    last_f_.resize(0);
  }

  std::vector<Eigen::VectorXd> history_f_, history_g_;
  Eigen::VectorXd last_f_, last_g_;
};

// One load step at fixed walls: stagger passes of minimise → update until consistent.
class IncrementSolver {
 public:
  IncrementSolver(const Material& m, const Minimizer& minimizer, const Minimizer* polish,
                  const LoadSteppingOptions& o, const Totals& totals, CompactionSummary& summary)
      : material_(m), minimizer_(minimizer), polish_(polish), options_(o), totals_(totals),
        summary_(summary), start_(Clock::now()),
        deadline_(deadline_after(start_, o.max_seconds)) {}

  /// `loaded`: the bed carried load at the last converged increment. The volume feedback
  /// (potential.h) is used only then, and only by the converged stagger: in a loose bed at
  /// first contact it stiffens particles that are about to lose their contacts, and L-BFGS
  /// stalls on it.
  /// `punch_force` > 0: force control, the top of `container` is solved for (and returned).
  Attempt solve(Bed& bed, Container& container, ParticleState& state,
                const std::vector<double>& Vpl_committed, bool loaded, double punch_force) {
    Attempt a;
    // A loose bed is not mapped to the new walls: a step larger than the gap between a wall and
    // a centre leaves that centre outside, where the potential does not exist.
    if (const int i = container.first_outside(bed.x); i >= 0) {
      a.message = "particle " + std::to_string(i) +
                  " is outside the container its walls moved to (a step larger than the gap "
                  "between the wall and its centre)";
      return a;
    }
    // The converged stagger starts from the state of the predicted positions (R and P̄ of the
    // new cells), which only changes its iterates. The lagged one is §7 to the letter: its one
    // pass has the state of the last increment's update, and one update follows.
    const bool lagged = options_.stagger == Stagger::Lagged;
    if (!lagged) {
      const StateUpdateSummary first = update(bed, container, Vpl_committed, state);
      if (!first.ok) {
        a.message = "state update: " + first.message;
        return a;
      }
    }
    // The volume feedback vanishes only at a fixed point of the stagger, which a lagged
    // increment never reaches: there it would change the minimiser, so its pass is Π alone.
    const bool feedback = loaded && !lagged;
    StaggerAcceleration acceleration;
    // One Verlet list for the passes of the attempt: between passes only the radii change.
    std::optional<NeighborList> neighbors;
    if (options_.neighbor_skin > 0.0) neighbors.emplace(options_.neighbor_skin * totals_.mean_R0);
    NeighborList* const list = neighbors ? &*neighbors : nullptr;
    double best_change = std::numeric_limits<double>::infinity();
    int best_pass = 0;
    // The residual ratio a consistent Newton solve last started from without converging.
    double newton_failed_from = std::numeric_limits<double>::infinity();
    // The pass after a converged Newton solve only checks it (it starts converged): it runs
    // even past the time limit, so that a solution found at the limit is not thrown away.
    bool checking = false;
    // Once per attempt, where the stagger of a loaded bed under displacement control fails (its
    // minimiser, or its convergence): the relaxation of the consistent forces from where the
    // stagger stopped. Converged, the next pass and update check it as after consistent Newton.
    // It starts from the updated state of lowest residual ratio in the attempt: the
    // prediction's, each pass's, and where a failed minimiser stopped. Where the stagger
    // diverges its last state can be far worse (measured: 6.3 against 0.04), and so can a failed
    // first pass's end (the demo's increment 43: 94.5 against 0.68 at the prediction), or
    // better (test_densification_wall's bed with passes of two evaluations: 0.16 against 0.30).
    // Not for a lagged increment, whose answer is its one pass: a failed pass is cut back.
    const bool may_relax =
        options_.consistent_relaxation > 0 && loaded && !lagged && punch_force == 0.0;
    bool relaxed = false;
    struct Lowest {
      double residual_ratio = std::numeric_limits<double>::infinity();
      std::vector<Vec3> x;
      ParticleState state;
      std::string from;
    } lowest;
    auto consider = [&](const ParticleState& s, std::string from) {
      const PotentialResult r = evaluate_updated(bed, container, s);
      if (r.valid && r.residual_ratio < lowest.residual_ratio)
        lowest = {r.residual_ratio, bed.x, s, std::move(from)};
    };
    if (may_relax) consider(state, "the prediction");
    // `moved`: bed.x is where the failed minimiser of `pass` stopped, not yet updated.
    auto rescue = [&](int pass, bool moved) {
      if (relaxed || !may_relax) return false;
      relaxed = true;
      if (moved && container.first_outside(bed.x) < 0) {
        ParticleState at_end = state;
        if (update(bed, container, Vpl_committed, at_end).ok)
          consider(at_end, "where pass " + std::to_string(pass) + "'s minimiser stopped");
      }
      std::string start = "where pass " + std::to_string(pass) + " ended";
      if (lowest.x.size() == bed.x.size()) {
        bed.x = lowest.x;
        state = lowest.state;
        start = lowest.from;
      }
      if (!relax(bed, container, Vpl_committed, state, pass, start)) {
        if (options_.max_seconds > 0.0 && seconds_since(start_) > options_.max_seconds) {
          a.timed_out = true;
          a.message = "time limit of " + fmt(options_.max_seconds) +
                      " s reached in the consistent relaxation of pass " + std::to_string(pass);
        }
        return false;
      }
      acceleration = StaggerAcceleration();
      checking = true;
      return true;
    };
    for (int pass = 1;; ++pass) {
      if (!checking && options_.max_seconds > 0.0 && seconds_since(start_) > options_.max_seconds) {
        a.timed_out = true;
        a.message = "time limit of " + fmt(options_.max_seconds) + " s reached in pass " +
                    std::to_string(pass);
        return a;
      }
      // A checking pass runs past the time limit, as above; any other pass stops inside its
      // minimisation once the limit is reached (one pass can take many minutes at 10^5 granules).
      const bool bounded = !checking;
      checking = false;
      PotentialData data{&container, &bed.R0, &state.R, &state.P, nullptr,
                         feedback ? &state.Vt : nullptr, feedback ? &state.feedback : nullptr,
                         force_floor(options_.tolerance) * fallback_force()};
      data.cap_fast_path = options_.cap_fast_path;
      // Set from the start of the pass (pass_forcing); a lagged increment's one pass is its
      // answer and is solved to the minimiser's tolerance (tolerance/2).
      double pass_tolerance = lagged ? minimizer_.tolerance() : 0.0;
      MinimizerSummary s;
      try {
        s = minimise(minimizer_, data, bed, container, punch_force, pass, a.row, pass_tolerance,
                     list, bounded);
        // L-BFGS compares energies, which run out of digits near a residual of 1e-7..1e-6 on
        // large dense beds; FIRE uses forces only and finishes such a pass from where it stopped.
        if (!s.converged() && polish_ && std::isfinite(s.residual_ratio)) {
          s = minimise(*polish_, data, bed, container, punch_force, pass, a.row, pass_tolerance,
                       list, bounded);
          ++summary_.polished_passes;
        }
      } catch (const TimeUp&) {
        a.timed_out = true;
        a.message = "time limit of " + fmt(options_.max_seconds) + " s reached in pass " +
                    std::to_string(pass) + ", inside its minimisation";
        return a;
      }
      a.row.passes = pass;
      a.row.solve_residual_ratio = s.residual_ratio;
      // Passes aim below the tolerance (run_case builds the minimiser with a margin); one that
      // stalls short of that but within the tolerance (L-BFGS runs out of energy digits near
      // 1e-7 on large beds) still counts: the increment is accepted only on the residual of
      // its updated state.
      if (!s.converged() && !(s.residual_ratio <= options_.tolerance)) {
        if (rescue(pass, std::isfinite(s.residual_ratio))) continue;
        if (!a.timed_out)
          a.message = std::string("minimiser: ") + to_string(s.termination) + " (" + s.message +
                      "), residual ratio " + fmt(s.residual_ratio) + " in pass " +
                      std::to_string(pass) + (relaxed ? kRelaxationFailed : "");
        return a;
      }
      if (const int i = container.first_outside(bed.x); i >= 0) {
        a.message = "particle " + std::to_string(i) + " left the container in pass " +
                    std::to_string(pass);
        return a;
      }

      const ParticleState frozen = state;
      const StateUpdateSummary up = update(bed, container, Vpl_committed, state);
      if (!up.ok) {
        a.message = "state update: " + up.message;
        return a;
      }
      const PotentialResult r = evaluate_updated(bed, container, state, punch_force);
      if (!r.valid) {  // its residual ratio (0) would pass any test
        a.message = "the updated state has no valid potential (a centre outside its cell) in pass " +
                    std::to_string(pass);
        return a;
      }
      measure(container, totals_, r, a.row);
      a.row.stagger_change = up.change;
      if (may_relax && r.residual_ratio < lowest.residual_ratio)
        lowest = {r.residual_ratio, bed.x, state, "the update of pass " + std::to_string(pass)};
      if (lagged ||
          (up.change <= options_.stagger_tol && r.residual_ratio <= options_.tolerance)) {
        a.ok = true;
        return a;
      }
      // Progress is judged on the volume change: near filling R jitters by orders of magnitude
      // more than the volume it stands for (numerics.md), and a stagger whose residual is still
      // falling must not be cut back for that.
      if (up.volume_change < best_change) {
        best_change = up.volume_change;
        best_pass = pass;
      }
      if (pass >= options_.max_passes || pass - best_pass >= kStagnantPasses) {
        if (rescue(pass, false)) continue;
        if (!a.timed_out)
          a.message = "stagger did not converge in " + std::to_string(pass) +
                      " passes: change " + fmt(up.change) + ", volume change " +
                      fmt(up.volume_change) + " (best " + fmt(best_change) + " in pass " +
                      std::to_string(best_pass) + "), residual ratio " + fmt(r.residual_ratio) +
                      (relaxed ? kRelaxationFailed : "");
        return a;
      }
      if (options_.consistent_newton > 0.0 && loaded && punch_force == 0.0 &&
          r.residual_ratio <= options_.consistent_newton &&
          r.residual_ratio < kNewtonRetry * newton_failed_from) {
        // Converged: bed.x and state = S(bed.x) are the solution, the next pass starts
        // converged there and the update checks §7's test. Improved: the stagger goes on from
        // Newton's best point. Failed: from its own state, as if Newton had not run (a
        // stalled Newton ends at a contact kink, from which the stagger measured worse than
        // from where it was).
        const Newton newton = consistent(bed, container, Vpl_committed, state, pass);
        if (newton == Newton::converged) {
          acceleration = StaggerAcceleration();
          checking = true;
          continue;
        }
        newton_failed_from = r.residual_ratio;
        if (newton == Newton::improved) {
          acceleration = StaggerAcceleration();
          continue;
        }
      }
      acceleration.apply(frozen, state);
    }
  }

  // The state updates of a consistent solve (every cell exact) in the totals.
  void count_state_updates(int updates, int tessellations, int cells_rebuilt,
                           double seconds_tessellation, double seconds_geometry, int particles) {
    summary_.cells_rebuilt += cells_rebuilt;
    summary_.seconds_tessellation += seconds_tessellation;
    summary_.seconds_geometry += seconds_geometry;
    summary_.tessellations += tessellations;
    summary_.local_updates += updates - tessellations;
    summary_.cells_exact += updates * particles;
  }
  static std::string seconds_text(Clock::time_point t0) {
    std::ostringstream seconds;
    seconds << std::fixed << std::setprecision(2) << seconds_since(t0);
    return seconds.str();
  }

  // The relaxation in stages: FIRE to the residual ratio where consistent Newton starts, Newton
  // from there (quadratic where FIRE converges linearly: measured on the demo, FIRE crept from
  // 6e-4 to 5e-3 and back over thousands of steps), and, if Newton fails, FIRE on to a goal ten
  // times lower (as the stagger retries Newton), down to the tolerance. Each stage's outcome is
  // written on the progress stream.
  bool relax(Bed& bed, const Container& container, const std::vector<double>& Vpl_committed,
             ParticleState& state, int pass, std::string start) {
    const double target = kNewtonMargin * options_.tolerance;
    double goal = std::max(target, options_.consistent_newton);
    int steps_left = options_.consistent_relaxation;
    ++summary_.consistent_relaxations;
    while (steps_left > 0) {
      const auto t0 = Clock::now();
      ConsistentRelaxationOptions o;
      o.target = goal;
      o.max_steps = steps_left;
      if (options_.max_seconds > 0.0) {
        o.max_seconds = options_.max_seconds - seconds_since(start_);
        if (o.max_seconds <= 0.0) return false;
      }
      o.progress = options_.progress;
      o.progress_seconds = kPassProgressSeconds;
      o.local_cells = options_.local_cells;
      o.cell_topology = options_.cell_topology;
      const ConsistentRelaxationSummary s =
          relax_consistent(bed, container, material_, Vpl_committed, state, totals_.mean_R0,
                           force_floor(options_.tolerance) * fallback_force(), o);
      steps_left -= s.steps;
      summary_.consistent_relaxation_steps += s.steps;
      count_state_updates(s.state_updates, s.tessellations, s.cells_rebuilt,
                          s.seconds_tessellation, s.seconds_geometry, bed.size());
      if (options_.progress)
        *options_.progress << "ets:   consistent relaxation from residual ratio "
                           << fmt(s.start_residual_ratio) << " (pass " << pass << ", from "
                           << start << ") to " << fmt(goal)
                           << (s.converged ? " converged" : " did not converge")
                           << ": " << s.message << "; " << s.steps << " steps, "
                           << seconds_text(t0) << " s" << std::endl;
      if (!s.converged) return false;
      // A stage that reached the target needs no Newton (with consistent Newton off, the first
      // stage's goal is the target).
      const Newton newton = goal <= target ? Newton::converged
                                           : consistent(bed, container, Vpl_committed, state, pass);
      if (newton == Newton::converged) {
        ++summary_.consistent_relaxations_converged;
        return true;
      }
      goal = std::max(target, kNewtonRetry * goal);
      start = newton == Newton::improved ? "Newton's best point" : "the last stage";
    }
    return false;
  }

  // Consistent Newton from bed.x: converged; not converged but improved tenfold, bed.x and
  // state then its best point (solve_consistent); or not converged, both as they were. A
  // solve that does not converge is reported on the progress stream (non-convergence is never
  // silent).
  enum class Newton { converged, improved, failed };
  Newton consistent(Bed& bed, const Container& container, const std::vector<double>& Vpl_committed,
                    ParticleState& state, int pass) {
    const auto t0 = Clock::now();
    ConsistentNewtonOptions o;
    o.target = kNewtonMargin * options_.tolerance;
    o.progress = options_.progress;
    o.progress_seconds = kPassProgressSeconds;
    o.local_cells = options_.local_cells;
    o.cell_topology = options_.cell_topology;
    o.newton.reuse_preconditioner = options_.reuse_preconditioner;
    o.preconditioner = options_.preconditioner;
    if (options_.max_seconds > 0.0) {
      o.max_seconds = options_.max_seconds - seconds_since(start_);
      if (o.max_seconds <= 0.0) return Newton::failed;  // the next pass reports the limit
    }
    const ConsistentNewtonSummary s =
        solve_consistent(bed, container, material_, Vpl_committed, state, totals_.mean_R0,
                         force_floor(options_.tolerance) * fallback_force(), o);
    ++summary_.consistent_newton_runs;
    summary_.consistent_newton_converged += s.converged;
    summary_.consistent_newton_improved += s.improved;
    summary_.consistent_newton_steps += s.steps;
    summary_.consistent_newton_factorizations += s.factorizations;
    summary_.seconds_minimisation += s.seconds_factorization;
    summary_.seconds_factorization += s.seconds_factorization;
    count_state_updates(s.state_updates, s.tessellations, s.cells_rebuilt,
                        s.seconds_tessellation, s.seconds_geometry, bed.size());
    if (!s.converged && options_.progress && !s.history.empty())
      *options_.progress << "ets:   consistent Newton from residual ratio " << fmt(s.history.front())
                         << " (pass " << pass << ") did not converge: " << s.message << "; "
                         << s.steps << " steps, residual ratio " << fmt(s.history.back())
                         << " at the last, "
                         << fmt(*std::min_element(s.history.begin(), s.history.end()))
                         << (s.improved ? " lowest (kept)" : " lowest") << ", " << s.state_updates
                         << " state updates, " << seconds_text(t0) << " s" << std::endl;
    return s.converged ? Newton::converged : s.improved ? Newton::improved : Newton::failed;
  }

  // The forces of an updated state as §7 reports them (no volume feedback); under force
  // control (`punch_force` > 0) the punch's imbalance counts as one more force, as in a pass.
  PotentialResult evaluate_updated(const Bed& bed, const Container& container,
                                   const ParticleState& state, double punch_force = 0.0) {
    const auto t0 = Clock::now();
    PotentialData report{&container, &bed.R0, &state.R, &state.P, nullptr, nullptr,
                         nullptr, force_floor(options_.tolerance) * fallback_force()};
    report.cap_fast_path = options_.cap_fast_path;
    PotentialResult r = evaluate_potential(report, bed.x);
    if (r.valid) r.residual_ratio = force_control_residual_ratio(r, punch_force, report.force_floor);
    summary_.seconds_geometry += seconds_since(t0);
    return r;
  }

  StateUpdateSummary update(const Bed& bed, const Container& container,
                            const std::vector<double>& Vpl_committed, ParticleState& state) {
    StateUpdateOptions o;
    o.cache = options_.linearised_volumes ? &volumes_ : nullptr;
    o.local_cells = options_.local_cells;
    if (options_.cell_topology) o.topologies = &topologies_;
    const StateUpdateSummary up = update_state(bed, container, material_, Vpl_committed, state, o);
    summary_.seconds_tessellation += up.seconds_tessellation;
    summary_.seconds_geometry += up.seconds_radius;
    summary_.cells_skipped += up.cells_skipped;
    summary_.cells_exact += up.cells_exact;
    summary_.tessellations += up.tessellated;
    summary_.local_updates += !up.tessellated;
    summary_.cells_rebuilt += up.cells_rebuilt;
    return up;
  }

  // One minimisation of a pass. A minimiser that stalls or fails is restarted from its
  // lowest-energy point, with the force scale of that point: contacts that formed during the
  // pass may carry forces far from the scale of its start (NLopt's fixed gradient test then
  // ends the run early), and a fresh L-BFGS memory can get past a failed line search.
  // `tolerance`: the pass's; 0 on its first minimisation, which sets it from its start.
  // `neighbors`: the attempt's Verlet list (null: none). `bounded`: throws TimeUp, its work
  // counted, once `solver.max_seconds` has run out.
  MinimizerSummary minimise(const Minimizer& minimizer, const PotentialData& data, Bed& bed,
                            Container& container, double punch_force, int pass, CurveRow& counts,
                            double& tolerance, NeighborList* neighbors, bool bounded) {
    MinimizerSummary s;
    for (int restart = 0; restart <= kMaxRestarts; ++restart) {
      EquilibriumObjective objective(data, bed.x, totals_.mean_R0, fallback_force(), punch_force,
                                     neighbors);
      DeadlineObjective timed(objective, bounded ? deadline_ : Clock::time_point::max());
      if (tolerance == 0.0)
        tolerance = std::max(minimizer.tolerance(),
                             options_.pass_forcing * std::min(1.0, objective.start_residual_ratio()));
      Eigen::VectorXd u = objective.to_scaled(bed.x);
      const auto t0 = Clock::now();
      auto count = [&] {
        const double wall = seconds_since(t0);
        summary_.seconds_geometry += objective.seconds();
        summary_.seconds_minimisation += std::max(0.0, wall - objective.seconds());
        counts.evaluations += objective.evaluations();
        summary_.evaluations += objective.evaluations();
        summary_.hessians += objective.hessians();
        summary_.neighbor_builds += objective.neighbor_builds();
      };
      try {
        s = minimize_showing_progress(
            minimizer, timed, u, tolerance, options_.progress,
            [pass] { return "ets:   pass " + std::to_string(pass); }, kPassProgressSeconds);
      } catch (const TimeUp&) {
        count();
        throw;
      }
      count();
      counts.iterations += s.iterations;
      summary_.fallback_passes += s.fallbacks > 0;
      summary_.seconds_factorization += s.factorization_seconds;
      summary_.symbolic_analyses += s.symbolic_analyses;
      if (std::isfinite(s.residual_ratio)) {
        bed.x = objective.to_positions(u);
        container = objective.container_at(u);
      }
      const bool stuck = s.termination == Termination::Stalled || s.termination == Termination::Failed;
      if (s.converged() || !stuck) break;
    }
    return s;
  }

 private:
  static constexpr int kMaxRestarts = 10;
  // A stagger whose change has not reached a new low in this many passes is cycling, not
  // converging: the increment is cut back instead of running out its max_passes.
  static constexpr int kStagnantPasses = 20;
  // A consistent Newton solve that did not converge is tried again in the same attempt only
  // from a state this much closer (each try costs tens of state updates).
  static constexpr double kNewtonRetry = 0.1;
  // The end of a failed attempt's message when the consistent relaxation ran in it.
  static constexpr const char* kRelaxationFailed = "; the consistent relaxation did not converge";
  // Newton solves to this share of the tolerance, as the passes do (run_case.cpp's margin):
  // the stagger's checking pass and update then leave the residual below the tolerance.
  static constexpr double kNewtonMargin = 0.5;
  // The force scale of a pass that starts without contacts: H̄·R0².
  double fallback_force() const { return material_.hardness * totals_.mean_R0 * totals_.mean_R0; }

  const Material& material_;
  const Minimizer& minimizer_;
  const Minimizer* polish_;
  const LoadSteppingOptions& options_;
  const Totals& totals_;
  CompactionSummary& summary_;
  const Clock::time_point start_;
  const Clock::time_point deadline_;  // start_ + max_seconds (none: the far future)
  // The last exact cells, kept across the updates of every increment: a reference stays valid
  // for any later positions (it holds its own), so a rejected attempt leaves nothing to undo.
  VolumeCache volumes_;
  // The cells' topologies at the last update, kept the same way: each is checked before use.
  std::vector<CellTopology> topologies_;
};

// The extrapolating predictor: x_{n+1} ≈ x_n + (Δλ_{n+1}/Δλ_n)(x_n − x_{n−1}) from the last two
// converged increments (and the punch alike under force control).
class Predictor {
 public:
  /// The positions and container before the sub-step of Δλ = `step` that just converged.
  void remember(const std::vector<Vec3>& x_before, const Container& before, double step) {
    x_before_ = x_before;
    z_before_ = before.hi.z();
    step_ = step;
  }
  /// Extrapolates x (and the punch of `next` under force control) for a step of Δλ = `step`.
  /// Returns false, changing nothing, without a pair to extrapolate from or when a centre would
  /// leave `next`.
  bool extrapolate(double step, std::vector<Vec3>& x, Container& next, bool force) const {
    if (!(step_ > 0.0) || x_before_.size() != x.size()) return false;
    const double ratio = step / step_;
    Container c = next;
    if (force) c.hi.z() = next.hi.z() + ratio * (next.hi.z() - z_before_);
    std::vector<Vec3> guess(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) guess[i] = x[i] + ratio * (x[i] - x_before_[i]);
    if (c.first_outside(guess) >= 0) return false;
    x.swap(guess);
    next = c;
    return true;
  }

 private:
  std::vector<Vec3> x_before_;
  double z_before_ = 0.0, step_ = 0.0;
};

// Adaptive increments: at most this many stagger passes count as easy (the step grows by 1.5),
// at least this many (or a cut-back) as hard (it halves).
constexpr int kEasyPasses = 6;
constexpr int kHardPasses = 15;

}  // namespace

void LoadSteppingOptions::validate() const {
  auto bad = [](const char* file, const char* key, double v, const char* valid) {
    throw InputError(file, key, fmt(v), valid);
  };
  if (control == Control::Force) {
    if (!(target_pressure > 0.0 && std::isfinite(target_pressure)))
      bad("loading", "loading.target_pressure", target_pressure, "must be > 0 (Pa)");
  } else if (!(target_solid_fraction > 0.0 && target_solid_fraction < 1.0)) {
    bad("loading", "loading.target_solid_fraction", target_solid_fraction, "must be in (0, 1)");
  }
  if (increments < 1) bad("loading", "loading.increments", increments, "must be >= 1");
  if (adaptive) {
    if (!(min_step > 0.0)) bad("loading", "loading.min_step", min_step, "must be > 0");
    if (!(max_step >= min_step)) bad("loading", "loading.max_step", max_step, "must be >= loading.min_step");
  }
  if (!(strain_ratio.minCoeff() >= 0.0 && strain_ratio.maxCoeff() > 0.0))
    bad("loading", "loading.strain_ratio", strain_ratio.maxCoeff(),
        "components must be >= 0 and not all 0");
  if (!(tolerance > 0.0 && tolerance < 1.0))
    bad("solver", "solver.tolerance", tolerance, "must be in (0, 1)");
  if (!(stagger_tol > 0.0 && stagger_tol < 1.0))
    bad("solver", "solver.stagger_tol", stagger_tol, "must be in (0, 1)");
  if (max_passes < 1) bad("solver", "solver.max_passes", max_passes, "must be >= 1");
  if (max_cutbacks < 0) bad("solver", "max_cutbacks", max_cutbacks, "must be >= 0");
  if (!(max_seconds >= 0.0)) bad("solver", "solver.max_seconds", max_seconds, "must be >= 0 (0: no limit)");
  if (!(neighbor_skin >= 0.0 && neighbor_skin <= 1.0))
    bad("solver", "solver.neighbor_skin", neighbor_skin, "must be in [0, 1] (0: no Verlet list)");
  if (!(consistent_newton >= 0.0 && consistent_newton < 1.0))
    bad("solver", "solver.consistent_newton", consistent_newton, "must be in [0, 1) (0: off)");
  if (consistent_relaxation < 0)
    bad("solver", "solver.consistent_relaxation", consistent_relaxation, "must be >= 0 (0: off)");
  if (!(pass_forcing >= 0.0 && pass_forcing < 1.0))
    bad("solver", "solver.pass_forcing", pass_forcing, "must be in [0, 1) (0: exact passes)");
}

CompactionSummary compact(Bed& bed, Container& container, ParticleState& state,
                          const Material& material, const Minimizer& minimizer,
                          const LoadSteppingOptions& options, IncrementObserver& observer,
                          const Minimizer* polish, const WarmStart* warm_start) {
  options.validate();
  CompactionSummary summary;
  Totals totals;
  for (double R0 : bed.R0) {
    const double V0 = initial_volume(R0);
    totals.V0 += V0;
    totals.Vtrue += material.true_solid_volume(V0);
    totals.mean_R0 += R0 / bed.size();
  }
  const bool force = options.control == Control::Force;
  const double final_force = options.target_pressure * container.punch_area();
  const double D0 = totals.Vtrue / container.volume();
  if (!force && !(options.target_solid_fraction > D0))
    throw InputError("loading", "loading.target_solid_fraction", fmt(options.target_solid_fraction),
                     "must exceed the initial solid fraction " + fmt(D0) + " of the bed");

  const std::optional<Schedule> schedule =
      force ? std::nullopt : std::optional<Schedule>(std::in_place, container, totals.Vtrue, options);
  std::vector<double> Vpl_committed =
      starting_plastic_volumes(bed, options.initial_Vpl, "LoadSteppingOptions::initial_Vpl");

  IncrementSolver solver(material, minimizer, polish, options, totals, summary);
  // The state of the initial bed; its positions are taken as they are (a poured bed is in
  // equilibrium under its weight, which the compaction leaves out).
  {
    const StateUpdateSummary up = solver.update(bed, container, Vpl_committed, state);
    if (!up.ok) {
      summary.message = "initial state: " + up.message;
      return summary;
    }
  }
  // A restart that starts under load is loaded from its first increment (the affine predictor,
  // the volume feedback, consistent Newton), as it was when its run stopped, densified or not;
  // so is a levelled fill, whose punch settled on it. A poured bed starts loose whatever it
  // touches; so does its shared bed (written with its state), whose punch is on its highest
  // granule's top, above the ball of radius R < R0.
  bool loaded = false;
  if (options.may_start_loaded) {
    PotentialData d{&container, &bed.R0, &state.R, &state.P, nullptr, nullptr, nullptr, 0.0};
    const PotentialResult r = evaluate_potential(d, bed.x);
    loaded = r.valid && r.wall_force[static_cast<int>(Wall::Top)] > 0.0;
  }

  // The load parameter λ ∈ [0, 1]: wall displacement (solid fraction through the schedule) or
  // punch force. `span` is the Δλ of a step of `amount` (D, or Pa under force control) from λ.
  auto solid_fraction_at = [&](double l) { return totals.Vtrue / schedule->at(l).volume(); };
  auto span = [&](double from, double amount) {
    if (force) return amount / options.target_pressure;
    const double goal = solid_fraction_at(from) + amount;
    if (solid_fraction_at(1.0) <= goal) return 1.0 - from;
    double lo = from, hi = 1.0;  // D(λ) increases with λ
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (solid_fraction_at(mid) < goal ? lo : hi) = mid;
    }
    return hi - from;
  };
  const double full_range = force ? options.target_pressure : options.target_solid_fraction - D0;
  double amount = full_range / options.increments;
  if (options.adaptive) amount = std::clamp(amount, options.min_step, options.max_step);
  Predictor predictor;

  double lambda = 0.0;
  for (int k = 1; lambda < 1.0; ++k) {
    const auto t0 = Clock::now();
    const double lambda_k = options.adaptive ? std::min(1.0, lambda + span(lambda, amount))
                                             : static_cast<double>(k) / options.increments;
    double step = lambda_k - lambda;
    int cutbacks = 0;
    CurveRow totals_row;
    Attempt a;
    // Sub-steps of a cut-back increment may converge before a later one fails for good; the
    // run then ends at the last reported increment, so that files and curve agree.
    const Bed start_bed = bed;
    const ParticleState start_state = state;
    const Container start_container = container;
    bool warm_failed = false;  // a warm start that fails is retried from the predictor
    while (lambda < lambda_k) {
      const double lambda_try = std::min(lambda + step, lambda_k);
      // Force control: the punch starts where the last increment left it and is solved for.
      Container next = force ? container : schedule->at(lambda_try);
      const double punch_force = force ? lambda_try * final_force : 0.0;
      const Bed saved_bed = bed;
      const ParticleState saved_state = state;
      const Container saved_container = container;
      // Another run's state at the same walls, when given, is the start (warm_start.h). Else a
      // loaded bed deforms smoothly: extrapolate the last two converged increments, or map
      // affinely to the new walls when there is no such pair yet. A loose one does not (only
      // what the walls touch moves), and any guess would overlap every resting contact.
      const bool warm = warm_start && !warm_failed && !force && warm_start->start(next, bed.x);
      const bool extrapolated = !warm && loaded && options.extrapolate &&
                                predictor.extrapolate(lambda_try - lambda, bed.x, next, force);
      if (loaded && !warm && !extrapolated && !force) predict(bed.x, container, next);
      a = solver.solve(bed, next, state, Vpl_committed, loaded, punch_force);
      totals_row.passes += a.row.passes;
      totals_row.iterations += a.row.iterations;
      totals_row.evaluations += a.row.evaluations;
      if (a.ok) {
        if (warm) ++summary.warm_starts;
        // Only a pair of loaded states extrapolates: first contact is not smooth.
        if (loaded && options.extrapolate)
          predictor.remember(saved_bed.x, saved_container, lambda_try - lambda);
        container = next;
        lambda = lambda_try;
        Vpl_committed = state.Vpl;
        continue;
      }
      bed = saved_bed;
      state = saved_state;
      if (a.timed_out) {
        summary.timed_out = true;
        summary.message = "increment " + std::to_string(k) + ": " + a.message;
        bed = start_bed;
        state = start_state;
        container = start_container;
        return summary;
      }
      ++summary.increments_rejected;
      if (warm) {  // the other run's state led nowhere: the same step again, from the predictor
        warm_failed = true;
        continue;
      }
      observer.on_cutback(k, ++cutbacks, a.message);
      if (cutbacks > options.max_cutbacks) {
        summary.message = "increment " + std::to_string(k) + " failed after " +
                          std::to_string(options.max_cutbacks) + " cut-backs: " + a.message;
        bed = start_bed;
        state = start_state;
        container = start_container;
        return summary;
      }
      step *= 0.5;
    }
    if (options.adaptive) {
      // Grow after an easy increment, shrink after a hard one (docs/numerics.md).
      if (cutbacks > 0 || totals_row.passes >= kHardPasses)
        amount = std::max(options.min_step, 0.5 * amount);
      else if (totals_row.passes <= kEasyPasses)
        amount = std::min(options.max_step, 1.5 * amount);
    }
    CurveRow row = a.row;
    loaded = row.upper_punch_pressure > 0.0;
    row.increment = k;
    row.passes = totals_row.passes;
    row.iterations = totals_row.iterations;
    row.evaluations = totals_row.evaluations;
    row.seconds = seconds_since(t0);
    summary.increments_done = k;
    observer.on_increment(row, bed, state, container);
  }
  summary.completed = true;
  return summary;
}

}  // namespace ets
