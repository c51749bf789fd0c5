// The two-phase method (MODEL.md §7): phase 1's Euclidean split and tours for two robots (exact
// and heuristic; M > 2 robots in two_phase_multi.cpp), phase 2's configurations, the evaluation.
#include "cellsched/solvers/two_phase.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "two_phase_detail.hpp"

namespace cellsched::two_phase {

namespace detail {

/// Euclidean distances between task positions, [p·N + q].
std::vector<double> distance_table(const Problem& problem) {
  const int n = problem.n_tasks();
  std::vector<double> d(static_cast<std::size_t>(n) * n);
  for (int p = 0; p < n; ++p)
    for (int q = 0; q < n; ++q)
      d[p * n + q] = (problem.cell().tasks[p].xyz - problem.cell().tasks[q].xyz).norm();
  return d;
}

double closed_length(const std::vector<double>& d, int n, std::span<const int> order) {
  if (order.size() < 2) return 0.0;
  double len = 0.0;
  for (std::size_t i = 0; i < order.size(); ++i)
    len += d[order[i] * n + order[(i + 1) % order.size()]];
  return len;
}

/// Rotates a closed order to start at its lowest task; for ≥ 3 tasks the second task is the lower
/// of the start's two neighbours.
void canonicalise(std::vector<int>& order) {
  if (order.empty()) return;
  std::rotate(order.begin(), std::min_element(order.begin(), order.end()), order.end());
  if (order.size() >= 3 && order[1] > order.back()) std::reverse(order.begin() + 1, order.end());
}

/// Number of tasks of `order` that robot b cannot reach.
int count_unreachable(const Problem& problem, int b, std::span<const int> order) {
  int u = 0;
  for (int p : order) u += problem.robot(b).reachable(p) ? 0 : 1;
  return u;
}

/// Ranking of a split: unreachable assignments, longer tour, total length.
using SplitKey = std::tuple<int, double, double>;

SplitKey split_key(const Problem& problem, const CartesianPlan& plan) {
  int unreachable = 0;
  double total = 0.0;
  for (std::size_t b = 0; b < plan.tours.size(); ++b) {
    unreachable += count_unreachable(problem, static_cast<int>(b), plan.tours[b]);
    total += plan.length[b];
  }
  return {unreachable, plan.longest(), total};
}

bool better(const SplitKey& a, const SplitKey& b) {
  if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) < std::get<0>(b);
  if (std::get<1>(a) < std::get<1>(b) - kImprovement) return true;
  if (std::get<1>(a) > std::get<1>(b) + kImprovement) return false;
  return std::get<2>(a) < std::get<2>(b) - kImprovement;
}

// ---- Local search on one closed tour -------------------------------------------------------

/// Cheapest insertion of task p into a closed order.
void insert_cheapest(const std::vector<double>& d, int n, std::vector<int>& order, int p) {
  if (order.size() < 2) {
    order.push_back(p);
    return;
  }
  double best = kInf;
  std::size_t at = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const int a = order[i], b = order[(i + 1) % order.size()];
    const double delta = d[a * n + p] + d[p * n + b] - d[a * n + b];
    if (delta < best - kImprovement) {
      best = delta;
      at = i + 1;
    }
  }
  order.insert(order.begin() + static_cast<std::ptrdiff_t>(at), p);
}

/// 2-opt and or-opt (segments of 1…3 tasks, both orientations) until no move gains.
void improve(const std::vector<double>& d, int n, std::vector<int>& t) {
  const int m = static_cast<int>(t.size());
  if (m < 4) return;
  auto D = [&](int a, int b) { return d[t[a] * n + t[b]]; };
  bool changed = true;
  while (changed) {
    changed = false;
    // 2-opt: reverse t[i+1 … j].
    for (int i = 0; i < m - 1; ++i) {
      for (int j = i + 2; j < m; ++j) {
        const int jn = (j + 1) % m;
        if (jn == i) continue;
        const double delta = D(i, j) + D(i + 1, jn) - D(i, i + 1) - D(j, jn);
        if (delta < -kImprovement) {
          std::reverse(t.begin() + i + 1, t.begin() + j + 1);
          changed = true;
        }
      }
    }
    // or-opt: move segment t[i … i+len) elsewhere, possibly reversed.
    for (int len = 1; len <= 3 && len < m - 1; ++len) {
      for (int i = 0; i + len <= m; ++i) {
        const int prev = (i - 1 + m) % m, next = (i + len) % m;
        const int first = t[i], last = t[i + len - 1];
        const double removed =
            d[t[prev] * n + first] + d[last * n + t[next]] - d[t[prev] * n + t[next]];
        std::vector<int> rest;
        rest.reserve(m - len);
        for (int k = 0; k < m; ++k)
          if (k < i || k >= i + len) rest.push_back(t[k]);
        const int r = static_cast<int>(rest.size());
        double best = -kImprovement;
        int at = -1;
        bool reversed = false;
        for (int k = 0; k < r; ++k) {
          const int a = rest[k], b = rest[(k + 1) % r];
          if (a == t[prev] && b == t[next]) continue;  // its own place
          const double base = d[a * n + b];
          const double fwd = d[a * n + first] + d[last * n + b] - base - removed;
          const double rev = d[a * n + last] + d[first * n + b] - base - removed;
          if (fwd < best) {
            best = fwd;
            at = k;
            reversed = false;
          }
          if (rev < best) {
            best = rev;
            at = k;
            reversed = true;
          }
        }
        if (at >= 0) {
          std::vector<int> seg(t.begin() + i, t.begin() + i + len);
          if (reversed) std::reverse(seg.begin(), seg.end());
          rest.insert(rest.begin() + at + 1, seg.begin(), seg.end());
          t = std::move(rest);
          changed = true;
        }
      }
    }
  }
}

