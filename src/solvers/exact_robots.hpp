// Private to src/solvers/exact*.cpp, cells of M > 2 robots (MODEL.md §7): the subset DP over
// robots (T* and the bounds that prune partitions) and the partitions of the tasks into M sets,
// robots possibly empty, generated in batches of increasing relaxed bound.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cellsched/solvers/exact.hpp"
#include "exact_detail.hpp"

namespace cellsched::exact::detail {

/// Steps (set pairs S ⊆ U) of the subset DP over robots for M robots and N tasks.
double robot_dp_steps(int n_robots, int n_tasks) noexcept;
/// Bytes of the subset DP's tables (per robot f over every set, and the suffix minima).
std::size_t robot_dp_bytes(int n_robots, int n_tasks) noexcept;

/// The subset DP over robots: tour[β][S] = f_β(S) over every global task set (0 for S = ∅, +inf
/// where β cannot reach S), rest[k][U] = least longest tour when robots k…M−1 share the tasks of U.
struct RobotDp {
  std::vector<std::vector<double>> tour;
  std::vector<std::vector<double>> rest;  ///< [k] for k ≥ 1; rest[M−1] is tour[M−1]
  std::vector<std::uint32_t> reach;       ///< [β]: tasks robot β reaches
  double optimum = kInf;                  ///< rest_0(all tasks): T* up to the tables' round-off
  /// Robots' tours over S ∩ reach instead (a task given to a robot that cannot reach it is
  /// dropped from its tour), so `optimum` bounds T of every schedule, unreachable ones included.
  bool drop_unreachable = false;
};

/// Builds the DP from the robots' Held–Karp tables, in parallel (inside an arena of `threads`).
RobotDp robot_dp(const std::vector<HeldKarp>& hk, int n_tasks, bool drop_unreachable, int threads);

/// The partitions (S_0, …, S_{M−1}) with max_β f_β(S_β) finite, in increasing bound (ties in the
/// order of a fixed depth-first walk), produced in batches [lo, hi) of growing width.
class PartitionBatches {
 public:
  explicit PartitionBatches(const RobotDp& dp, int n_tasks);

  /// Key lower(bound) of the next partition when a batch holds it; else a lower bound on the
  /// key of every partition not yet produced (+inf: none left).
  double key() const noexcept;
  /// Whether the next partition is in the current batch (else next_batch() must run first).
  bool ready() const noexcept { return next_ < bounds_.size(); }
  /// Generates the next batch (call when !ready() and key() is finite).
  void next_batch();
  /// The next partition's sets (M masks), then moves past it. Requires ready().
  const std::uint32_t* pop() noexcept { return &sets_[(next_++) * robots_]; }
  std::size_t memory_bytes() const noexcept {
    return bounds_.capacity() * sizeof(double) + sets_.capacity() * sizeof(std::uint32_t) +
           order_.capacity() * sizeof(std::uint32_t);
  }

 private:
  /// Depth-first walk of robot k's sets of the tasks U, with the longest tour so far `so_far`.
  void collect(int k, std::uint32_t tasks, double so_far);
  void emit(double bound);

  const RobotDp& dp_;
  int robots_;
  std::uint32_t full_;
  double lo_ = -kInf, hi_ = -kInf;   ///< the current batch's range of bounds
  double width_;                     ///< the next batch's width (doubles each batch)
  double beyond_ = kInf;             ///< least bound at or above hi_ (the next batch's start)
  bool capped_ = false;              ///< the walk stops when the batch grows too large
  bool overflow_ = false;            ///< it did: the batch is redone narrower
  std::vector<std::uint32_t> path_;  ///< the walk's sets so far
  std::vector<double> bounds_;       ///< the batch's bounds, sorted
  std::vector<std::uint32_t> sets_;  ///< [i·M + β]
  std::vector<std::uint32_t> order_;
  std::size_t next_ = 0;
};

}  // namespace cellsched::exact::detail
