// The cycle-time lower bound of MODEL.md §7 (`relaxed_lower_bound_s`): never above exact's T* on
// many small cells of two and three robots, with dwells, robot-specific tasks and obstacles, never
// above the least T of every schedule on tiny cells (brute force); cheap at N = 150.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/solvers/bound.hpp"
#include "cellsched/solvers/exact.hpp"

namespace cellsched {
namespace {

/// T* and the bound of one cell; fails when the bound exceeds T* or lies below the largest dwell.
double check_cell(const Cell& cell) {
  const Problem problem(cell);
  exact::Options options;
  options.threads = 1;
  const double t_star = exact::relaxed_optimum(problem, options).relaxed_optimum;
  const bound::Result b = bound::relaxed_lower_bound(problem);
  EXPECT_LE(b.cycle_time, t_star) << cell.name;
  EXPECT_GE(b.cycle_time, b.dwell_bound) << cell.name;
  if (cell.tasks.size() > 2 * cell.robots.size()) {
    EXPECT_GT(b.cycle_time, 0.0) << cell.name;
  }
  return b.cycle_time / t_star;
}

TEST(Bound, NeverAboveTheRelaxedOptimumWithTwoRobots) {
  double worst = 1.0;
  for (const std::string layout : {"facing", "side-by-side", "mixed"})
    for (int n = 3; n <= 9; ++n)
      for (std::uint64_t seed = 1; seed <= 3; ++seed)
        if (const double ratio = check_cell(generate_cell(n, seed, layout)); n > 4)
          worst = std::min(worst, ratio);
  EXPECT_GT(worst, 0.3);  // bound / T*, with at least three tasks per robot possible
}

TEST(Bound, NeverAboveTheRelaxedOptimumWithDwells) {
  for (int n = 4; n <= 8; ++n)
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      Cell cell = generate_cell(n, seed, "facing");
      for (std::size_t i = 0; i < cell.tasks.size(); ++i)
        cell.tasks[i].dwell = 0.1 * static_cast<double>(i % 4);
      check_cell(cell);
    }
}

TEST(Bound, NeverAboveTheRelaxedOptimumWithThreeAndFourRobots) {
  for (const std::string layout : {"line", "ring"})
    for (int m = 3; m <= 4; ++m)
      for (int n = 3; n <= (m == 3 ? 8 : 7); ++n)
        for (std::uint64_t seed = 1; seed <= 2; ++seed)
          for (double eligibility : {0.0, 0.4})
            check_cell(generate_cell(n, seed, GenerateSpec{layout, m, eligibility}));
}

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Brute force: robot b's least closed tour time over `tasks` (every order from the first task,
/// every valid configuration per visit, dwells included); 0 for none, +inf if one is unreachable.
double brute_tour(const Problem& problem, int b, std::vector<int> tasks) {
  const RobotTables& t = problem.robot(b);
  if (tasks.empty()) return 0.0;
  double dwell = 0, best = kInf;
  for (int p : tasks) dwell += problem.dwell(p);
  if (tasks.size() == 1) return t.reachable(tasks[0]) ? dwell : kInf;
  do {
    for (int c0 = 0; c0 < kConfigs; ++c0) {  // first visit's configuration, then a layered DP
      if (!t.valid[t.node(tasks[0], c0)]) continue;
      std::vector<double> cost(kConfigs, kInf);
      cost[c0] = 0;
      for (std::size_t i = 1; i < tasks.size(); ++i) {
        std::vector<double> next(kConfigs, kInf);
        for (int a = 0; a < kConfigs; ++a)
          for (int c = 0; std::isfinite(cost[a]) && c < kConfigs; ++c)
            if (t.valid[t.node(tasks[i], c)])
              next[c] =
                  std::min(next[c], cost[a] + t.tau(t.node(tasks[i - 1], a), t.node(tasks[i], c)));
        cost = next;
      }
      for (int a = 0; a < kConfigs; ++a)
        best = std::min(best, cost[a] + t.tau(t.node(tasks.back(), a), t.node(tasks[0], c0)));
    }
  } while (std::next_permutation(tasks.begin() + 1, tasks.end()));
  return best + dwell;
}

/// Brute force: the least T over every assignment of the tasks to robots (a robot may get none).
double brute_optimum(const Problem& problem) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  int assignments = 1;
  for (int i = 0; i < n; ++i) assignments *= m;
  double best = kInf;
  for (int code = 0; code < assignments; ++code) {
    std::vector<std::vector<int>> sets(m);
    for (int p = 0, c = code; p < n; ++p, c /= m) sets[c % m].push_back(p);
    double t = 0;
    for (int b = 0; b < m && t < best; ++b) t = std::max(t, brute_tour(problem, b, sets[b]));
    best = std::min(best, t);
  }
  return best;
}

TEST(Bound, NeverAboveTheLeastCycleTimeOfEverySchedule) {
  for (int m = 2; m <= 3; ++m)
    for (int n = 3; n <= (m == 2 ? 6 : 5); ++n)
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        Cell cell = generate_cell(n, seed, GenerateSpec{m == 2 ? "facing" : "ring", m, 0.3});
        for (std::size_t i = 0; i < cell.tasks.size(); ++i)
          cell.tasks[i].dwell = seed == 2 ? 0.05 * static_cast<double>(i % 3) : 0.0;
        const Problem problem(cell);
        const double least = brute_optimum(problem);
        EXPECT_LE(bound::relaxed_lower_bound(problem).cycle_time, least) << cell.name;
        exact::Options options;
        options.threads = 1;
        const double t_star = exact::relaxed_optimum(problem, options).relaxed_optimum;
        EXPECT_LE(least, t_star * (1 + 1e-9)) << cell.name;  // every schedule exact sees is here
      }
}

TEST(Bound, NeverAboveTheRelaxedOptimumWithObstaclesAndRobotSpecificTasks) {
  for (int n = 6; n <= 10; n += 2)
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      check_cell(generate_cell(n, seed, GenerateSpec{"facing", 2, 0.3, 3}));
      check_cell(generate_cell(n, seed, GenerateSpec{"line", 3, 0.3, 2}));
    }
}

TEST(Bound, TighterThanTheHalfSumsAlone) {
  // N = 12 facing: the joint penalties of §7 lift the bound above the unpenalised weights.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Problem problem(generate_cell(12, seed, "facing"));
    std::vector<double> lambda;
    const double plain =
        bound::split_bound(bound::task_weights(problem, bound::Penalty::none), 12, 2, lambda);
    EXPECT_GT(bound::relaxed_lower_bound(problem).cycle_time, 1.03 * plain) << seed;
  }
}

TEST(Bound, CheapAndBelowAScheduleAtLargeN) {
  for (int m : {2, 4}) {
    const Cell cell = generate_cell(150, 1, GenerateSpec{m == 2 ? "facing" : "line", m, 0.0});
    const Problem problem(cell);
    const bound::Result b = bound::relaxed_lower_bound(problem);
    const Schedule s = bound::balanced_schedule(problem);
    const Evaluation e = BatchEvaluator(problem).evaluate(s);
    EXPECT_EQ(e.unreachable, 0);
    EXPECT_GT(b.cycle_time, 0.0);
    EXPECT_LE(b.cycle_time, e.cycle_time);
    EXPECT_LT(b.wall_time_s, 2.0);
  }
}

}  // namespace
}  // namespace cellsched
