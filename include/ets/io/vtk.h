#pragma once
// ParaView output: the particles as a VTK XML UnstructuredGrid (.vtu, ASCII).
#include <string>

#include "ets/mechanics/bed.h"

namespace ets {

/// One point per particle at x_i, one VTK_VERTEX cell each, and the point-data arrays R, R0,
/// V_cell, P, V_pl (Float64, SI units) and filled (Int32, 0 or 1). R is the active scalar, so
/// in ParaView: Glyph, Glyph Type = Sphere, Scale Array = R, Scale Factor = 2 (the sphere
/// source has radius 0.5) draws each granule at its current radius.
/// Requires state.size() == bed.size().
std::string particles_vtu(const Bed& bed, const ParticleState& state);

}  // namespace ets
