// Reference solvers of MODEL.md §7: the relaxed optimum T* (collisions ignored) by Held–Karp per
// robot (and a subset DP over robots for M > 2), and the exact optimum under the collision model
// by enumerating schedules in increasing cycle time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::exact {

/// Largest N the solver accepts at all (task sets are 32-bit masks; memory is the real limit).
inline constexpr int kMaxTasks = 24;
/// Default --max-memory: 8 GiB.
inline constexpr std::size_t kDefaultMaxMemory = std::size_t{8} << 30;
/// Steps of the subset DP over robots (M > 2) per second of --budget a cell may need at most.
inline constexpr double kRobotDpStepsPerSecond = 1e8;
/// Relative slack on single-precision DP values used as lower bounds (round-off is below 3·10⁻⁶).
inline constexpr double kBoundSlack = 1e-5;

/// Counts collisions of a complete schedule. Must be thread-safe (called from several threads).
using CollisionCount = std::function<int(const Schedule&)>;

/// Solver settings.
struct Options {
  double budget_s = 60.0;                      ///< wall-time budget (s), tables included; 0 = none
  /// Work budget: the search stops (StopReason::budget) once this many schedules were checked,
  /// at the next batch boundary, whatever the threads; 0 = none.
  std::uint64_t max_schedules = 0;
  std::size_t max_memory = kDefaultMaxMemory;  ///< DP tables + search state (bytes)
  int threads = 0;                             ///< 0 = all cores
  CollisionCount collisions;                   ///< empty = the cell's BatchEvaluator
  std::vector<Schedule> incumbents;     ///< known schedules (the GA's); incomplete ones ignored
  bool use_two_phase_incumbent = true;  ///< add the two-phase schedule to the incumbents
};

/// Bytes the tables of every robot need (M > 2: with the subset DP over robots), before allocating.
std::size_t dp_memory_bytes(const Problem& problem) noexcept;
/// Throws InputError unless at most kMaxTasks tasks, tables within `max_memory`, each of two
/// robots reaching a task, and (M > 2, budget_s > 0) a subset DP within budget_s at
/// kRobotDpStepsPerSecond.
void check_solvable(const Problem& problem, std::size_t max_memory, double budget_s = 0);

/// Held–Karp tables of one robot, reachable tasks only: path times D[S][j][l][c], tour times f(S).
class HeldKarp {
 public:
  /// Computes the tables; `threads` 0 = all cores. Call check_solvable first.
  HeldKarp(const Problem& problem, int robot, int threads = 0);
  /// The tables of one tour (the memetic preset's exact tour re-optimisation, MODEL.md §6a): over
  /// `tasks` only (each reachable by the robot, at most kMaxTasks, any task index), on the calling
  /// thread, no moves left out for obstacles. Only tour() answers on them.
  HeldKarp(const Problem& problem, int robot, std::span<const int> tasks);

  int robot() const noexcept { return robot_; }
  /// Mask of the tasks this robot can reach.
  std::uint32_t reachable_mask() const noexcept { return reachable_; }
  /// f_β(S) (s): least closed-tour cycle time over S (0: empty S; +inf: an unreachable task in S).
  double tour_time(std::uint32_t set) const noexcept;
  /// D[S][j][l][c] (s, moves only); +inf where no such path exists. Requires j ∈ S, j ≠ min(S).
  float path_time(std::uint32_t set, int last_task, int last_config,
                  int start_config) const noexcept;
  /// Least closed-tour move time over S that starts at min(S) in configuration c (no dwell).
  double closed_time(std::uint32_t set, int start_config) const noexcept;
  /// One optimal closed tour over S (visits from min(S)), times filled; empty when none exists.
  RobotTour optimal_tour(const Problem& problem, std::uint32_t set) const;
  /// One optimal closed tour over every task of the tables (visits from the first task given),
  /// times filled: what optimal_tour gives for all of them.
  RobotTour tour(const Problem& problem) const;
  /// Whether the move between task nodes p·8 + k (from → to) is left out of the tables: it
  /// touches a static obstacle both ways (MODEL.md §7, obstacles).
  bool excluded(int from, int to) const noexcept {
    return !excluded_.empty() && excluded_[static_cast<std::size_t>(from) * n_task_nodes_ + to];
  }
  /// Least τ(u → v) + τ(v → u) + both tasks' dwells over the excluded moves u → v: a cycle time
  /// that every tour using one reaches; +inf when none is excluded.
  double excluded_floor() const noexcept { return excluded_floor_; }
  /// Bytes held by the tables.
  std::size_t memory_bytes() const noexcept;

