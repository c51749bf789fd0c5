// The cycle-time lower bound of MODEL.md §7 (`relaxed_lower_bound_s`): never above exact's T* on
// many small cells of two and three robots, with dwells and robot-specific tasks; cheap at N = 150.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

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
