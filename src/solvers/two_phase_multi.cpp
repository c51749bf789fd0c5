// Phase 1 of the two-phase method for M > 2 robots (MODEL.md §7): the tasks split into M closed
// Euclidean tours (a robot may get none) minimising the longest, then the total length; exact by
// a subset DP over robots for small N, else a nearest-base start improved by moves between robots.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "two_phase_detail.hpp"

namespace cellsched::two_phase::detail {

namespace {

/// Tasks each robot reaches, as masks.
std::vector<std::uint32_t> reach_masks(const Problem& problem) {
  std::vector<std::uint32_t> reach(problem.n_robots(), 0);
  for (int b = 0; b < problem.n_robots(); ++b)
    for (int p = 0; p < problem.n_tasks(); ++p)
      if (problem.robot(b).reachable(p)) reach[b] |= std::uint32_t{1} << p;
  return reach;
}

/// Least longest tour over every split of the tasks between robots that reach them.
double least_longest(const std::vector<double>& len, const std::vector<std::uint32_t>& reach,
                     std::uint32_t full) {
  const int m = static_cast<int>(reach.size());
  std::vector<double> next(len.size(), kInf), cur(len.size(), kInf);
  for (std::uint32_t u = 0; u <= full; ++u)
    if ((u & ~reach[m - 1]) == 0) next[u] = len[u];
  for (int k = m - 2; k >= 0; --k) {
    for (std::uint32_t u = 0; u <= full; ++u) {
      if (k == 0 && u != full) continue;
      const std::uint32_t avail = u & reach[k];
      double best = kInf;
      for (std::uint32_t s = avail;; s = (s - 1) & avail) {
        best = std::min(best, std::max(len[s], next[u ^ s]));
        if (s == 0) break;
      }
      cur[u] = best;
    }
    std::swap(cur, next);
  }
  return next[full];
}

/// total[k][U]: least total length when robots k…M−1 share the tasks of U, no tour above cap.
std::vector<std::vector<double>> least_totals(const std::vector<double>& len,
                                              const std::vector<std::uint32_t>& reach,
                                              std::uint32_t full, double cap) {
  const int m = static_cast<int>(reach.size());
  std::vector<std::vector<double>> total(m, std::vector<double>(len.size(), kInf));
  for (std::uint32_t u = 0; u <= full; ++u)
    if ((u & ~reach[m - 1]) == 0 && len[u] <= cap) total[m - 1][u] = len[u];
  for (int k = m - 2; k >= 0; --k) {
    for (std::uint32_t u = 0; u <= full; ++u) {
      if (k == 0 && u != full) continue;
      const std::uint32_t avail = u & reach[k];
      double best = kInf;
      for (std::uint32_t s = avail;; s = (s - 1) & avail) {
        if (len[s] <= cap) best = std::min(best, len[s] + total[k + 1][u ^ s]);
        if (s == 0) break;
      }
      total[k][u] = best;
    }
  }
  return total;
}

/// Robot k's set in the first split (in the DP's order) that attains total[k][U].
std::uint32_t traced_set(const std::vector<double>& len,
                         const std::vector<std::vector<double>>& total, std::uint32_t reach, int k,
                         std::uint32_t u, double cap) {
  const std::uint32_t avail = u & reach;
  for (std::uint32_t s = avail;; s = (s - 1) & avail) {
    if (len[s] <= cap && len[s] + total[k + 1][u ^ s] == total[k][u]) return s;
    if (s == 0) break;
  }
  return 0;
}

/// The first relocation of one task to another robot that reaches it and ranks better, taken.
bool relocate_any(const Problem& problem, const std::vector<double>& d, CartesianPlan& plan,
                  SplitKey& key) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  for (int from = 0; from < m; ++from) {
    for (std::size_t i = 0; i < plan.tours[from].size(); ++i) {
      const int p = plan.tours[from][i];
      for (int to = 0; to < m; ++to) {
        if (to == from || !problem.robot(to).reachable(p)) continue;
        std::vector<std::vector<int>> tours = plan.tours;
        tours[from].erase(tours[from].begin() + static_cast<std::ptrdiff_t>(i));
        insert_cheapest(d, n, tours[to], p);
        improve(d, n, tours[from]);
        improve(d, n, tours[to]);
        if (take_if_better(problem, d, n, tours, plan, key)) return true;
      }
    }
  }
  return false;
}

/// The first swap of two tasks of two robots (each reaching the other's) that ranks better, taken.
bool swap_any(const Problem& problem, const std::vector<double>& d, CartesianPlan& plan,
              SplitKey& key) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  for (int a = 0; a < m; ++a) {
    for (int b = a + 1; b < m; ++b) {
      for (std::size_t i = 0; i < plan.tours[a].size(); ++i) {
        for (std::size_t j = 0; j < plan.tours[b].size(); ++j) {
          const int pa = plan.tours[a][i], pb = plan.tours[b][j];
          if (!problem.robot(b).reachable(pa) || !problem.robot(a).reachable(pb)) continue;
          std::vector<std::vector<int>> tours = plan.tours;
          std::swap(tours[a][i], tours[b][j]);
          improve(d, n, tours[a]);
          improve(d, n, tours[b]);
          if (take_if_better(problem, d, n, tours, plan, key)) return true;
        }
      }
    }
  }
  return false;
}

}  // namespace

CartesianPlan plan_multi_exact(const Problem& problem) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  const std::vector<double> d = distance_table(problem);
  const PathTable paths(d, n);
  const std::uint32_t full = (std::uint32_t{1} << n) - 1;
  std::vector<double> len(std::size_t{full} + 1);
  for (std::uint32_t s = 0; s <= full; ++s) len[s] = paths.length(s);
  const std::vector<std::uint32_t> reach = reach_masks(problem);
  // Lexicographic (longest, total): the least longest first, then the least total under it.
  const double cap = least_longest(len, reach, full) + kImprovement;
  const std::vector<std::vector<double>> total = least_totals(len, reach, full, cap);
  std::vector<std::vector<int>> tours(m);
  std::uint32_t u = full;
  for (int k = 0; k < m; ++k) {
    const std::uint32_t s = k + 1 == m ? u : traced_set(len, total, reach[k], k, u, cap);
    if (s != 0) tours[k] = paths.tour(s);
    u ^= s;
  }
  return make_plan(d, n, std::move(tours), true);
}

CartesianPlan plan_multi_heuristic(const Problem& problem) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  const std::vector<double> d = distance_table(problem);
  // Start: every task with the nearest base among the robots that reach it.
  std::vector<std::vector<int>> sets(m);
  for (int p = 0; p < n; ++p) {
    int best = -1;
    double least = kInf;
    for (int b = 0; b < m; ++b) {
      if (!problem.robot(b).reachable(p)) continue;
      const double dist =
          (problem.cell().tasks[p].xyz - problem.cell().robots[b].base.translation()).norm();
      if (dist < least) {
        least = dist;
        best = b;
      }
    }
    sets[best < 0 ? 0 : best].push_back(p);
  }
  std::vector<std::vector<int>> tours(m);
  for (int b = 0; b < m; ++b) tours[b] = build_tour(d, n, sets[b]);
  CartesianPlan plan = make_plan(d, n, std::move(tours), false);
  SplitKey key = split_key(problem, plan);
  while (relocate_any(problem, d, plan, key) || swap_any(problem, d, plan, key)) {
  }
  return plan;
}

}  // namespace cellsched::two_phase::detail
