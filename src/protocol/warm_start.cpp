#include "ets/protocol/warm_start.h"

#include <cmath>

namespace ets {
namespace {

bool same_walls(const Container& a, const Container& b) {
  if (a.shape != b.shape) return false;
  const double scale = std::abs(a.hi.z() - a.lo.z());
  return ((a.lo - b.lo).cwiseAbs().maxCoeff() <= kWallMatch * scale &&
          (a.hi - b.hi).cwiseAbs().maxCoeff() <= kWallMatch * scale &&
          std::abs(a.radius - b.radius) <= kWallMatch * scale);
}

}  // namespace

void RecordedPath::on_increment(const CurveRow&, const Bed& bed, const ParticleState&,
                                const Container& container) {
  states_.push_back({container, bed.x});
}

bool RecordedPath::start(const Container& next, std::vector<Vec3>& x) const {
  for (const State& s : states_) {
    if (s.x.size() != x.size() || !same_walls(s.walls, next)) continue;
    if (next.first_outside(s.x) >= 0) return false;
    x = s.x;
    return true;
  }
  return false;
}

}  // namespace ets
