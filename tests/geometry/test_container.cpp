// Container::contains and first_outside: strictly inside the die or the box, walls excluded.
#include <catch2/catch.hpp>

#include <vector>

#include "ets/geometry/container.h"

using namespace ets;

TEST_CASE("first_outside names the first point not strictly inside", "[geometry][container]") {
  const Container die = Container::cylinder(1.0, 0.0, 2.0);
  const Container box = Container::box(Vec3(-1, -1, 0), Vec3(1, 1, 2));
  const std::vector<Vec3> inside = {Vec3(0, 0, 1), Vec3(0.7, 0.7, 0.1), Vec3(-0.5, 0.2, 1.9)};
  CHECK(die.first_outside(inside) == -1);
  CHECK(box.first_outside(inside) == -1);
  CHECK(die.first_outside({}) == -1);

  // (0.8, 0.8) is inside the box but beyond the die's radius; z = 2 lies on the top wall.
  const std::vector<Vec3> mixed = {Vec3(0, 0, 1), Vec3(0.8, 0.8, 1), Vec3(0, 0, 2)};
  CHECK(die.first_outside(mixed) == 1);
  CHECK(box.first_outside(mixed) == 2);
  for (int i = 0; i < 3; ++i) CHECK(die.contains(mixed[i]) == (i == 0));
}
