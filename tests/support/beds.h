#pragma once
// Small random beds for the mechanics tests: jittered lattices compressed so that particles
// are impinged or filled.
#include <random>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"
#include "support/approx.h"

namespace ets::test {

/// The material of the demo case (cases/mcc_die.toml): MCC-like porous granules that densify.
inline Material demo_material() {
  Material m;
  m.hardness = 50e6;
  m.bulk_modulus = 7e9;
  m.porosity = 0.25;
  m.densification = true;
  return m;
}

/// An n×n×n simple-cubic lattice of spacing `a` in a box whose walls lie a/2 beyond the outer
/// layer, with positions jittered by `jitter`·a and radii R0 in [r_lo, r_hi]·a/2.
inline Bed jittered_lattice(int n, double a, double jitter, double r_lo, double r_hi,
                            std::uint64_t seed, Container& box) {
  std::mt19937_64 rng(seed);
  Bed bed;
  const double L = n * a;
  box = Container::box(Vec3(-L / 2, -L / 2, 0), Vec3(L / 2, L / 2, L));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 p(-L / 2 + (i + 0.5) * a, -L / 2 + (j + 0.5) * a, (k + 0.5) * a);
        bed.x.push_back(p + jitter * a * Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)));
        bed.R0.push_back(0.5 * a * uniform(rng, r_lo, r_hi));
      }
  return bed;
}

}  // namespace ets::test