/// A good closed tour over a set of tasks: cheapest insertion from the lowest task, then improve.
std::vector<int> build_tour(const std::vector<double>& d, int n, std::vector<int> tasks) {
  std::sort(tasks.begin(), tasks.end());
  std::vector<int> order;
  for (int p : tasks) insert_cheapest(d, n, order, p);
  improve(d, n, order);
  return order;
}

CartesianPlan make_plan(const std::vector<double>& d, int n, std::vector<std::vector<int>> tours,
                        bool exact) {
  CartesianPlan plan;
  plan.exact = exact;
  plan.length.assign(tours.size(), 0.0);
  plan.tours.resize(tours.size());
  for (std::size_t b = 0; b < tours.size(); ++b) {
    canonicalise(tours[b]);
    plan.length[b] = closed_length(d, n, tours[b]);
    plan.tours[b] = std::move(tours[b]);
  }
  return plan;
}

bool take_if_better(const Problem& problem, const std::vector<double>& d, int n,
                    const std::vector<std::vector<int>>& tours, CartesianPlan& plan,
                    SplitKey& key) {
  CartesianPlan cand = make_plan(d, n, tours, false);
  const SplitKey cand_key = split_key(problem, cand);
  if (!better(cand_key, key)) return false;
  plan = std::move(cand);
  key = cand_key;
  return true;
}

}  // namespace detail

