// Continuous check of robots against the static obstacles and the floor (MODEL.md §3a): which
// obstacles a move or a still interval touches, memoised per move and per node.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "cellsched/collision.hpp"

namespace cellsched {

/// Counts obstacle collisions n_obst; const and thread-safe, memoises lazily what it computes.
class ObstacleChecker {
 public:
  /// Uses `checker`'s speed bounds and kinematics (both kept by reference).
  ObstacleChecker(const Problem& problem, const CollisionChecker& checker);
  ~ObstacleChecker();
  ObstacleChecker(const ObstacleChecker&) = delete;
  ObstacleChecker& operator=(const ObstacleChecker&) = delete;

  /// Σ over the intervals of a robot's timeline of the obstacles each touches.
  int count(int robot, std::span<const TimelineInterval> timeline) const;
  /// Obstacles touched by the move (or, from == to, the still pose) between two nodes, memoised.
  int interval_count(int robot, int from, int to) const;
  /// Whether interval `iv` of `robot` touches obstacle o; `t_contact`: an instant of contact.
  bool touches(int robot, const TimelineInterval& iv, int o, double* t_contact = nullptr) const;

 private:
  /// Obstacles touched by a move: one sample at its mid-time settles most link–obstacle pairs.
  int move_count(int robot, const TimelineInterval& iv) const;
  /// Whether link l touches obstacle o during the move iv (conservative advancement).
  bool link_touches(int robot, const TimelineInterval& iv, int o, int l, double speed,
                    double* t_contact) const;

  /// Instants of the grid a move's open pairs try before their own advancement.
  static constexpr int kGridSamples = 8;
  /// Whether link l (radius, speed bound × cell half-width `sweep`) stays clear of obstacle o
  /// over the whole move by the grid samples alone (false: undecided, not contact).
  bool grid_clears(int o, int l,
                   const std::array<std::array<Vec3, kLinkPoints>, kGridSamples>& grid,
                   double radius, double sweep) const noexcept;
  /// A lower bound of the gap − clearance of capsule c to obstacle o (bounding sphere or axis).
  double lower_gap(int o, const Capsule& c) const noexcept;

  const Problem& problem_;
  const CollisionChecker& checker_;
  double clearance_ = 0.0;
  int n_nodes_ = 0;  ///< 8N + 1 per robot (home last)
  /// [o]: world centre and radius of a sphere holding obstacle o (radius +∞: none, the floor).
  std::vector<Vec3> bound_centre_;
  std::vector<double> bound_radius_;
  /// [o]: capsules and cylinders: world axis ends and radius (their capsule bounds them tighter).
  std::vector<Capsule> bound_axis_;
  /// [robot][from·n_nodes + to]: 0 not yet known, else 1 + obstacles touched (empty: no memo).
  std::vector<std::unique_ptr<std::atomic<std::uint8_t>[]>> memo_;
};

}  // namespace cellsched
