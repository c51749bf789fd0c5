// Per-robot timelines (MODEL.md §3): each robot's cycle [0, T] as a sequence of intervals (dwells,
// moves, the final rest), built from its visit nodes and the move-time tables.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "cellsched/schedule.hpp"

namespace cellsched {

/// One timeline interval: a dwell or rest at node `from` when from == to, else a move from → to.
struct TimelineInterval {
  double start = 0.0;  ///< seconds from the cycle start
  double end = 0.0;    ///< seconds; end > start (zero-length intervals are left out)
  int from = 0;        ///< node at `start` (RobotTables numbering: task·8 + config, home = N·8)
  int to = 0;          ///< node at `end`

  bool is_static() const noexcept { return from == to; }
  bool operator==(const TimelineInterval&) const = default;
};

/// A robot's timeline: its positive-length intervals in time order, covering [0, T].
using Timeline = std::vector<TimelineInterval>;

/// World link points P0…P5 of a robot at time t of interval `iv` (joints linear in time).
std::array<Vec3, kLinkPoints> world_link_points_at(const Problem& problem, int robot,
                                                   const TimelineInterval& iv, double t);

/// Cycle time t_β of a tour of visit nodes (Eq. 4), bit for bit as compute_times() gives it;
/// `waits` (empty: none) per visit as in MODEL.md §3b.
double tour_cycle_time(const Problem& problem, int robot, std::span<const int> nodes,
                       std::span<const double> waits = {});

/// Appends the closed tour `nodes` and a rest at its first node (or home) until T; returns t_β.
/// With `waits` (per visit; empty: none) each hold [a_i, d_i] is one interval (MODEL.md §3b).
double append_timeline(const Problem& problem, int robot, std::span<const int> nodes,
                       double cycle_time, Timeline& out, std::span<const double> waits = {});

/// Timelines of every robot of a schedule (visit nodes from the tours, times recomputed).
std::vector<Timeline> build_timelines(const Problem& problem, const Schedule& s);

}  // namespace cellsched
