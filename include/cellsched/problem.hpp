// Everything precomputed from a Cell once: valid IK configurations and their joints per robot and
// task, gene resolution, and the move-time tables τ_β (MODEL.md §2, §5). Immutable after
// construction and shared by every thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cellsched/cell.hpp"

namespace cellsched {

/// Bytes of one robot's move-time table τ_β for n tasks: (8n)² doubles (MODEL.md §8).
constexpr std::size_t move_table_bytes(int n_tasks) noexcept {
  const std::size_t nodes = static_cast<std::size_t>(n_tasks) * kConfigs;
  return nodes * nodes * sizeof(double);
}

/// Most tasks a cell may have: the move-time tables take 2·(8N)²·8 bytes, 1 GiB at N = 1024.
inline constexpr int kMaxTasks = 1024;
/// Memory the move-time tables of a cell (all its robots) may take at most.
inline constexpr std::size_t kMaxMoveTablesBytes = std::size_t{1} << 30;
static_assert(2 * move_table_bytes(kMaxTasks) <= kMaxMoveTablesBytes);

/// Sentinel for "this robot cannot reach this task in any configuration".
inline constexpr std::uint8_t kNoConfig = 0xFF;

/// Per-robot tables. A node is (task p, config k) with index p·8 + k; node N·8 is the home pose.
/// Configurations a robot may not use at a task it may not do (tasks[].robots) count as invalid.
struct RobotTables {
  int n_tasks = 0;
  std::vector<std::uint8_t> valid;    ///< [p·8 + k]: configuration k valid at task p
  std::vector<std::uint8_t> resolve;  ///< [p·8 + g]: configuration chosen by gene g, or kNoConfig
  std::vector<Joints> joints;         ///< [node]: joint values (rad); home at index N·8
  std::vector<double> move_time;      ///< [from_node·(8N) + to_node]: τ between task nodes (s)
  std::vector<std::uint8_t> n_valid;  ///< [p]: number of valid configurations at task p
  /// [p·8 + k]: obstacle that a configuration valid by IK touches there (MODEL.md §3a), or −1.
  std::vector<std::int16_t> blocked_by;

  int node(int task, int config) const noexcept { return task * kConfigs + config; }
  int home_node() const noexcept { return n_tasks * kConfigs; }
  bool reachable(int task) const noexcept { return n_valid[task] > 0; }
  double tau(int from_node, int to_node) const noexcept {
    return move_time[static_cast<std::size_t>(from_node) *
                         (static_cast<std::size_t>(n_tasks) * kConfigs) +
                     static_cast<std::size_t>(to_node)];
  }
};

/// The optimisation problem of a cell.
class Problem {
 public:
  /// Throws std::length_error for more than kMaxTasks tasks, before allocating any table.
  explicit Problem(const Cell& cell);

  const Cell& cell() const noexcept { return cell_; }
  int n_tasks() const noexcept { return static_cast<int>(cell_.tasks.size()); }
  int n_robots() const noexcept { return static_cast<int>(cell_.robots.size()); }
  const RobotTables& robot(int b) const noexcept { return tables_[b]; }
  double dwell(int task) const noexcept { return dwell_[task]; }
  /// Robot of robot gene g (M > 2, MODEL.md §5) at task p: the first of g, g+1, … (mod M) that
  /// reaches p (allowed, some valid configuration); g itself when none does.
  int resolve_robot(int task, int gene) const noexcept {
    return robot_resolve_[static_cast<std::size_t>(task) * kMaxRobots + gene];
  }
  /// Sum of all dwell times.
  double total_dwell() const noexcept { return total_dwell_; }

 private:
  Cell cell_;
  std::vector<RobotTables> tables_;
  std::vector<double> dwell_;
  std::vector<std::uint8_t> robot_resolve_;  ///< [p·kMaxRobots + g], genes g < M
  double total_dwell_ = 0;
};

}  // namespace cellsched
