#pragma once
// The load-stepping options, and the observer that keeps nothing, that the protocol tests share.
#include "ets/protocol/load_stepping.h"

namespace ets::test {

/// An observer that keeps nothing: for tests that read only the compaction's summary.
struct QuietObserver : IncrementObserver {
  void on_increment(const CurveRow&, const Bed&, const ParticleState&, const Container&) override {}
};

/// A box squeezed alike from every side (strain ratio 1, 1, 1) to solid fraction D in
/// `increments` equal steps; every other option at its default.
inline LoadSteppingOptions isotropic_loading(double D, int increments) {
  LoadSteppingOptions o;
  o.target_solid_fraction = D;
  o.increments = increments;
  o.strain_ratio = Vec3(1, 1, 1);
  return o;
}

}  // namespace ets::test
