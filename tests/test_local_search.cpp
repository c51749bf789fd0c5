// The memetic preset's pieces: O(1) move deltas against full recomputation, the local search's
// guarantees (exact evaluation, never worse, no added collisions, local optimality against a
// brute-force neighbourhood), the broken-pairs distance against a set oracle, and the preset on
// the paper's case 1 against its certified optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <tuple>

#include "cellsched/config_choice.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/island.hpp"
#include "cellsched/ga/local_search.hpp"
#include "cellsched/ga/memetic.hpp"
#include "cellsched/ga/operators.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/problem.hpp"

namespace cellsched {
namespace {

constexpr double kTol = 1e-9;

/// A random closed tour of valid nodes of robot b over the tasks it reaches.
std::vector<int> random_tour(const Problem& problem, int b, int m, std::mt19937& rng) {
  const RobotTables& t = problem.robot(b);
  std::vector<int> tasks;
  for (int p = 0; p < problem.n_tasks(); ++p)
    if (t.reachable(p)) tasks.push_back(p);
  std::shuffle(tasks.begin(), tasks.end(), rng);
  tasks.resize(std::min<std::size_t>(tasks.size(), static_cast<std::size_t>(m)));
  std::vector<int> nodes;
  for (int p : tasks) {
    std::vector<int> valid;
    for (int k = 0; k < kConfigs; ++k)
      if (t.valid[t.node(p, k)]) valid.push_back(k);
    nodes.push_back(t.node(p, valid[rng() % valid.size()]));
  }
  return nodes;
}

TEST(LocalSearchMoves, DeltasMatchRecomputedTours) {
  std::mt19937 rng(5);
  for (std::uint64_t seed : {1, 2, 3}) {
    const Problem problem(generate_cell(11, seed, "facing"));
    for (int b = 0; b < 2; ++b) {
      const RobotTables& t = problem.robot(b);
      for (int m : {3, 5, 8, 11}) {
        const std::vector<int> nodes = random_tour(problem, b, m, rng);
        const int n = static_cast<int>(nodes.size());
        const double base = ga::tour_move_time(t, nodes);
        for (int i = 0; i + 1 < n; ++i)
          for (int j = i + 1; j < n; ++j) {
            std::vector<int> r = nodes;
            std::reverse(r.begin() + i, r.begin() + j + 1);
            EXPECT_NEAR(ga::two_opt_delta(t, nodes, i, j), ga::tour_move_time(t, r) - base, kTol)
                << "i " << i << " j " << j << " m " << n;
          }
        for (int len = 1; len <= 3 && len < n - 1; ++len)
          for (int i = 0; i + len <= n; ++i)
            for (int q = 0; q < n - len - 1; ++q)
              for (bool rev : {false, true}) {
                const std::vector<int> r = ga::apply_or_opt(nodes, i, len, q, rev);
                // Same tasks, once each.
                std::vector<int> a = nodes, c = r;
                std::sort(a.begin(), a.end());
                std::sort(c.begin(), c.end());
                ASSERT_EQ(a, c);
                EXPECT_NEAR(ga::or_opt_delta(t, nodes, i, len, q, rev),
                            ga::tour_move_time(t, r) - base, kTol);
              }
        for (int i = 0; i < n; ++i) {
          std::vector<int> r = nodes;
          r.erase(r.begin() + i);
          EXPECT_NEAR(ga::removal_delta(t, nodes, i), ga::tour_move_time(t, r) - base, kTol);
          // Another valid configuration of the same task in place.
          for (int k = 0; k < kConfigs; ++k) {
            const int node = t.node(nodes[i] / kConfigs, k);
            if (!t.valid[node]) continue;
            std::vector<int> s = nodes;
            s[i] = node;
            EXPECT_NEAR(ga::replacement_delta(t, nodes, i, node), ga::tour_move_time(t, s) - base,
                        kTol);
          }
        }
        // Insert a task missing from the tour after each visit.
        for (int p = 0; p < problem.n_tasks(); ++p) {
          if (!t.reachable(p)) continue;
          bool present = false;
          for (int v : nodes) present = present || v / kConfigs == p;
          if (present) continue;
          for (int k = 0; k < kConfigs; ++k) {
            if (!t.valid[t.node(p, k)]) continue;
            for (int j = 0; j < n; ++j) {
              std::vector<int> r = nodes;
              r.insert(r.begin() + j + 1, t.node(p, k));
              EXPECT_NEAR(ga::insertion_delta(t, nodes, j, t.node(p, k)),
                          ga::tour_move_time(t, r) - base, kTol);
            }
          }
        }
      }
    }
  }
}

/// (T, t_1 + t_2) of a schedule with fixed configurations.
std::pair<double, double> times(const Problem& problem, Schedule s) {
  compute_times(problem, s);
  return {s.cycle_time(), s.tours[0].cycle_time + s.tours[1].cycle_time};
}

/// Every schedule one move away from s (2-opt, one-task relocation within or between robots, a
/// swap between robots, each with every valid configuration at the moved task), built naively.
std::vector<Schedule> brute_neighbours(const Problem& problem, const Schedule& s) {
  std::vector<Schedule> out;
  for (int b = 0; b < 2; ++b) {
    const auto& v = s.tours[b].visits;
    const int m = static_cast<int>(v.size());
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j) {
        Schedule n = s;
        std::reverse(n.tours[b].visits.begin() + i, n.tours[b].visits.begin() + j + 1);
        out.push_back(n);
      }
    // Move one visit anywhere (same robot keeps its configuration; the other robot tries all).
    for (int i = 0; i < m; ++i) {
      for (int to = 0; to < 2; ++to) {
        if (to != b && m < 2) continue;
        const RobotTables& t = problem.robot(to);
        const int task = v[i].task;
        if (!t.reachable(task)) continue;
        for (int k = 0; k < kConfigs; ++k) {
          if (!t.valid[t.node(task, k)] || (to == b && k != v[i].config)) continue;
          Schedule base = s;
          base.tours[b].visits.erase(base.tours[b].visits.begin() + i);
          const auto& target = base.tours[to].visits;
          for (std::size_t at = 0; at <= target.size(); ++at) {
            Schedule n = base;
            n.tours[to].visits.insert(n.tours[to].visits.begin() + static_cast<std::ptrdiff_t>(at),
                                      {task, k, 0.0});
            out.push_back(n);
          }
        }
      }
    }
  }
  return out;
}

/// A random chromosome into c, and the evaluation of its decoded schedule with the best
/// configurations: what the local search must not end above.
Evaluation random_start(const Problem& problem, const BatchEvaluator& evaluator,
                        const ga::LocalSearch& search, ga::Rng& rng, Chromosome& c) {
  ga::randomise(c, problem.n_tasks(), rng, problem.n_robots());
  Schedule start = decode(problem, c);
  search.choose_all_configs(start);
  return evaluator.evaluate(start);
}

TEST(LocalSearch, ExactEvaluationNeverWorseAndLocallyOptimal) {
  for (std::uint64_t seed : {4, 5}) {
    Cell cell = generate_cell(9, seed, "facing");
    cell.collision.enabled = false;  // so every screened improvement is taken
    const Problem problem(cell);
    const BatchEvaluator evaluator(problem);
    ga::LocalSearch search(evaluator);
    ga::Rng rng(seed);
    for (int trial = 0; trial < 8; ++trial) {
      Chromosome c;
      const Evaluation before = random_start(problem, evaluator, search, rng, c);
      ga::LocalSearchStats stats;
      const Evaluation e = search.improve(c, 100000, &stats);
      ASSERT_TRUE(ga::is_valid(c, problem.n_tasks()));
      const Evaluation again = evaluator.evaluate(c);
      EXPECT_EQ(e.objective, again.objective);
      EXPECT_EQ(e.cycle_time, again.cycle_time);
      EXPECT_LE(e.objective, before.objective + kTol);
      EXPECT_GT(stats.screened, 0);
      // No neighbour is better in (T, sum) by more than the slack.
      const Schedule s = decode(problem, c);
      const auto [tm, ts] = times(problem, s);
      for (const Schedule& n : brute_neighbours(problem, s)) {
        const auto [nm, ns] = times(problem, n);
        EXPECT_FALSE(ga::better_times(nm, ns, tm, ts))
            << "a neighbour improves (" << tm << ", " << ts << ") to (" << nm << ", " << ns << ")";
      }
      // The configurations are the best for the final tours.
      for (int b = 0; b < 2; ++b) {
        std::vector<int> order;
        for (const Visit& v : s.tours[b].visits) order.push_back(v.task);
        EXPECT_NEAR(choose_configs(problem, b, order).cycle_time, s.tours[b].cycle_time, kTol);
      }
    }
  }
}

TEST(LocalSearch, AddsNoCollisionsAndRespectsTheBudget) {
  const Problem problem(
      io::load_cell(std::string(CELLSCHED_SOURCE_DIR) + "/configs/paper_case1.json"));
  const BatchEvaluator evaluator(problem);
  ga::LocalSearch search(evaluator);
  ga::Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    Chromosome c;
    const Evaluation before = random_start(problem, evaluator, search, rng, c);
    ga::LocalSearchStats stats;
    const Evaluation e = search.improve(c, 12, &stats);
    EXPECT_LE(stats.checked, 12);
    EXPECT_LE(e.objective, before.objective);
    EXPECT_LE(e.collisions + e.unreachable, before.collisions + before.unreachable);
    EXPECT_EQ(e.objective, evaluator.evaluate(c).objective);
  }
}

