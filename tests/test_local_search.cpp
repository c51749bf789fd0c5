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

/// How many of brute_neighbours(s) improve s's (T, t_1 + t_2) by more than the slack.
int improving_neighbours(const Problem& problem, const Schedule& s) {
  const auto [tm, ts] = times(problem, s);
  int count = 0;
  for (const Schedule& n : brute_neighbours(problem, s)) {
    const auto [nm, ns] = times(problem, n);
    count += ga::better_times(nm, ns, tm, ts) ? 1 : 0;
  }
  return count;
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
      EXPECT_EQ(improving_neighbours(problem, s), 0);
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

/// A generated cell of kNeighbourListMinTasks + extra tasks: facing for two robots, a line for m.
Cell large_cell(int extra, std::uint64_t seed, int m) {
  return generate_cell(ga::kNeighbourListMinTasks + extra, seed,
                       GenerateSpec{m == 2 ? "facing" : "line", m, 0.0});
}

TEST(LocalSearch, LargeCellsWithNeighbourListsAddNoPenaltiesAndRespectTheBudget) {
  // N ≥ kNeighbourListMinTasks: batched descent and restricted screening (MODEL.md §6a).
  for (int m : {2, 3}) {
    const Problem problem(large_cell(6, 2, m));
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

TEST(LocalSearch, DeepSearchOfALargeCellEndsAtALocalOptimumOfEveryMove) {
  // improve(…, deep): after the neighbour-list descent, every move is screened (MODEL.md §6a).
  // Oracle: no schedule one move away, built naively, improves (T, t_1 + t_2); without collisions
  // every screened improvement is taken. The fast search stops short of that on some starts.
  Cell cell = large_cell(6, 4, 2);
  cell.collision.enabled = false;
  const Problem problem(cell);
  const BatchEvaluator evaluator(problem);
  ga::LocalSearch search(evaluator);
  ga::Rng rng(7);
  int fast_short = 0;
  for (int trial = 0; trial < 3; ++trial) {
    Chromosome c;
    const Evaluation before = random_start(problem, evaluator, search, rng, c);
    const auto improving = [&](const Chromosome& x) {
      return improving_neighbours(problem, decode(problem, x));
    };
    Chromosome fast = c;
    search.improve(fast, 100000);
    fast_short += improving(fast) > 0 ? 1 : 0;
    const Evaluation e = search.improve(c, 100000, nullptr, true);
    EXPECT_LE(e.objective, before.objective);
    EXPECT_EQ(e.objective, evaluator.evaluate(c).objective);
    EXPECT_EQ(improving(c), 0) << "trial " << trial;
  }
  EXPECT_GT(fast_short, 0);
}

/// (T, Σ t_β) of s with its configurations, robots in order.
std::pair<double, double> all_times(const Problem& problem, Schedule s) {
  compute_times(problem, s);
  double mx = 0.0, sm = 0.0;
  for (std::size_t b = 0; b < s.tours.size(); ++b) {
    mx = b == 0 ? s.tours[b].cycle_time : std::max(mx, s.tours[b].cycle_time);
    sm += s.tours[b].cycle_time;
  }
  return {mx, sm};
}

/// How many moves of the large-cell neighbourhood (MODEL.md §6a: each task's 10 nearest tasks,
/// symmetrised; 2-opt, or-opt, relocate, swap where they join neighbours) improve s's (T, Σ t_β),
/// each built naively and timed from scratch; `moves` counts every move built.
int brute_improving_large(const Problem& problem, const Schedule& s, int& moves) {
  const int n = problem.n_tasks(), robots = problem.n_robots();
  std::vector<std::uint8_t> near(static_cast<std::size_t>(n) * n, 0);
  for (int p = 0; p < n; ++p) {
    std::vector<std::pair<double, int>> d;
    for (int q = 0; q < n; ++q)
      d.emplace_back((problem.cell().tasks[p].xyz - problem.cell().tasks[q].xyz).norm(), q);
    std::sort(d.begin(), d.end());
    for (int k = 0; k <= ga::kNeighbours; ++k)
      near[p * n + d[k].second] = near[d[k].second * n + p] = 1;
  }
  const auto joined = [&](int p, int q) { return near[p * n + q] != 0; };
  // Plain variables: a lambda may not capture structured bindings before clang 16.
  const auto times = all_times(problem, s);
  const auto& tm = times.first;
  const auto& ts = times.second;
  int improving = 0;
  moves = 0;
  const auto judge = [&](const Schedule& x) {
    ++moves;
    const auto [nm, ns] = all_times(problem, x);
    if (ga::better_times(nm, ns, tm, ts)) ++improving;
  };
  for (int b = 0; b < robots; ++b) {
    const auto& v = s.tours[b].visits;
    const int m = static_cast<int>(v.size());
    for (int i = 0; i + 1 < m; ++i)
      for (int j = i + 1; j < m; ++j) {
        if ((i == 0 && j == m - 1) || !joined(v[i].task, v[(j + 1) % m].task)) continue;
        Schedule x = s;
        std::reverse(x.tours[b].visits.begin() + i, x.tours[b].visits.begin() + j + 1);
        judge(x);
      }
    std::vector<int> nodes;
    for (const Visit& w : v) nodes.push_back(w.task * kConfigs + w.config);
    for (int len = 1; len <= 3 && len < m - 1; ++len)
      for (int i = 0; i + len <= m; ++i)
        for (int q = 0; q < m - len - 1; ++q)
          for (int r = 0; r < (len > 1 ? 2 : 1); ++r) {
            const int end = v[r != 0 ? i + len - 1 : i].task;
            if (!joined(v[(i + len + q) % m].task, end)) continue;
            Schedule x = s;
            const std::vector<int> out = ga::apply_or_opt(nodes, i, len, q, r != 0);
            for (int k = 0; k < m; ++k) x.tours[b].visits[k] = {out[k] / kConfigs, out[k] % kConfigs};
            judge(x);
          }
  }
  for (int a = 0; a < robots; ++a)
    for (int b = 0; b < robots; ++b) {
      if (a == b) continue;
      const auto& va = s.tours[a].visits;
      const auto& vb = s.tours[b].visits;
      const int ma = static_cast<int>(va.size()), mb = static_cast<int>(vb.size());
      const RobotTables& tb = problem.robot(b);
      const RobotTables& ta = problem.robot(a);
      if (!(robots == 2 && ma + s.tours[a].unreachable_tasks.size() < 2))
        for (int i = 0; i < ma; ++i)
          for (int l = 0; l < kConfigs; ++l) {
            if (!tb.reachable(va[i].task) || !tb.valid[tb.node(va[i].task, l)]) continue;
            for (int j = 0; j < std::max(mb, 1); ++j) {
              if (mb > 1 && !joined(va[i].task, vb[j].task) &&
                  !joined(va[i].task, vb[(j + 1) % mb].task))
                continue;
              Schedule x = s;
              x.tours[a].visits.erase(x.tours[a].visits.begin() + i);
              auto& to = x.tours[b].visits;
              to.insert(to.empty() ? to.end() : to.begin() + j + 1, Visit{va[i].task, l});
              judge(x);
            }
          }
      if (b < a) continue;
      for (int i = 0; i < ma; ++i)
        for (int j = 0; j < mb; ++j) {
          const int p = va[i].task, q = vb[j].task;
          if (!tb.reachable(p) || !ta.reachable(q)) continue;
          if (mb > 1 && !joined(p, vb[(j + mb - 1) % mb].task) && !joined(p, vb[(j + 1) % mb].task))
            continue;
          for (int la = 0; la < kConfigs; ++la)
            for (int lb = 0; lb < kConfigs; ++lb) {
              if (!ta.valid[ta.node(q, la)] || !tb.valid[tb.node(p, lb)]) continue;
              Schedule x = s;
              x.tours[a].visits[i] = {q, la};
              x.tours[b].visits[j] = {p, lb};
              judge(x);
            }
        }
    }
  return improving;
}

TEST(LocalSearch, IncrementalDescentReachesALocalOptimumOfTheFullScan) {
  // The don't-look-bit descent of large cells (only anchors near a change are rescreened) against
  // the slow oracle: afterwards no move of the neighbourhood, built and timed naively, improves.
  for (int m : {2, 3}) {
    const Problem problem(large_cell(2, 3, m));
    const BatchEvaluator evaluator(problem);
    ga::LocalSearch search(evaluator);
    ga::Rng rng(11);
    Chromosome c;
    random_start(problem, evaluator, search, rng, c);
    Schedule s = decode(problem, c);
    search.choose_all_configs(s);
    int moves = 0;
    EXPECT_GT(brute_improving_large(problem, s, moves), 0);  // a random start is no optimum
    const auto [t0, s0] = all_times(problem, s);
    EXPECT_GT(search.descend_screened(s), 0);
    const auto [t1, s1] = all_times(problem, s);
    EXPECT_TRUE(ga::better_times(t1, s1, t0, s0));
    double stored = 0.0;  // the descent keeps the tours' times current
    for (const RobotTour& tour : s.tours) stored += tour.cycle_time;
    EXPECT_NEAR(stored, s1, kTol);
    EXPECT_EQ(search.count_improving(s), 0);
    EXPECT_EQ(brute_improving_large(problem, s, moves), 0);
    EXPECT_GT(moves, 1000);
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
