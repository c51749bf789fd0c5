// A lower bound on the cycle time of every schedule, for any N and any M (MODEL.md §7,
// `relaxed_lower_bound_s`): half-sums of the two cheapest incident moves under node penalties,
// a Lagrangian split.
#pragma once

#include <cstdint>
#include <vector>

#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::bound {

/// Relative slack taken off the bound for the round-off of its sums, or the computed round-off
/// bound where that is larger (MODEL.md §7).
inline constexpr double kSlack = 1e-9;

/// What relaxed_lower_bound yields.
struct Result {
  double cycle_time = 0;            ///< every reachable schedule has T ≥ this (s); so T* ≥ it
  double dwell_bound = 0;           ///< the largest dwell (s), one of the terms
  std::vector<double> multipliers;  ///< [robot]: λ of the binding case (0 for robots left out)
  double wall_time_s = 0;           ///< time taken
};

/// Node penalties of the weights (MODEL.md §7): none, by subgradient steps on each robot's weights
/// of every task it reaches, or on the split's Lagrangian (all robots and λ together).
enum class Penalty { none, each_robot, split };

/// w[β][p]: dwell_p + the least over V(β, p) of half the two cheapest moves to distinct tasks β
/// reaches (+inf where β cannot reach p or reaches fewer than 3 tasks). [robot · N + task].
/// With penalties: moves into node (q, c) priced τ + π_β(q, c), minus π_β(p, c) at p's own node.
/// `round_off`, if given, gets a bound on the float error of any case's sum of them (s);
/// `left_out`: the robots the split's penalties leave out (a case of §7).
std::vector<double> task_weights(const Problem& problem, Penalty mode, double* round_off = nullptr,
                                 std::uint32_t left_out = 0);
/// min over the cases of robots left out of max over λ of L(K, λ) for one weight table
/// (MODEL.md §7, before the slack); `lambda` gets the binding case's λ.
double split_bound(const std::vector<double>& w, int n, int m, std::vector<double>& lambda);
/// The bound of MODEL.md §7 (cheap: 300 + 600 steps of O(M·N·64·min(N, 16)) for the penalties,
/// 600 more per further case tuned (at most 8), O(2^M · N · M · 200) for the cases' λ).
Result relaxed_lower_bound(const Problem& problem);
/// A quick valid schedule for any N (exact --bound-only): each task, in id order, to the robot
/// reaching it with the least weight so far (M = 2: each robot keeps a task), best configurations.
Schedule balanced_schedule(const Problem& problem);

}  // namespace cellsched::bound
