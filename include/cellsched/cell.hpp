// A work cell: robots with their bases and tools, tasks, and the options of the objective
// (docs/model.md §2, §4, §8).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cellsched/kinematics.hpp"
#include "cellsched/obstacle.hpp"

namespace cellsched {

/// Robots a cell may have (MODEL.md §2): the paper's two up to eight.
inline constexpr int kMinRobots = 2;
inline constexpr int kMaxRobots = 8;

/// One arm placed in the world.
struct Robot {
  std::string name;
  RobotModel model;              ///< tool and link radii included
  Pose base = Pose::Identity();  ///< world ← robot base
  Joints home{};                 ///< rest pose when the robot is given no reachable task
};

/// One task point.
struct Task {
  int id = 0;
  Vec3 xyz = Vec3::Zero();  ///< world frame, metres
  Vec3 rpy = Vec3::Zero();  ///< radians; default (π, 0, 0): tool pointing down
  double dwell = 0.0;       ///< seconds
  /// Robots that may do the task: bit β for robot β (config order); `tasks[].robots`, default all.
  std::uint8_t allowed = 0xFF;
  bool allows(int robot) const noexcept { return (allowed >> robot) & 1u; }
  Pose pose() const noexcept { return make_pose(xyz, rpy); }
};

/// Collision model options.
struct CollisionOptions {
  bool enabled = true;
  double penalty = 5.0;    ///< ct of Eq. 7
  double clearance = 0.0;  ///< metres
};

/// How the robots' cycles avoid each other (MODEL.md §3b): `penalty`, the paper's free-running
/// timelines whose contacts are penalised, or `wait`, timelines with interlock waits.
enum class Coordination : std::uint8_t { penalty, wait };

/// A validated cell.
struct Cell {
  std::string name;
  std::vector<Robot> robots;  ///< kMinRobots…kMaxRobots, in config order
  std::vector<Task> tasks;    ///< N ≥ 2, unique ids
  CollisionOptions collision;
  Coordination coordination = Coordination::penalty;  ///< `coordination.mode`
  Environment environment;  ///< static obstacles and the floor (MODEL.md §3a)

  /// Index of the task with this id, or −1.
  int task_index(int id) const noexcept;
};

/// Task pose in the base frame of a robot.
Pose task_in_base(const Robot& r, const Task& t) noexcept;

}  // namespace cellsched
