// The memetic preset's escape moves (MODEL.md §6a): the exact tour re-optimisation against brute
// force over every order and configuration, and ruin and recreate's guarantees (every task kept
// once, with a robot that reaches it; the same draws give the same schedule).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/local_search.hpp"
#include "cellsched/ga/operators.hpp"
#include "cellsched/ga/random.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/problem.hpp"

namespace cellsched {
namespace {

/// Least cycle time of a closed tour over `tasks` by brute force: tasks[0] first (a closed tour
/// has no other start), every order of the rest × every valid configuration of each visit.
double brute_force_tour(const Problem& problem, int b, std::vector<int> tasks) {
  const RobotTables& t = problem.robot(b);
  double dwell = 0.0;
  for (const int p : tasks) dwell += problem.dwell(p);
  double best = std::numeric_limits<double>::infinity();
  std::sort(tasks.begin() + 1, tasks.end());
  const int m = static_cast<int>(tasks.size());
  std::vector<int> pick(m, 0), nodes(m);
  do {
    // Odometer over each visit's valid configurations.
    std::vector<std::vector<int>> valid(m);
    for (int i = 0; i < m; ++i)
      for (int k = 0; k < kConfigs; ++k)
        if (t.valid[t.node(tasks[i], k)]) valid[i].push_back(t.node(tasks[i], k));
    std::fill(pick.begin(), pick.end(), 0);
    for (;;) {
      for (int i = 0; i < m; ++i) nodes[i] = valid[i][pick[i]];
      double sum = 0.0;
      for (int i = 0; i < m && m > 1; ++i) sum += t.tau(nodes[i], nodes[(i + 1) % m]);
      best = std::min(best, sum + dwell);
      int k = 0;
      while (k < m && ++pick[k] == static_cast<int>(valid[k].size())) pick[k++] = 0;
      if (k == m) break;
    }
  } while (std::next_permutation(tasks.begin() + 1, tasks.end()));
  return best;
}

TEST(EscapeMoves, ExactTourMatchesBruteForceOverOrdersAndConfigurations) {
  std::mt19937 rng(19);
  int compared = 0;
  for (const char* layout : {"facing", "mixed", "side-by-side"}) {
    for (std::uint64_t seed : {1, 2}) {
      Cell cell = generate_cell(10, seed, layout);
      for (std::size_t i = 0; i < cell.tasks.size(); i += 3) cell.tasks[i].dwell = 0.25;
      const Problem problem(cell);
      for (int b = 0; b < 2; ++b) {
        std::vector<int> reach;
        for (int p = 0; p < problem.n_tasks(); ++p)
          if (problem.robot(b).reachable(p)) reach.push_back(p);
        // Six visits (5! orders × 8⁶ configurations) once per layout, up to five otherwise.
        const int most = seed == 1 && b == 0 ? 6 : 5;
        for (int m = 1; m <= std::min<int>(most, static_cast<int>(reach.size())); ++m) {
          std::shuffle(reach.begin(), reach.end(), rng);
          const std::vector<int> tasks(reach.begin(), reach.begin() + m);
          const RobotTour tour = ga::exact_tour(problem, b, tasks);
          ASSERT_EQ(tour.visits.size(), tasks.size());
          EXPECT_EQ(tour.visits[0].task, tasks[0]);
          std::vector<int> got, want = tasks;
          for (const Visit& v : tour.visits) {
            got.push_back(v.task);
            EXPECT_TRUE(problem.robot(b).valid[problem.robot(b).node(v.task, v.config)]);
          }
          std::sort(got.begin(), got.end());
          std::sort(want.begin(), want.end());
          EXPECT_EQ(got, want);
          // Single-precision tables: the tour is optimal up to their round-off.
          const double best = brute_force_tour(problem, b, tasks);
          EXPECT_NEAR(tour.cycle_time, best, 1e-5 * best + 1e-9) << layout << seed << " m " << m;
          ++compared;
        }
      }
    }
  }
  EXPECT_GE(compared, 27);
}

TEST(EscapeMoves, RuinAndRecreateKeepsEveryTaskOnceWithARobotThatReachesIt) {
  for (const char* layout : {"facing", "mixed"}) {
    const Problem problem(generate_cell(18, 4, layout));
    const BatchEvaluator evaluator(problem);
    Schedule base = decode(problem, [&] {
      Chromosome c;
      ga::Rng rng = ga::Rng::keyed(7, 0);
      ga::randomise(c, problem.n_tasks(), rng, 2, 0);
      return c;
    }());
    for (int k : {2, 4, 8}) {
      for (std::uint64_t draw = 0; draw < 5; ++draw) {
        Schedule s = base, again = base;
        ga::Rng rng = ga::Rng::keyed(k, draw), same = ga::Rng::keyed(k, draw);
        ga::ruin_recreate(problem, s, k, rng, draw % 2 ? &evaluator : nullptr);
        ga::ruin_recreate(problem, again, k, same, draw % 2 ? &evaluator : nullptr);
        std::vector<int> seen;
        for (int b = 0; b < 2; ++b) {
          EXPECT_FALSE(s.tours[b].visits.empty());
          for (const Visit& v : s.tours[b].visits) {
            seen.push_back(v.task);
            EXPECT_TRUE(problem.robot(b).valid[problem.robot(b).node(v.task, v.config)]);
          }
          for (const int p : s.tours[b].unreachable_tasks) seen.push_back(p);
          ASSERT_EQ(s.tours[b].visits.size(), again.tours[b].visits.size());
          for (std::size_t i = 0; i < s.tours[b].visits.size(); ++i)
            EXPECT_EQ(s.tours[b].visits[i].task, again.tours[b].visits[i].task);
        }
        std::sort(seen.begin(), seen.end());
        std::vector<int> all(problem.n_tasks());
        std::iota(all.begin(), all.end(), 0);
        EXPECT_EQ(seen, all);
        EXPECT_EQ(evaluator.evaluate(s).objective, evaluator.evaluate(encode(problem, s)).objective);
      }
    }
  }
}

}  // namespace
}  // namespace cellsched
