#pragma once
// Warm starts across runs (scans, path sensitivities, fits): the converged positions of one
// run, recorded at each of its increments, start another run of the same bed at the same punch
// position. A warm start changes where the minimiser begins, never what it must reach: every
// increment still converges to the case tolerance.
#include <memory>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/protocol/load_stepping.h"

namespace ets {

/// Supplies the start of an increment (displacement control) from a state converged at the
/// same walls.
class WarmStart {
 public:
  virtual ~WarmStart() = default;
  /// When a state with walls equal to `next` (to kWallMatch relative) and as many particles as
  /// x is known, and all its centres lie in `next`, copies its positions into x and returns
  /// true; otherwise returns false and leaves x alone.
  virtual bool start(const Container& next, std::vector<Vec3>& x) const = 0;
};

/// Walls "are the same" when every coordinate of lo and hi agrees to this fraction of the
/// container's height: two runs of one schedule put the walls at the same λ through the same
/// arithmetic, so they agree to roundoff; a different schedule (another porosity, so another
/// final volume) does not match and starts cold.
constexpr double kWallMatch = 1e-12;

/// The converged positions of a run at each increment, keyed by the walls. An observer: hand
/// it to run_case / compact as the listener and use it as the WarmStart of the next run.
class RecordedPath : public IncrementObserver, public WarmStart {
 public:
  void on_increment(const CurveRow& row, const Bed& bed, const ParticleState& state,
                    const Container& container) override;
  bool start(const Container& next, std::vector<Vec3>& x) const override;
  int size() const { return static_cast<int>(states_.size()); }

 private:
  struct State {
    Container walls;
    std::vector<Vec3> x;
  };
  std::vector<State> states_;
};

}  // namespace ets
