// Poses, capsules and the segment–segment distance used by the collision model (MODEL.md §1, §3).
#pragma once

#include <numbers>

#include <Eigen/Geometry>

namespace cellsched {

/// Radians per degree (configs and the command line take degrees; everything inside is radians).
inline constexpr double kDegToRad = std::numbers::pi / 180.0;
/// Degrees per radian.
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Pose = Eigen::Isometry3d;

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), angles in radians (fixed axes X, Y, Z).
Mat3 rotation_from_rpy(double roll, double pitch, double yaw) noexcept;
/// Inverse of rotation_from_rpy; pitch in [−π/2, π/2].
Vec3 rpy_from_rotation(const Mat3& r) noexcept;
/// Pose from a translation and roll/pitch/yaw in radians.
Pose make_pose(const Vec3& xyz, const Vec3& rpy) noexcept;

/// A segment swept by a sphere: all points within `radius` of segment [a, b].
struct Capsule {
  Vec3 a;
  Vec3 b;
  double radius = 0.0;
};

/// Closest distance between segments [p0, p1] and [q0, q1]; robust for parallel and point segments.
double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) noexcept;

/// Surface distance between two capsules (negative when they overlap).
double capsule_distance(const Capsule& a, const Capsule& b) noexcept;

}  // namespace cellsched
