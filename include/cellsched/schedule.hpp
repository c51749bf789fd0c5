// The paper's chromosome (MODEL.md §5) and the decoded schedule: per robot, the visits in order
// with task, configuration and arrival time.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cellsched/problem.hpp"

namespace cellsched {

/// The chromosome (MODEL.md §5): a task permutation and a 3-bit configuration gene per position,
/// then the split. Two robots: the paper's N − 2 split bits. M > 2 robots: one robot gene per
/// position, in 0…M−1; robot β visits the positions whose gene is β, in sequence order.
struct Chromosome {
  std::vector<int> seq;             ///< task indices 0…N−1
  std::vector<std::uint8_t> cfg;    ///< genes 0…7, cfg[i] belongs to seq[i]
  std::vector<std::uint8_t> split;  ///< M = 2: N − 2 bits (0/1); M > 2: N robot genes 0…M−1
  /// `wait` mode only (else empty): the robots' priority order, M − 1 genes with the split's
  /// values, gene j taken modulo M − j as a Lehmer digit (MODEL.md §5; all 0: config order).
  std::vector<std::uint8_t> priority;

  int n1() const noexcept;  ///< two robots: tasks of robot 1, N1 = ones(split) + 1
  bool operator==(const Chromosome&) const = default;
};

/// Length of the split part and values of one of its genes, for M robots and N tasks.
struct SplitShape {
  int length = 0;
  int values = 2;
};
constexpr SplitShape split_shape(int n_robots, int n_tasks) noexcept {
  return n_robots == 2 ? SplitShape{n_tasks - 2, 2} : SplitShape{n_tasks, n_robots};
}

/// Priority genes of a chromosome: M − 1 in `wait` mode with collisions checked, else none.
int priority_length(const Problem& problem) noexcept;
/// The robot order (highest priority first) that priority genes stand for; none: config order.
std::vector<int> priority_order(std::span<const std::uint8_t> genes, int n_robots);
/// The same into `order` (its size is M), allocating nothing.
void priority_order(std::span<const std::uint8_t> genes, std::span<int> order);
/// The genes (each below M − j) of a robot order; the inverse of priority_order.
std::vector<std::uint8_t> priority_genes(std::span<const int> order);

/// One visit of a tour.
struct Visit {
  int task = 0;         ///< task index (not id)
  int config = 0;       ///< configuration index 0…7
  double arrive = 0.0;  ///< arrival time (s) from the cycle start; the dwell starts here
  double wait = 0.0;    ///< held after the dwell before departing (s, ≥ 0; MODEL.md §3b)
  /// Departure time d = a + dwell + wait.
  double depart(const Problem& problem) const noexcept {
    return arrive + problem.dwell(task) + wait;
  }
};

/// One robot's closed tour. The return to the first visit is implied.
struct RobotTour {
  std::vector<Visit> visits;           ///< reachable tasks, in visiting order
  std::vector<int> unreachable_tasks;  ///< assigned tasks this robot cannot reach
  double cycle_time = 0.0;             ///< t_β: moves + dwells (Eq. 4)
};

/// A decoded schedule: one tour per robot, in config order.
struct Schedule {
  std::vector<RobotTour> tours;
  /// The visits' waits are as written (`evaluate` given depart_s), not chosen in `wait` mode.
  bool waits_given = false;
  /// `wait` mode: the robots in priority order, highest first (MODEL.md §3b); empty: config order.
  std::vector<int> priority;
  double cycle_time() const noexcept;  ///< T = max_β t_β (Eq. 5)
};

/// Decodes a chromosome (MODEL.md §5), with arrival times and t_β filled in.
Schedule decode(const Problem& problem, const Chromosome& c);
/// Recomputes arrival times and cycle times of every tour from its visits and their waits.
void compute_times(const Problem& problem, Schedule& s);
/// A chromosome that decodes to this schedule: tours in robot order, each robot's unreachable
/// tasks after its visits. Two robots: each needs a task (std::invalid_argument otherwise).
Chromosome encode(const Problem& problem, const Schedule& s);

}  // namespace cellsched