TEST(LocalSearch, LargeCellsWithNeighbourListsAddNoPenaltiesAndRespectTheBudget) {
  // N ≥ kNeighbourListMinTasks: batched descent and restricted screening (MODEL.md §6a).
  for (int m : {2, 3}) {
    const Problem problem(generate_cell(ga::kNeighbourListMinTasks + 6, 2,
                                        GenerateSpec{m == 2 ? "facing" : "line", m, 0.0}));
    const BatchEvaluator evaluator(problem);
    ga::LocalSearch search(evaluator);
    ga::Rng rng(5);
    int improved = 0;
    for (int trial = 0; trial < 3; ++trial) {
      Chromosome c;
      const Evaluation before = random_start(problem, evaluator, search, rng, c);
      ga::LocalSearchStats stats;
      const Evaluation e = search.improve(c, 60, &stats);
      EXPECT_LE(stats.checked, 60);
      EXPECT_LE(e.objective, before.objective);
      improved += e.objective < before.objective ? 1 : 0;
      EXPECT_LE(e.collisions + e.unreachable, before.collisions + before.unreachable);
      EXPECT_EQ(e.objective, evaluator.evaluate(c).objective);
    }
    EXPECT_GT(improved, 0);
  }
}

TEST(LocalSearch, HandsUnreachableTasksToTheRobotThatReachesThem) {
  const Problem problem(
      io::load_cell(std::string(CELLSCHED_SOURCE_DIR) + "/configs/mixed_cell.json"));
  const BatchEvaluator evaluator(problem);
  ga::LocalSearch search(evaluator);
  ga::Rng rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    Chromosome c;
    ga::randomise(c, problem.n_tasks(), rng);
    const Evaluation e = search.improve(c, 200);
    EXPECT_EQ(e.unreachable, 0) << "every task of this cell is reachable by some robot";
  }
}