namespace {

using namespace detail;

/// Largest N phase 1 solves by Held–Karp.
constexpr int kHeldKarpMaxTasks = 16;

// ---- Phase 1 by Held–Karp ------------------------------------------------------------------

/// Number of tasks of a task set that robot b cannot reach.
int count_unreachable_in_set(const Problem& problem, int b, std::uint32_t set) {
  int u = 0;
  for (int p = 0; p < problem.n_tasks(); ++p)
    u += (set >> p & 1) && !problem.robot(b).reachable(p) ? 1 : 0;
  return u;
}

// ---- Phase 1 heuristic ---------------------------------------------------------------------

/// The tasks sorted along the base-to-base axis (in the floor plane); every cut is one start.
std::vector<int> tasks_along_bases(const Problem& problem) {
  const Vec3 b0 = problem.cell().robots[0].base.translation();
  const Vec3 b1 = problem.cell().robots[1].base.translation();
  Vec3 axis = b1 - b0;
  axis.z() = 0;
  if (axis.norm() < 1e-9) axis = Vec3::UnitX();
  axis.normalize();
  std::vector<int> along(problem.n_tasks());
  std::iota(along.begin(), along.end(), 0);
  std::stable_sort(along.begin(), along.end(), [&](int p, int q) {
    return (problem.cell().tasks[p].xyz - b0).dot(axis) <
           (problem.cell().tasks[q].xyz - b0).dot(axis);
  });
  return along;
}

/// The first `cut` tasks along the axis to robot 0, the rest to robot 1; a task the assigned robot
/// cannot reach goes to the other one where that keeps both busy.
std::array<std::vector<int>, 2> split_at(const Problem& problem, const std::vector<int>& along,
                                         int cut) {
  std::array<std::vector<int>, 2> sets;
  for (int i = 0; i < problem.n_tasks(); ++i) sets[i < cut ? 0 : 1].push_back(along[i]);
  for (int b = 0; b < 2; ++b) {
    for (std::size_t i = 0; i < sets[b].size();) {
      const int p = sets[b][i];
      if (!problem.robot(b).reachable(p) && problem.robot(1 - b).reachable(p) &&
          sets[b].size() > 1) {
        sets[1 - b].push_back(p);
        sets[b].erase(sets[b].begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
  }
  return sets;
}

/// The first relocation of one task to the other robot that ranks better, taken.
bool relocate_one(const Problem& problem, const std::vector<double>& d, int n, CartesianPlan& plan,
                  SplitKey& key) {
  for (int from = 0; from < 2; ++from) {
    const int to = 1 - from;
    if (plan.tours[from].size() < 2) continue;
    for (std::size_t i = 0; i < plan.tours[from].size(); ++i) {
      std::vector<std::vector<int>> tours = plan.tours;
      const int p = tours[from][i];
      tours[from].erase(tours[from].begin() + static_cast<std::ptrdiff_t>(i));
      insert_cheapest(d, n, tours[to], p);
      improve(d, n, tours[from]);
      improve(d, n, tours[to]);
      if (take_if_better(problem, d, n, tours, plan, key)) return true;
    }
  }
  return false;
}

/// The first swap of a task of robot 0 with one of robot 1 that ranks better, taken.
bool swap_two(const Problem& problem, const std::vector<double>& d, int n, CartesianPlan& plan,
              SplitKey& key) {
  for (std::size_t i = 0; i < plan.tours[0].size(); ++i) {
    for (std::size_t j = 0; j < plan.tours[1].size(); ++j) {
      std::vector<std::vector<int>> tours = plan.tours;
      std::swap(tours[0][i], tours[1][j]);
      improve(d, n, tours[0]);
      improve(d, n, tours[1]);
      if (take_if_better(problem, d, n, tours, plan, key)) return true;
    }
  }
  return false;
}

}  // namespace

double tour_length(const Problem& problem, std::span<const int> order) {
  return closed_length(distance_table(problem), problem.n_tasks(), order);
}

CartesianPlan plan_cartesian_exact(const Problem& problem) {
  const int n = problem.n_tasks();
  if (n > kHeldKarpMaxTasks)
    throw std::invalid_argument("two-phase: exact phase 1 supports at most 16 tasks");
  if (problem.n_robots() > 2) return plan_multi_exact(problem);
  const std::vector<double> d = distance_table(problem);
  const PathTable paths(d, n);
  const std::uint32_t full = (std::uint32_t{1} << n) - 1;
  std::uint32_t best_set = 0;
  SplitKey best_key{std::numeric_limits<int>::max(), kInf, kInf};
  for (std::uint32_t s0 = 1; s0 < full; ++s0) {
    const std::uint32_t s1 = full ^ s0;
    const double l0 = paths.length(s0), l1 = paths.length(s1);
    const int unreachable =
        count_unreachable_in_set(problem, 0, s0) + count_unreachable_in_set(problem, 1, s1);
    const SplitKey key{unreachable, std::max(l0, l1), l0 + l1};
    if (better(key, best_key)) {
      best_key = key;
      best_set = s0;
    }
  }
  return make_plan(d, n, {paths.tour(best_set), paths.tour(full ^ best_set)}, true);
}

CartesianPlan plan_cartesian_heuristic(const Problem& problem) {
  if (problem.n_robots() > 2) return plan_multi_heuristic(problem);
  const int n = problem.n_tasks();
  const std::vector<double> d = distance_table(problem);
  const std::vector<int> along = tasks_along_bases(problem);
  CartesianPlan best;
  SplitKey best_key{std::numeric_limits<int>::max(), kInf, kInf};
  for (int cut = 1; cut < n; ++cut) {
    const std::array<std::vector<int>, 2> sets = split_at(problem, along, cut);
    CartesianPlan plan =
        make_plan(d, n, {build_tour(d, n, sets[0]), build_tour(d, n, sets[1])}, false);
    SplitKey key = split_key(problem, plan);
    // Split moves: relocate one task, or swap two, while the ranking improves.
    while (relocate_one(problem, d, n, plan, key) || swap_two(problem, d, n, plan, key)) {
    }
    if (better(key, best_key)) {
      best = std::move(plan);
      best_key = key;
    }
  }
  return best;
}

CartesianPlan plan_cartesian(const Problem& problem) {
  return problem.n_tasks() <= kExactMaxTasks ? plan_cartesian_exact(problem)
                                             : plan_cartesian_heuristic(problem);
}

Schedule schedule(const Problem& problem) { return schedule(problem, plan_cartesian(problem)); }

Schedule schedule(const Problem& problem, const CartesianPlan& plan) {
  Schedule s;
  s.tours.resize(plan.tours.size());
  for (int b = 0; b < static_cast<int>(plan.tours.size()); ++b) {
    std::vector<int> reachable;
    for (int p : plan.tours[b]) {
      if (problem.robot(b).reachable(p)) {
        reachable.push_back(p);
      } else {
        s.tours[b].unreachable_tasks.push_back(p);
      }
    }
    const ConfigPlan configs = choose_configs(problem, b, reachable);
    for (std::size_t i = 0; i < reachable.size(); ++i)
      s.tours[b].visits.push_back({reachable[i], configs.configs[i], 0.0});
  }
  compute_times(problem, s);
  return s;
}

Result solve(const Problem& problem) {
  const auto start = std::chrono::steady_clock::now();
  Result r;
  r.plan = plan_cartesian(problem);
  r.schedule = schedule(problem, r.plan);
  r.evaluation = BatchEvaluator(problem).evaluate(r.schedule);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace cellsched::two_phase
