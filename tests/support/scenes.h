#pragma once
// Frozen-state scenes for the mechanics tests: a compressed jittered lattice in a box and a few
// particles in a die, with per-particle R and P̄ (and optionally the volume feedback).
#include <random>
#include <vector>

#include "ets/mechanics/potential.h"
#include "support/beds.h"

namespace ets::test {

struct Scene {
  Container container;
  Bed bed;
  std::vector<double> R, P, Vt, feedback;
  PotentialData data() const {
    PotentialData d{&container, &bed.R0, &R, &P, nullptr};
    if (!feedback.empty()) {
      d.Vt = &Vt;
      d.feedback = &feedback;
    }
    return d;
  }
};

// A compressed jittered lattice: R up to `grow`·R0 so caps impinge; P varies per particle.
inline Scene lattice_scene(double grow, std::uint64_t seed) {
  Scene s;
  s.bed = jittered_lattice(3, 1.0, 0.08, 0.9, 1.1, seed, s.container);
  std::mt19937_64 rng(seed + 1);
  for (int i = 0; i < s.bed.size(); ++i) {
    s.R.push_back(s.bed.R0[i] * grow * uniform(rng, 0.97, 1.03));
    s.P.push_back(uniform(rng, 0.8, 1.5));
  }
  return s;
}

// Particles in a die of radius 2.2, some near the wall and off-axis.
inline Scene die_scene(double grow) {
  Scene s;
  s.container = Container::cylinder(2.2, 0.0, 3.0);
  std::mt19937_64 rng(3);
  const Vec3 centres[] = {{0.3, 0.2, 0.9},  {1.3, 0.4, 1.0},  {-0.5, 1.4, 1.1}, {-1.2, -0.9, 0.9},
                          {0.6, -1.3, 1.0}, {0.1, 0.1, 2.05}, {1.2, 0.9, 2.1},  {-1.1, 0.6, 2.0}};
  for (const Vec3& c : centres) {
    s.bed.x.push_back(c);
    s.bed.R0.push_back(uniform(rng, 0.55, 0.65));
    s.R.push_back(s.bed.R0.back() * grow);
    s.P.push_back(uniform(rng, 0.9, 1.2));
  }
  return s;
}

}  // namespace ets::test
