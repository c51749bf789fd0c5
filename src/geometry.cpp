#include "cellsched/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace cellsched {

namespace {
/// Below this squared length a segment is treated as a point.
constexpr double kDegenerateSq = 1e-24;
}  // namespace

Mat3 rotation_from_rpy(double roll, double pitch, double yaw) noexcept {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 rpy_from_rotation(const Mat3& r) noexcept {
  const double pitch = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  double roll, yaw;
  if (std::hypot(r(0, 0), r(1, 0)) < 1e-12) {  // gimbal lock: roll and yaw share one axis
    yaw = 0.0;
    roll = std::atan2(-r(1, 2), r(1, 1));
  } else {
    yaw = std::atan2(r(1, 0), r(0, 0));
    roll = std::atan2(r(2, 1), r(2, 2));
  }
  return {roll, pitch, yaw};
}

Pose make_pose(const Vec3& xyz, const Vec3& rpy) noexcept {
  Pose p = Pose::Identity();
  p.linear() = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
  p.translation() = xyz;
  return p;
}

// Closest points of two segments (Ericson, Real-Time Collision Detection, §5.1.9), with the
// parameters clamped so that parallel and degenerate segments are handled.
double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) noexcept {
  const Vec3 d1 = p1 - p0;
  const Vec3 d2 = q1 - q0;
  const Vec3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kDegenerateSq && e <= kDegenerateSq) return r.norm();
  if (a <= kDegenerateSq) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kDegenerateSq) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).norm();
}

double capsule_distance(const Capsule& a, const Capsule& b) noexcept {
  return segment_distance(a.a, a.b, b.a, b.b) - a.radius - b.radius;
}

}  // namespace cellsched
