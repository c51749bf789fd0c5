// Coordination by waiting (MODEL.md §3b): timelines with interlock waits, chosen by robot priority
// with delay insertion.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "cellsched/timeline.hpp"

namespace cellsched {

class CollisionChecker;

/// One interlock of a schedule in `wait` mode: `robot` holds at `visit` for wait_s beyond its
/// dwell, and leaves when robot `until_robot` departs from (or arrives at) visit `until_visit`.
struct Interlock {
  int robot = 0;
  int visit = 0;
  double wait = 0.0;
  int until_robot = 0;
  int until_visit = 0;
  bool until_depart = true;  ///< event "depart" (else "arrive")
};

/// What the delay insertion yields; buffers keep their capacity between calls.
struct WaitPlan {
  std::array<Timeline, kMaxRobots> timeline;          ///< with waits, each covering [0, T]
  std::array<std::vector<double>, kMaxRobots> wait;   ///< per visit: wait_i ≥ 0 (s)
  std::array<double, kMaxRobots> robot_cycle_time{};  ///< t_β with waits
  double cycle_time = 0.0;                            ///< T = max t_β
  std::vector<Interlock> interlocks;                  ///< every wait > 0, robot then visit order
  /// [b][i]: interval i of robot b's timeline, as placed, was checked whole and found clear of
  /// every robot fixed before it (the same interval pairs and windows as the full count), so the
  /// count of n_coll can skip it against them.
  std::array<std::vector<std::uint8_t>, kMaxRobots> known_clear;
  std::array<int, kMaxRobots> order{};  ///< the robots in priority order, highest first
  std::array<int, kMaxRobots> rank{};   ///< rank[order[r]] = r

  // Scratch of the insertion: per interval the visit whose event its end is, and the events of the
  // robots already fixed, by time.
  struct Event {
    double time;
    int robot, interval;
  };
  std::array<std::vector<int>, kMaxRobots> end_visit;
  std::vector<Event> events;
};

/// Priority with delay insertion (MODEL.md §3b) over the visit nodes of each of the cell's robots,
/// fixed in `order` (the robots, highest priority first; empty: config order, robot 0 highest).
/// Without a checker no robot waits.
void insert_waits(const Problem& problem, const CollisionChecker* checker,
                  std::span<const std::vector<int>> nodes, WaitPlan& plan,
                  std::span<const int> order = {});

/// Fills the waits of every visit of `s` by insert_waits in `s.priority`'s order and recomputes
/// its times; returns the interlocks. Without `checker` it builds its own (none when the cell's collisions are off).
std::vector<Interlock> coordinate(const Problem& problem, Schedule& s,
                                  const CollisionChecker* checker = nullptr);

}  // namespace cellsched
