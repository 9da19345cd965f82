#include "ets/geometry/container.h"

#include <cmath>

namespace ets {

Container Container::cylinder(double radius, double z_bottom, double z_top) {
  Container c;
  c.shape = ContainerShape::Cylinder;
  c.radius = radius;
  c.lo = Vec3(-radius, -radius, z_bottom);
  c.hi = Vec3(radius, radius, z_top);
  return c;
}

Container Container::box(const Vec3& lo, const Vec3& hi) {
  Container c;
  c.shape = ContainerShape::Box;
  c.lo = lo;
  c.hi = hi;
  return c;
}

double Container::punch_area() const {
  if (shape == ContainerShape::Cylinder) return M_PI * radius * radius;
  return (hi.x() - lo.x()) * (hi.y() - lo.y());
}

double Container::volume() const { return punch_area() * (hi.z() - lo.z()); }

double Container::side_wall_area() const {
  const double height = hi.z() - lo.z();
  if (shape == ContainerShape::Cylinder) return 2.0 * M_PI * radius * height;
  return 2.0 * height * ((hi.x() - lo.x()) + (hi.y() - lo.y()));
}

void Container::wall_planes(const Vec3& x, double cutoff, std::vector<ClipPlane>& out) const {
  auto add = [&](const Vec3& n, double h, Wall w) {
    if (h < cutoff) out.push_back({n, h, wall_id(w)});
  };
  add(-Vec3::UnitZ(), x.z() - lo.z(), Wall::Bottom);
  add(Vec3::UnitZ(), hi.z() - x.z(), Wall::Top);
  if (shape == ContainerShape::Box) {
    add(-Vec3::UnitX(), x.x() - lo.x(), Wall::XLow);
    add(Vec3::UnitX(), hi.x() - x.x(), Wall::XHigh);
    add(-Vec3::UnitY(), x.y() - lo.y(), Wall::YLow);
    add(Vec3::UnitY(), hi.y() - x.y(), Wall::YHigh);
    return;
  }
  const double r = std::hypot(x.x(), x.y());
  if (r > 0.0) add(Vec3(x.x() / r, x.y() / r, 0.0), radius - r, Wall::Die);
}

bool Container::contains(const Vec3& x) const {
  if (x.z() <= lo.z() || x.z() >= hi.z()) return false;
  if (shape == ContainerShape::Cylinder) return std::hypot(x.x(), x.y()) < radius;
  return x.x() > lo.x() && x.x() < hi.x() && x.y() > lo.y() && x.y() < hi.y();
}

int Container::first_outside(const std::vector<Vec3>& x) const {
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!contains(x[i])) return static_cast<int>(i);
  return -1;
}

}  // namespace ets
