// Phase 1 of the two-phase method for M > 2 robots (MODEL.md §7): the tasks split into M closed
// Euclidean tours (a robot may get none) minimising the longest, then the total length; exact by
// a subset DP over robots for small N, else nearest-base and angular-arc starts improved by moves
// between robots.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "two_phase_detail.hpp"

namespace cellsched::two_phase::detail {

namespace {

/// Angular-arc starts of the heuristic (evenly spaced first tasks), at most.
constexpr int kArcStarts = 16;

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

/// The robot of least base distance to task p among those that reach it (0 when none does).
int nearest_base(const Problem& problem, int p) {
  int best = 0;
  double least = kInf;
  for (int b = 0; b < problem.n_robots(); ++b) {
    if (!problem.robot(b).reachable(p)) continue;
    const double dist =
        (problem.cell().tasks[p].xyz - problem.cell().robots[b].base.translation()).norm();
    if (dist < least) {
      least = dist;
      best = b;
    }
  }
  return best;
}

/// Start: every task with the nearest base that reaches it.
std::vector<std::vector<int>> nearest_base_sets(const Problem& problem) {
  std::vector<std::vector<int>> sets(problem.n_robots());
  for (int p = 0; p < problem.n_tasks(); ++p) sets[nearest_base(problem, p)].push_back(p);
  return sets;
}

/// Angle of a point around c in the floor plane.
double angle_around(const Vec3& c, const Vec3& x) {
  return std::atan2(x.y() - c.y(), x.x() - c.x());
}

/// Start: the tasks by angle around the bases' centroid, from the `offset`-th on, cut into M
/// arcs of equal count, given to the robots in their angular order (a task a robot cannot reach
/// goes to the nearest base that reaches it).
std::vector<std::vector<int>> arc_sets(const Problem& problem, int offset) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  Vec3 c = Vec3::Zero();
  for (const Robot& r : problem.cell().robots) c += r.base.translation() / m;
  std::vector<int> robots(m), tasks(n);
  std::iota(robots.begin(), robots.end(), 0);
  std::iota(tasks.begin(), tasks.end(), 0);
  auto robot_angle = [&](int b) {
    return angle_around(c, problem.cell().robots[b].base.translation());
  };
  auto task_angle = [&](int p) { return angle_around(c, problem.cell().tasks[p].xyz); };
  std::stable_sort(robots.begin(), robots.end(),
                   [&](int a, int b) { return robot_angle(a) < robot_angle(b); });
  std::stable_sort(tasks.begin(), tasks.end(),
                   [&](int p, int q) { return task_angle(p) < task_angle(q); });
  std::vector<std::vector<int>> sets(m);
  for (int i = 0; i < n; ++i) {
    const int p = tasks[(i + offset) % n];
    int b = robots[static_cast<std::size_t>(i) * m / n];
    if (!problem.robot(b).reachable(p)) b = nearest_base(problem, p);
    sets[b].push_back(p);
  }
  return sets;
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
  const int n = problem.n_tasks();
  const std::vector<double> d = distance_table(problem);
  CartesianPlan best;
  SplitKey best_key{std::numeric_limits<int>::max(), kInf, kInf};
  auto improve_start = [&](const std::vector<std::vector<int>>& sets) {
    std::vector<std::vector<int>> tours;
    for (const std::vector<int>& set : sets) tours.push_back(build_tour(d, n, set));
    CartesianPlan plan = make_plan(d, n, std::move(tours), false);
    SplitKey key = split_key(problem, plan);
    while (relocate_any(problem, d, plan, key) || swap_any(problem, d, plan, key)) {
    }
    if (better(key, best_key)) {
      best = std::move(plan);
      best_key = key;
    }
  };
  improve_start(nearest_base_sets(problem));
  const int starts = std::min(n, kArcStarts);
  for (int k = 0; k < starts; ++k) improve_start(arc_sets(problem, k * n / starts));
  return best;
}

}  // namespace cellsched::two_phase::detail
