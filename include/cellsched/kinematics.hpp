// Ortho-parallel 6R arms with a spherical wrist: parameters, forward and closed-form inverse
// kinematics (Brandstötter, Angerer, Hofbaur 2014), link points (MODEL.md §1).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cellsched/geometry.hpp"

namespace cellsched {

inline constexpr int kJoints = 6;
inline constexpr int kConfigs = 8;
inline constexpr int kLinkPoints = 6;
inline constexpr int kLinks = 5;

/// Joint values in radians, in the robot's own convention (before offsets and signs).
using Joints = std::array<double, kJoints>;

/// The seven OPW parameters plus the mapping θ = q·sign − offset to the paper's angles.
struct OpwParameters {
  double a1 = 0, a2 = 0, b = 0, c1 = 0, c2 = 0, c3 = 0, c4 = 0;
  std::array<double, kJoints> offsets{};  ///< radians
  std::array<double, kJoints> sign_corrections{1, 1, 1, 1, 1, 1};
};

/// Everything cellsched knows about one arm type.
struct RobotModel {
  std::string name;
  OpwParameters opw;
  std::array<double, kJoints> joint_min{};                               ///< radians
  std::array<double, kJoints> joint_max{};                               ///< radians
  std::array<double, kJoints> joint_speed{};                             ///< rad/s, all > 0
  Pose tool = Pose::Identity();                                          ///< flange → TCP
  std::array<double, kLinks> link_radius{0.10, 0.08, 0.07, 0.05, 0.03};  ///< metres
  bool has_puma_labels = false;  ///< configuration labels run, rdn, … apply
};

/// The built-in model of that name (`puma560`, `abb_irb2400`, `kuka_kr6_r700`), if any.
std::optional<RobotModel> builtin_model(std::string_view name);
/// Names of all built-in models.
std::vector<std::string> builtin_model_names();
/// Default tool: TCP 0.10 m along the flange z axis.
Pose default_tool() noexcept;

/// Corke's label for configuration index k of a PUMA-labelled model ("run", "rdn", …).
std::string_view puma_label(int k) noexcept;

/// Paper angles θ from joint values q.
Joints paper_angles(const OpwParameters& p, const Joints& q) noexcept;

/// Flange pose in the robot's base frame.
Pose fk_flange(const RobotModel& m, const Joints& q) noexcept;
/// TCP pose (flange · tool) in the base frame.
Pose fk_tcp(const RobotModel& m, const Joints& q) noexcept;
/// The six link points P0…P5 in the base frame (MODEL.md §1, link model).
std::array<Vec3, kLinkPoints> link_points(const RobotModel& m, const Joints& q) noexcept;

/// All eight IK solutions of a TCP pose in contract index order; invalid ones are marked.
struct IkSolutions {
  std::array<Joints, kConfigs> joints{};   ///< normalised into the limits when valid
  std::array<bool, kConfigs> valid{};      ///< real and inside the joint limits
  std::array<bool, kConfigs> reachable{};  ///< real (before the joint-limit check)
};

/// Raw, unnormalised OPW solutions of a flange pose (θ4 = 0 at a singular wrist); NaN if not real.
std::array<Joints, kConfigs> ik_flange_raw(const OpwParameters& p, const Pose& flange) noexcept;
/// IK for a TCP pose: every solution normalised into the joint limits or marked invalid.
IkSolutions ik(const RobotModel& m, const Pose& tcp) noexcept;

/// Normalises q into the joint limits (docs/model.md §1); false where some joint cannot be.
bool normalise_joints(const RobotModel& m, Joints& q) noexcept;

/// Time of a straight joint-space move from a to b: max_j |b_j − a_j| / ω_j (Eq. 2, 3).
double move_time(const RobotModel& m, const Joints& a, const Joints& b) noexcept;

}  // namespace cellsched