 private:
  /// The moves between valid nodes of distinct reachable tasks that touch an obstacle both ways,
  /// where the cell checks collisions and has obstacles (inside the caller's task arena).
  void exclude_obstacle_moves(const Problem& problem);
  /// Local indices, valid nodes (configurations) and dwell times of `tasks` (reachable ones).
  void index_tasks(const Problem& problem, std::span<const int> tasks);
  /// The tour of local set `local` (nonempty), read back out of D.
  RobotTour local_tour(const Problem& problem, std::uint32_t local) const;
  /// τ between every two valid nodes (single precision).
  void fill_move_times(const RobotTables& t);
  /// Offsets of every D[S], and D and f unset.
  void allocate_tables();
  /// D by the recurrence, sets in increasing size (inside the caller's task arena, or serial).
  void run_recurrence(bool parallel = true);
  /// f(S) for every local set from D (inside the caller's task arena).
  void fill_tour_times();
  /// f(S) of one local set.
  double tour_local(std::uint32_t local_set) const noexcept;
  /// The first start configuration with the least closed time over a local set; −1 when none.
  int least_start_config(std::uint32_t local_set) const noexcept;
  /// (local task, valid node) of S∖{min S} with the first least D[S][·][·][lane] + τ(· → to).
  std::pair<int, int> best_predecessor(std::uint32_t local_set, int lane, int to) const noexcept;
  /// The optimal path back from (j, v_j) to the start, its visits appended last to first.
  void trace_back(std::uint32_t local_set, int lane, int j, int v_j,
                  std::vector<Visit>& reversed) const;
  std::uint32_t to_local(std::uint32_t set) const noexcept;
  int n_configs(int local_task) const noexcept {
    return first_node_[local_task + 1] - first_node_[local_task];
  }
  /// τ between two valid nodes.
  float move_time(int from, int to) const noexcept {
    return tau_[static_cast<std::size_t>(from) * first_node_.back() + to];
  }
  /// Index of D[S][j][·][·] in path_: the valid nodes of S∖{min S} before j, times the lanes.
  std::size_t block(std::uint32_t local_set, int local_last) const noexcept;
  /// closed_time for a local set.
  double closed_local(std::uint32_t local_set, int start_config) const noexcept;

  int robot_ = 0;
  int n_local_ = 0;
  std::uint32_t reachable_ = 0;
  std::vector<int> local_of_;            ///< [global task]: local index or −1
  std::vector<int> global_of_;           ///< [local task]: global task index
  std::vector<int> first_node_;          ///< [local task]: its first valid node; [n] = node count
  std::vector<std::uint8_t> config_of_;  ///< [valid node]: configuration index
  std::vector<std::int16_t> lane_of_;  ///< [local task · 8 + k]: index of k among V(task), or −1
  std::vector<float> tau_;             ///< [valid node · nodes + valid node]: τ
  std::vector<double> dwell_;          ///< [local task]
  std::vector<std::uint64_t> offset_;  ///< [local set]: first value of D[S]
  std::vector<float> path_;            ///< D
  std::vector<double> tour_;           ///< [local set]: f(S)
  int n_task_nodes_ = 0;               ///< 8N
  std::vector<std::uint8_t> excluded_;  ///< [from · 8N + to] (task nodes); empty: none excluded
  double excluded_floor_ = std::numeric_limits<double>::infinity();
};

/// Why the search stopped.
enum class StopReason {
  optimal,    ///< no unchecked schedule can beat the written one
  exhausted,  ///< every schedule was checked
  budget,     ///< --budget ran out
  memory,     ///< the search state reached --max-memory
};
/// "optimal", "exhausted", "budget", "memory".
std::string to_string(StopReason r);

/// What exact::solve yields.
struct Result {
  Schedule schedule;                 ///< the written schedule (least E found)
  Evaluation evaluation;             ///< its E, T, n_coll, n_unreach
  Schedule relaxed_schedule;         ///< a schedule attaining T* (collisions ignored)
  double relaxed_optimum = 0;        ///< T* (s)
  double lower_bound = 0;            ///< every reachable schedule with T below this collides (s)
  double objective_lower_bound = 0;  ///< proven lower bound on E over all schedules
  bool certified = false;            ///< the written schedule is proven optimal in E
  StopReason stop = StopReason::optimal;
  std::uint64_t schedules_checked = 0;  ///< complete schedules whose collisions were counted
  std::uint64_t tours_enumerated = 0;   ///< closed tours (one start, one direction) generated
  std::uint64_t partitions_opened = 0;  ///< task splits whose tours were enumerated
  std::size_t dp_memory_bytes = 0;      ///< Held–Karp tables of every robot (+ the robot DP)
  std::size_t search_memory_bytes = 0;  ///< peak search state
  double dp_time_s = 0;      ///< Held–Karp tables (M > 2: the robot DP is in search_time_s)
  double search_time_s = 0;  ///< wall time of the enumeration
  int threads = 0;           ///< worker threads used
};

/// T* only: the tables and the best partition (collisions ignored). Exact in double precision.
Result relaxed_optimum(const Problem& problem, const Options& options = {});
/// The exact optimum under the collision model (MODEL.md §7), within the budget.
Result solve(const Problem& problem, const Options& options = {});

}  // namespace cellsched::exact
