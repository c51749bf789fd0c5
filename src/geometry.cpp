#include "cellsched/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace cellsched {

namespace {
/// Below this squared length a segment is treated as a point.
constexpr double kDegenerateSq = 1e-24;
/// Below this sin² of the angle between two segments they take the well-conditioned parallel path.
constexpr double kNearParallelSin2 = 1e-6;  // the 2×2 closest-point system's error grows as 1/sin²
/// Below this value of cos(pitch) roll and yaw share one axis (gimbal lock); yaw is set to 0.
constexpr double kGimbalLockCos = 1e-12;

/// Distance from x to the segment a + t·d, t ∈ [0, 1], with dd = |d|² > 0.
double point_segment_distance(const Vec3& x, const Vec3& a, const Vec3& d, double dd) noexcept {
  const double t = std::clamp((x - a).dot(d) / dd, 0.0, 1.0);
  return (a + t * d - x).norm();
}
}  // namespace

Mat3 rotation_from_rpy(double roll, double pitch, double yaw) noexcept {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 rpy_from_rotation(const Mat3& r) noexcept {
  const double cos_pitch = std::hypot(r(0, 0), r(1, 0));
  const double pitch = std::atan2(-r(2, 0), cos_pitch);
  // Yaw from the first column; at gimbal lock it is arbitrary and set to 0.
  const double yaw = cos_pitch < kGimbalLockCos ? 0.0 : std::atan2(r(1, 0), r(0, 0));
  // Roll from Rz(−yaw)·R = Ry(pitch)·Rx(roll), whose second row is (0, cos roll, −sin roll). These
  // entries have magnitude ~1 even near gimbal lock, and the roll found matches the yaw chosen,
  // so R is rebuilt to rounding where r(2,1), r(2,2) alone would lose most digits.
  const double sy = std::sin(yaw), cy = std::cos(yaw);
  const double roll = std::atan2(sy * r(0, 2) - cy * r(1, 2), cy * r(1, 1) - sy * r(0, 1));
  return {roll, pitch, yaw};
}

Pose make_pose(const Vec3& xyz, const Vec3& rpy) noexcept {
  Pose p = Pose::Identity();
  p.linear() = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
  p.translation() = xyz;
  return p;
}

// Closest points of two segments (Ericson, Real-Time Collision Detection, §5.1.9), with the
// parameters clamped so that degenerate segments are handled, and a separate path for nearly
// parallel segments.
double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) noexcept {
  const Vec3 d1 = p1 - p0;
  const Vec3 d2 = q1 - q0;
  const Vec3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  if (a <= kDegenerateSq && e <= kDegenerateSq) return r.norm();
  if (a <= kDegenerateSq) return point_segment_distance(p0, q0, d2, e);
  if (e <= kDegenerateSq) return point_segment_distance(q0, p0, d1, a);
  const double b = d1.dot(d2);
  const double c = d1.dot(r);
  const double denom = a * e - b * b;  // = a·e·sin²(angle)
  if (denom > kNearParallelSin2 * a * e) {
    double s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
    double t = (b * s + f) / e;
    if (t < 0.0) {
      t = 0.0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else if (t > 1.0) {
      t = 1.0;
      s = std::clamp((b - c) / a, 0.0, 1.0);
    }
    return (r + s * d1 - t * d2).norm();
  }
  // Nearly or exactly parallel. The minimum is at an endpoint of one segment (always so when
  // exactly parallel), or where P(s) is closest to the line of Q. For the latter, minimise
  // |u + s·v| with u, v the parts of r and d1 orthogonal to d2: these stay accurate when the lines
  // are nearly parallel, so the result is exact to rounding, unlike the direct solve above.
  double best =
      std::min({point_segment_distance(p0, q0, d2, e), point_segment_distance(p1, q0, d2, e),
                point_segment_distance(q0, p0, d1, a), point_segment_distance(q1, p0, d1, a)});
  const Vec3 u = r - (f / e) * d2;
  const Vec3 v = d1 - (b / e) * d2;
  const double vv = v.squaredNorm();
  if (vv > 0.0) {
    const double s = std::clamp(-u.dot(v) / vv, 0.0, 1.0);
    const double t = std::clamp((b * s + f) / e, 0.0, 1.0);
    best = std::min(best, (r + s * d1 - t * d2).norm());
  }
  return best;
}

double capsule_distance(const Capsule& a, const Capsule& b) noexcept {
  return segment_distance(a.a, a.b, b.a, b.b) - a.radius - b.radius;
}

}  // namespace cellsched
