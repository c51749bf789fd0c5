// Static obstacles of a cell (MODEL.md §3a): shapes placed in the world, the floor, and the gaps
// between a robot's link capsules and them.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "cellsched/geometry_shapes.hpp"
#include "cellsched/kinematics.hpp"

namespace cellsched {

/// Most obstacles of a cell, the floor included (the per-move memo holds a count in one byte).
inline constexpr int kMaxObstacles = 200;
/// Most triangles of one mesh obstacle.
inline constexpr std::size_t kMaxMeshTriangles = 1000000;
/// A gap below the clearance plus this counts as contact (MODEL.md §3: the 1 mm tolerance).
inline constexpr double kObstacleTolerance = 0.999e-3;

/// Kinds of obstacle shape (MODEL.md §3a).
enum class ShapeKind { box, sphere, capsule, cylinder, mesh };

/// One static obstacle.
struct Obstacle {
  std::string name;
  Pose pose = Pose::Identity();              ///< world ← obstacle
  ShapeKind kind = ShapeKind::box;           ///< which of the fields below apply
  Vec3 size = Vec3::Zero();                  ///< box: full edge lengths along local x, y, z
  double radius = 0.0;                       ///< sphere, capsule, cylinder
  double length = 0.0;                       ///< capsule, cylinder: along local z, centred
  std::shared_ptr<const TriangleMesh> mesh;  ///< mesh: triangles in the local frame, scaled
  std::string mesh_file;                     ///< mesh: the path as the config gives it
  double mesh_scale = 1.0;                   ///< mesh: metres per file unit
  bool tool_may_touch = false;               ///< the tool capsule (P4P5) may touch it

  /// Surface distance from capsule c (world frame) to the obstacle; ≤ 0 where they meet.
  double distance(const Capsule& c) const noexcept;
};

/// The static environment: obstacles and the optional floor.
struct Environment {
  std::vector<Obstacle> obstacles;
  bool has_floor = false;
  double floor_z = 0.0;  ///< nothing but the base columns may go below it

  /// Obstacles plus the floor; index obstacles.size() is the floor.
  int count() const noexcept { return static_cast<int>(obstacles.size()) + (has_floor ? 1 : 0); }
  bool empty() const noexcept { return count() == 0; }
  /// Name of obstacle o ("floor" for the floor).
  std::string name(int o) const;
  /// Gap of link capsule `link` (0 column … 4 tool) to obstacle o; +∞ where exempt.
  double link_gap(int o, int link, const Capsule& c) const noexcept;
  /// Least gap of links 1…4 of an arm (world points P0…P5, radii) to obstacle o.
  double arm_gap(int o, const std::array<Vec3, kLinkPoints>& p,
                 const std::array<double, kLinks>& radius) const noexcept;
  /// First obstacle that links 1…4 touch within `clearance` (+ tolerance), or −1.
  int blocking(const std::array<Vec3, kLinkPoints>& p, const std::array<double, kLinks>& radius,
               double clearance) const noexcept;
};

}  // namespace cellsched
