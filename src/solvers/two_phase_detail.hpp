// Private to src/solvers/two_phase*.cpp: phase 1's Euclidean tools (distances, tour lengths,
// local search on one tour, the Held–Karp path table, the split ranking), shared by the two-robot
// phase 1 (two_phase.cpp) and the M-robot one (two_phase_multi.cpp).
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <span>
#include <tuple>
#include <vector>

#include "cellsched/problem.hpp"
#include "cellsched/solvers/two_phase.hpp"

namespace cellsched::two_phase::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
/// Smallest length change (m) a local-search move must gain to be taken.
inline constexpr double kImprovement = 1e-12;

/// Euclidean distances between task positions, [p·N + q].
std::vector<double> distance_table(const Problem& problem);
/// Closed length of an order over the distance table (0 for fewer than two tasks).
double closed_length(const std::vector<double>& d, int n, std::span<const int> order);
/// Rotates a closed order to start at its lowest task; for ≥ 3 tasks the second task is the lower
/// of the start's two neighbours.
void canonicalise(std::vector<int>& order);
/// Number of tasks of `order` that robot b cannot reach.
int count_unreachable(const Problem& problem, int b, std::span<const int> order);

/// Ranking of a split: unreachable assignments, longest tour, total length.
using SplitKey = std::tuple<int, double, double>;
/// The ranking of a plan.
SplitKey split_key(const Problem& problem, const CartesianPlan& plan);
/// a ranks before b (lengths compared with kImprovement).
bool better(const SplitKey& a, const SplitKey& b);

/// Cheapest insertion of task p into a closed order.
void insert_cheapest(const std::vector<double>& d, int n, std::vector<int>& order, int p);
/// 2-opt and or-opt (segments of 1…3 tasks, both orientations) until no move gains.
void improve(const std::vector<double>& d, int n, std::vector<int>& t);
/// A good closed tour over a set of tasks: cheapest insertion from the lowest task, then improve.
std::vector<int> build_tour(const std::vector<double>& d, int n, std::vector<int> tasks);
/// The plan of these tours, each canonicalised, with their lengths.
CartesianPlan make_plan(const std::vector<double>& d, int n, std::vector<std::vector<int>> tours,
                        bool exact);

/// g[S·n + j]: the shortest Euclidean path from min(S) through the task set S ending at j.
class PathTable {
 public:
  PathTable(const std::vector<double>& d, int n)
      : d_(d), n_(n), g_(static_cast<std::size_t>(std::size_t{1} << n) * n, kInf) {
    const std::uint32_t full = (std::uint32_t{1} << n) - 1;
    for (int s = 0; s < n; ++s) g_[(std::size_t{1} << s) * n + s] = 0.0;
    for (std::uint32_t set = 1; set <= full; ++set) {
      if (std::popcount(set) < 2) continue;
      const int s = std::countr_zero(set);
      for (int j = s + 1; j < n; ++j) {
        if (!(set >> j & 1)) continue;
        const std::uint32_t prev = set & ~(std::uint32_t{1} << j);
        double best = kInf;
        for (int i = s; i < n; ++i)
          if (prev >> i & 1) best = std::min(best, g(prev, i) + d_[i * n + j]);
        g_[std::size_t{set} * n + j] = best;
      }
    }
  }

  /// The shortest closed tour over the set (0 for fewer than two tasks).
  double length(std::uint32_t set) const {
    if (std::popcount(set) < 2) return 0.0;
    const int s = std::countr_zero(set);
    double best = kInf;
    for (int j = s + 1; j < n_; ++j)
      if (set >> j & 1) best = std::min(best, g(set, j) + d_[j * n_ + s]);
    return best;
  }

  /// One shortest closed tour over the set, from min(S) (the first least at every step).
  std::vector<int> tour(std::uint32_t set) const {
    std::vector<int> order;
    const int s = std::countr_zero(set);
    if (std::popcount(set) < 2) return std::vector<int>{s};
    const double total = length(set);
    int j = -1;
    for (int k = s + 1; k < n_ && j < 0; ++k)
      if ((set >> k & 1) && g(set, k) + d_[k * n_ + s] == total) j = k;
    while (set != (std::uint32_t{1} << s)) {
      order.push_back(j);
      const std::uint32_t prev = set & ~(std::uint32_t{1} << j);
      const double here = g(set, j);
      int i = -1;
      for (int k = s; k < n_ && i < 0; ++k)
        if ((prev >> k & 1) && g(prev, k) + d_[k * n_ + j] == here) i = k;
      set = prev;
      j = i;
    }
    order.push_back(s);
    std::reverse(order.begin(), order.end());
    return order;
  }

 private:
  double g(std::uint32_t set, int j) const { return g_[std::size_t{set} * n_ + j]; }

  const std::vector<double>& d_;
  int n_;
  std::vector<double> g_;
};
/// Takes the changed tours as the plan when they rank better; returns whether they did.
bool take_if_better(const Problem& problem, const std::vector<double>& d, int n,
                    const std::vector<std::vector<int>>& tours, CartesianPlan& plan, SplitKey& key);

/// Phase 1 for M > 2 robots by the subset DP over robots (N ≤ 16; robots may stay empty).
CartesianPlan plan_multi_exact(const Problem& problem);
/// Phase 1 for M > 2 robots: nearest-base and angular-arc starts, each improved by relocations
/// and swaps between robots; the best.
CartesianPlan plan_multi_heuristic(const Problem& problem);

}  // namespace cellsched::two_phase::detail
