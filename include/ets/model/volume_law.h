#pragma once
// Target particle volume and plastic densification (ets-model.md §3 [choice]).
#include "ets/model/material.h"

namespace ets {

/// Target particle volume Vt = Vpl·(1 − P̄/κ), m³.
double target_volume(const Material& m, double Vpl, double P);

/// Trial plastic volume of one state update (§3). `Vpl_committed` is the value of the last
/// converged increment, V the current cell volume, P the current P̄, Vs the solid volume.
/// Without densification returns Vpl_committed unchanged; with it,
/// max(Vs, min(Vpl_committed, V/(1 − P̄/κ))).
double trial_plastic_volume(const Material& m, double Vpl_committed, double V, double P,
                            double Vs);

}  // namespace ets