/// Oracle: the share of x's tour edges (robot, unordered task pair) that y lacks.
double broken_pairs_oracle(const Chromosome& x, const Chromosome& y) {
  const auto edges = [](const Chromosome& c) {
    std::vector<std::tuple<int, int, int>> e;
    const int n = static_cast<int>(c.seq.size()), n1 = c.n1();
    for (int r = 0; r < 2; ++r) {
      const int lo = r == 0 ? 0 : n1, hi = r == 0 ? n1 : n;
      for (int i = lo; i < hi; ++i) {
        const int a = c.seq[i], b = c.seq[i + 1 < hi ? i + 1 : lo];
        e.emplace_back(r, std::min(a, b), std::max(a, b));
      }
    }
    return e;
  };
  const auto ex = edges(x), ey = edges(y);
  const std::set<std::tuple<int, int, int>> in_y(ey.begin(), ey.end());
  int broken = 0;
  for (const auto& e : ex) broken += in_y.count(e) ? 0 : 1;
  return static_cast<double>(broken) / static_cast<double>(x.seq.size());
}

TEST(BrokenPairs, MatchesTheEdgeSetOracle) {
  ga::Rng rng(11);
  for (int n : {2, 3, 5, 9, 14}) {
    for (int trial = 0; trial < 30; ++trial) {
      Chromosome a, b;
      ga::randomise(a, n, rng);
      ga::randomise(b, n, rng);
      EXPECT_DOUBLE_EQ(ga::broken_pairs_distance(a, b), broken_pairs_oracle(a, b));
      EXPECT_EQ(ga::broken_pairs_distance(a, a), 0.0);
      // The same tours reversed and rotated are the same solution.
      Chromosome r = a;
      const int n1 = a.n1();
      std::reverse(r.seq.begin(), r.seq.begin() + n1);
      std::rotate(r.seq.begin() + n1, r.seq.begin() + n1 + (n - n1) / 2, r.seq.end());
      EXPECT_EQ(ga::broken_pairs_distance(a, r), 0.0);
    }
  }
}

TEST(MemeticPreset, ReachesTheCertifiedOptimumOfPaperCase1) {
  // cellsched exact: certified optimum 1.2508 s (the paper GA ends at 1.688 s).
  io::Config config =
      io::load_config(std::string(CELLSCHED_SOURCE_DIR) + "/configs/paper_case1.json");
  ga::apply_preset(config.search, ga::Preset::memetic);
  config.search.stopping.generations = 40;
  const Problem problem(config.cell);
  const BatchEvaluator evaluator(problem);
  ga::Archipelago archipelago(evaluator, config.search);
  const ga::SearchResult r = archipelago.run();
  EXPECT_NEAR(r.best_evaluation.cycle_time, 1.2508, 5e-4);
  EXPECT_EQ(r.best_evaluation.collisions, 0);
  EXPECT_GT(r.local_search.accepted, 0);
}

TEST(MemeticPreset, PresetDefaultsAndIslandPresets) {
  ga::SearchSettings o;
  ga::apply_preset(o, ga::Preset::memetic);
  EXPECT_EQ(o.ga.population, 25);
  EXPECT_EQ(o.stopping.generations, 150);
  EXPECT_EQ(ga::island_preset(o, 0), ga::Preset::memetic);
  o.island_presets = {ga::Preset::paper, ga::Preset::memetic};
  o.islands = 3;
  EXPECT_EQ(ga::island_preset(o, 0), ga::Preset::paper);
  EXPECT_EQ(ga::island_preset(o, 1), ga::Preset::memetic);
  EXPECT_EQ(ga::island_preset(o, 2), ga::Preset::paper);
}

}  // namespace
}  // namespace cellsched
