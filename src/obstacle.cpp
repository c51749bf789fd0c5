#include "cellsched/obstacle.hpp"

#include <algorithm>
#include <limits>

namespace cellsched {

double Obstacle::distance(const Capsule& c) const noexcept {
  const Pose inv = pose.inverse();
  const Vec3 a = inv * c.a, b = inv * c.b;
  switch (kind) {
    case ShapeKind::box: return segment_box_distance(a, b, 0.5 * size) - c.radius;
    case ShapeKind::sphere: return point_segment_distance(Vec3::Zero(), a, b) - radius - c.radius;
    case ShapeKind::capsule: {
      const Vec3 h(0, 0, 0.5 * length);
      return segment_distance(a, b, -h, h) - radius - c.radius;
    }
    case ShapeKind::cylinder:
      return segment_cylinder_distance(a, b, radius, 0.5 * length) - c.radius;
    case ShapeKind::mesh: {
      // A closed shell is solid: a segment that meets no triangle is wholly inside or outside.
      const double d = mesh->segment_distance(a, b) - c.radius;
      return d > 0 && mesh->contains(a) ? -d : d;
    }
  }
  return std::numeric_limits<double>::infinity();
}

std::string Environment::name(int o) const {
  return o < static_cast<int>(obstacles.size()) ? obstacles[o].name : std::string("floor");
}

double Environment::link_gap(int o, int link, const Capsule& c) const noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr int kToolLink = kLinks - 1;
  if (o == static_cast<int>(obstacles.size())) {
    if (link == 0) return kInf;  // the base column stands on the floor
    return std::min(c.a.z(), c.b.z()) - c.radius - floor_z;
  }
  const Obstacle& ob = obstacles[o];
  if (link == kToolLink && ob.tool_may_touch) return kInf;
  return ob.distance(c);
}

double Environment::arm_gap(int o, const std::array<Vec3, kLinkPoints>& p,
                            const std::array<double, kLinks>& radius) const noexcept {
  double gap = std::numeric_limits<double>::infinity();
  for (int l = 1; l < kLinks; ++l) gap = std::min(gap, link_gap(o, l, {p[l], p[l + 1], radius[l]}));
  return gap;
}

int Environment::blocking(const std::array<Vec3, kLinkPoints>& p,
                          const std::array<double, kLinks>& radius,
                          double clearance) const noexcept {
  for (int o = 0; o < count(); ++o)
    if (arm_gap(o, p, radius) < clearance + kObstacleTolerance) return o;
  return -1;
}

}  // namespace cellsched
