#pragma once
// The load-stepping options the protocol tests share.
#include "ets/protocol/load_stepping.h"

namespace ets::test {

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
