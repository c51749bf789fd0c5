// The two-phase method, the paper's Table 1 baseline (MODEL.md §7): Cartesian split and tours
// first, then the configurations that minimise each robot's cycle time, then E with collisions.
#pragma once

#include <algorithm>
#include <span>
#include <vector>

#include "cellsched/config_choice.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::two_phase {

/// Phase 1 is exact (Held–Karp over Euclidean distances) up to this many tasks, heuristic beyond.
inline constexpr int kExactMaxTasks = 12;

/// Phase 1 result: per robot a closed visiting order from its lowest task (canonical direction);
/// with M > 2 robots a tour may be empty.
struct CartesianPlan {
  std::vector<std::vector<int>> tours;  ///< [robot]: task indices in visiting order
  std::vector<double> length;           ///< [robot]: closed Euclidean tour lengths (m)
  bool exact = false;                   ///< phase 1 solved to optimality
  double longest() const noexcept {
    return length.empty() ? 0.0 : *std::max_element(length.begin(), length.end());
  }
};

/// Phase 2 for one robot (shared with the memetic decoder, config_choice.hpp).
using cellsched::choose_configs;
using cellsched::ConfigPlan;

/// Closed Euclidean tour length through the task positions in this order (0 for one task).
double tour_length(const Problem& problem, std::span<const int> order);
/// Phase 1: exact for N ≤ kExactMaxTasks, else insertion + 2-opt with split moves.
CartesianPlan plan_cartesian(const Problem& problem);
/// Phase 1 by Held–Karp over all splits (N ≤ 16; exponential); M > 2: the subset DP over robots.
CartesianPlan plan_cartesian_exact(const Problem& problem);
/// Phase 1 heuristic (any N, any M).
CartesianPlan plan_cartesian_heuristic(const Problem& problem);
/// The two-phase schedule (times filled in).
Schedule schedule(const Problem& problem);
/// Phase 2 for a phase-1 plan; tasks a robot cannot reach become its unreachable tasks.
Schedule schedule(const Problem& problem, const CartesianPlan& plan);

/// What two_phase::solve yields.
struct Result {
  Schedule schedule;
  Evaluation evaluation;  ///< E with collisions (per the cell's collision.enabled)
  CartesianPlan plan;
  double wall_time_s = 0;
};
/// Both phases and the evaluation.
Result solve(const Problem& problem);

}  // namespace cellsched::two_phase
