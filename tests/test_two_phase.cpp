// The two-phase baseline (MODEL.md §7): phase 1 against brute force over every split and order of
// the tasks' Euclidean tours, phase 2 against brute force over every configuration choice, the
// heuristic phase 1 against the exact one, and the CLI.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/solvers/exact.hpp"
#include "cellsched/solvers/two_phase.hpp"

namespace cellsched {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLengthTol = 1e-12;
constexpr double kTimeTol = 1e-9;

double distance(const Problem& problem, int p, int q) {
  return (problem.cell().tasks[p].xyz - problem.cell().tasks[q].xyz).norm();
}

/// Brute-force shortest closed Euclidean tour over the tasks (every permutation).
double brute_length(const Problem& problem, std::vector<int> tasks) {
  if (tasks.size() < 2) return 0.0;
  std::sort(tasks.begin(), tasks.end());
  double best = kInf;
  do {
    double len = 0.0;
    for (std::size_t i = 0; i < tasks.size(); ++i)
      len += distance(problem, tasks[i], tasks[(i + 1) % tasks.size()]);
    best = std::min(best, len);
  } while (std::next_permutation(tasks.begin(), tasks.end()));
  return best;
}

struct BrutePlan {
  int unreachable = 0;
  double longest = kInf;
  double total = kInf;
};

/// Brute force over every split of phase 1's ranking (unreachable assignments, longest, total).
BrutePlan brute_phase1(const Problem& problem) {
  const int n = problem.n_tasks();
  BrutePlan best{std::numeric_limits<int>::max(), kInf, kInf};
  for (std::uint32_t s0 = 1; s0 + 1 < (1u << n); ++s0) {
    std::vector<int> a, b;
    int u = 0;
    for (int p = 0; p < n; ++p) {
      if (s0 >> p & 1) {
        a.push_back(p);
        u += problem.robot(0).reachable(p) ? 0 : 1;
      } else {
        b.push_back(p);
        u += problem.robot(1).reachable(p) ? 0 : 1;
      }
    }
    const double la = brute_length(problem, a), lb = brute_length(problem, b);
    const BrutePlan cand{u, std::max(la, lb), la + lb};
    const bool better = cand.unreachable != best.unreachable ? cand.unreachable < best.unreachable
                        : std::abs(cand.longest - best.longest) > kLengthTol
                            ? cand.longest < best.longest
                            : cand.total < best.total - kLengthTol;
    if (better) best = cand;
  }
  return best;
}

/// Every task once over both tours, each robot at least one.
void expect_valid_plan(const Problem& problem, const two_phase::CartesianPlan& plan) {
  std::vector<int> seen(problem.n_tasks(), 0);
  for (int b = 0; b < 2; ++b) {
    EXPECT_FALSE(plan.tours[b].empty());
    for (int p : plan.tours[b]) ++seen[p];
    EXPECT_NEAR(plan.length[b], two_phase::tour_length(problem, plan.tours[b]), kLengthTol);
    // Canonical orientation: lowest task first, then the lower of its two neighbours.
    const std::vector<int>& t = plan.tours[b];
    if (!t.empty()) {
      EXPECT_EQ(t.front(), *std::min_element(t.begin(), t.end()));
    }
    if (t.size() >= 3) {
      EXPECT_LT(t[1], t.back());
    }
  }
  for (int k : seen) EXPECT_EQ(k, 1);
}

/// Brute force over every configuration choice of a fixed closed order.
double brute_configs(const Problem& problem, int robot, const std::vector<int>& order) {
  const RobotTables& t = problem.robot(robot);
  double dwell = 0.0;
  for (int p : order) dwell += problem.dwell(p);
  if (order.size() == 1) return dwell;
  double best = kInf;
  std::vector<int> nodes(order.size());
  std::function<void(std::size_t)> go = [&](std::size_t i) {
    if (i == order.size()) {
      double time = dwell;
      for (std::size_t k = 0; k < nodes.size(); ++k)
        time += t.tau(nodes[k], nodes[(k + 1) % nodes.size()]);
      best = std::min(best, time);
      return;
    }
    for (int k = 0; k < kConfigs; ++k) {
      if (!t.valid[t.node(order[i], k)]) continue;
      nodes[i] = t.node(order[i], k);
      go(i + 1);
    }
  };
  go(0);
  return best;
}

TEST(Phase1, ExactMatchesBruteForceOverSplitsAndOrders) {
  for (int n : {2, 3, 5, 7}) {
    for (std::uint64_t seed : {1, 2, 3}) {
      const Problem problem(generate_cell(n, seed, "facing"));
      const two_phase::CartesianPlan plan = two_phase::plan_cartesian_exact(problem);
      EXPECT_TRUE(plan.exact);
      expect_valid_plan(problem, plan);
      const BrutePlan brute = brute_phase1(problem);
      EXPECT_NEAR(plan.longest(), brute.longest, kLengthTol) << "N " << n << " seed " << seed;
      EXPECT_NEAR(plan.length[0] + plan.length[1], brute.total, 1e-9)
          << "N " << n << " seed " << seed;
      // Each tour is itself optimal for its set.
      for (int b = 0; b < 2; ++b)
        EXPECT_NEAR(plan.length[b], brute_length(problem, plan.tours[b]), kLengthTol);
    }
  }
}

TEST(Phase1, KeepsTasksWithTheRobotThatReachesThem) {
  Cell cell = generate_cell(6, 4, "facing");
  bool placed = false;
  for (double x = 0.15; x <= 0.45 && !placed; x += 0.02) {
    for (double y = -0.4; y <= 0.4 && !placed; y += 0.05) {
      cell.tasks[2].xyz = {1.2 - x, y, 0.3};  // near the right robot
      const Problem probe(cell);
      placed = probe.robot(1).reachable(2) && !probe.robot(0).reachable(2);
    }
  }
  ASSERT_TRUE(placed);
  const Problem problem(cell);
  const two_phase::CartesianPlan plan = two_phase::plan_cartesian_exact(problem);
  EXPECT_NE(std::find(plan.tours[1].begin(), plan.tours[1].end(), 2), plan.tours[1].end());
  EXPECT_EQ(brute_phase1(problem).unreachable, 0);
  const Schedule s = two_phase::schedule(problem, plan);
  EXPECT_TRUE(s.tours[0].unreachable_tasks.empty());
  EXPECT_TRUE(s.tours[1].unreachable_tasks.empty());
}

TEST(Phase1, HeuristicIsValidAndNeverBeatsTheExactSplit) {
  int matched = 0, cases = 0;
  for (int n : {6, 9, 12}) {
    for (std::uint64_t seed : {5, 6, 7, 8}) {
      const Problem problem(generate_cell(n, seed, "facing"));
      const two_phase::CartesianPlan h = two_phase::plan_cartesian_heuristic(problem);
      const two_phase::CartesianPlan e = two_phase::plan_cartesian_exact(problem);
      EXPECT_FALSE(h.exact);
      expect_valid_plan(problem, h);
      EXPECT_GE(h.longest(), e.longest() - kLengthTol);
      EXPECT_LE(h.longest(), 1.25 * e.longest()) << "N " << n << " seed " << seed;
      ++cases;
      if (h.longest() <= e.longest() + 1e-9) ++matched;
    }
  }
  std::printf("[ info ] heuristic phase 1 matched the exact longest tour in %d of %d cells\n",
              matched, cases);
  EXPECT_GE(2 * matched, cases);
}

TEST(Phase1, LargeCellsUseTheHeuristic) {
  const Problem problem(generate_cell(20, 9, "facing"));
  const two_phase::CartesianPlan plan = two_phase::plan_cartesian(problem);
  EXPECT_FALSE(plan.exact);
  expect_valid_plan(problem, plan);
  EXPECT_TRUE(two_phase::plan_cartesian(Problem(generate_cell(12, 9, "facing"))).exact);
}

TEST(Phase2, ConfigurationsAreOptimalForTheFixedTour) {
  std::mt19937_64 rng(17);
  for (std::uint64_t seed : {10, 11, 12}) {
    Cell cell = generate_cell(7, seed, "mixed");
    for (std::size_t i = 0; i < cell.tasks.size(); ++i)
      cell.tasks[i].dwell = 0.05 * static_cast<double>(i % 3);
    const Problem problem(cell);
    for (int trial = 0; trial < 6; ++trial) {
      std::vector<int> order(7);
      std::iota(order.begin(), order.end(), 0);
      std::shuffle(order.begin(), order.end(), rng);
      order.resize(1 + trial % 6);
      for (int b = 0; b < 2; ++b) {
        const two_phase::ConfigPlan plan = two_phase::choose_configs(problem, b, order);
        ASSERT_EQ(plan.configs.size(), order.size());
        EXPECT_NEAR(plan.cycle_time, brute_configs(problem, b, order), kTimeTol);
        // The reported configurations attain the reported cycle time.
        Schedule s;
        s.tours.resize(2);
        for (std::size_t i = 0; i < order.size(); ++i) {
          EXPECT_TRUE(problem.robot(b).valid[problem.robot(b).node(order[i], plan.configs[i])]);
          s.tours[b].visits.push_back({order[i], plan.configs[i], 0.0});
        }
        compute_times(problem, s);
        EXPECT_NEAR(s.tours[b].cycle_time, plan.cycle_time, kTimeTol);
      }
    }
  }
}

TEST(TwoPhase, ScheduleFollowsThePlanAndIsNeverBelowTStar) {
  for (std::uint64_t seed : {20, 21, 22}) {
    const Problem problem(generate_cell(7, seed, "facing"));
    const two_phase::Result r = two_phase::solve(problem);
    for (int b = 0; b < 2; ++b) {
      ASSERT_EQ(r.schedule.tours[b].visits.size(), r.plan.tours[b].size());
      std::vector<int> order;
      for (std::size_t i = 0; i < r.plan.tours[b].size(); ++i) {
        EXPECT_EQ(r.schedule.tours[b].visits[i].task, r.plan.tours[b][i]);
        order.push_back(r.plan.tours[b][i]);
      }
      EXPECT_NEAR(r.schedule.tours[b].cycle_time, brute_configs(problem, b, order), kTimeTol);
    }
    const Evaluation e = BatchEvaluator(problem).evaluate(r.schedule);
    EXPECT_EQ(r.evaluation.collisions, e.collisions);
    EXPECT_NEAR(r.evaluation.objective, e.objective, 1e-12 * e.objective);
    const double t_star = exact::relaxed_optimum(problem).relaxed_optimum;
    EXPECT_GE(r.evaluation.cycle_time, t_star - kTimeTol);
  }
}

// ---- CLI
// --------------------------------------------------------------------------------------------

struct CliRun {
  int code;
  std::string out, err;
};

CliRun run_cli(const std::string& args) {
  // Unique per test and call: ctest runs the tests of this file in parallel.
  static int calls = 0;
  const std::string stem = ::testing::TempDir() + "two_phase_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                           std::to_string(++calls);
  const std::string out = stem + ".out", err = stem + ".err";
  const int status =
      std::system((std::string(CELLSCHED_CLI) + " " + args + " >" + out + " 2>" + err).c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  return {WEXITSTATUS(status), slurp(out), slurp(err)};
}

TEST(Cli, TwoPhaseWritesAResult) {
  const std::string config = std::string(CELLSCHED_SOURCE_DIR) + "/configs/facing_pumas.json";
  const CliRun r = run_cli("two-phase " + config);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "cellsched.result/1");
  EXPECT_EQ(j["search"]["solver"], "two-phase");
  EXPECT_TRUE(j["search"]["phase1_exact"].get<bool>());
  std::size_t visits = 0;
  for (const auto& robot : j["robots"]) visits += robot["tour"].size();
  EXPECT_EQ(visits, 8u);
  const CliRun missing = run_cli("two-phase /nonexistent/cell.json");
  EXPECT_EQ(missing.code, 2);
  EXPECT_TRUE(missing.out.empty());
}

}  // namespace
}  // namespace cellsched
