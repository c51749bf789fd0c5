// The reference solvers for cells of M > 2 robots (MODEL.md §7): T* against brute force over every
// assignment of tasks to robots (robots may stay empty), every order and every configuration; the
// exact optimum against brute-force enumeration of every schedule with a synthetic collision model
// and with the real one; two-phase's M-way phase 1 against brute force; limits and the CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/error.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/solvers/exact.hpp"
#include "cellsched/solvers/two_phase.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTimeTol = 1e-9;

/// A facing cell with a third robot behind the tasks and, for m = 4, a fourth in front: four
/// PUMA 560s in a ring around a shared workspace. With `dwell`, task i dwells dwell·(1 + i mod 3).
Cell ring_cell(int n, std::uint64_t seed, int m, double dwell = 0.0) {
  Cell cell = generate_cell(n, seed, "facing");
  for (std::size_t i = 0; i < cell.tasks.size(); ++i)
    cell.tasks[i].dwell = dwell * static_cast<double>(1 + i % 3);
  const Robot proto = cell.robots[0];
  const double y[] = {0.55, -0.55}, yaw[] = {-90, 90};
  const char* names[] = {"back", "front"};
  for (int k = 0; k + 2 < m; ++k) {
    Robot r = proto;
    r.name = names[k];
    r.base = make_pose({0.6, y[k], 0.0}, Vec3(0, 0, yaw[k] * M_PI / 180));
    cell.robots.push_back(r);
  }
  return cell;
}

// ---- Brute force -------------------------------------------------------------------------------

using Tours = std::vector<std::pair<std::vector<int>, double>>;  ///< (nodes p·8 + k, cycle time)

/// Every closed tour of a robot over a task set: every permutation and valid configuration.
Tours all_tours(const Problem& problem, int robot, std::uint32_t set) {
  const RobotTables& t = problem.robot(robot);
  std::vector<int> tasks;
  for (int p = 0; p < problem.n_tasks(); ++p)
    if (set >> p & 1) tasks.push_back(p);
  Tours out;
  if (tasks.empty()) return {{{}, 0.0}};
  std::vector<int> nodes(tasks.size());
  std::function<void(std::size_t)> assign = [&](std::size_t i) {
    if (i == tasks.size()) {
      double time = 0.0;
      for (int v : nodes) time += problem.dwell(v / kConfigs);
      if (nodes.size() >= 2)
        for (std::size_t k = 0; k < nodes.size(); ++k)
          time += t.tau(nodes[k], nodes[(k + 1) % nodes.size()]);
      out.emplace_back(nodes, time);
      return;
    }
    for (int k = 0; k < kConfigs; ++k) {
      if (!t.valid[t.node(tasks[i], k)]) continue;
      nodes[i] = t.node(tasks[i], k);
      assign(i + 1);
    }
  };
  do {
    assign(0);
  } while (std::next_permutation(tasks.begin(), tasks.end()));
  return out;
}

/// Calls f(sets) for every assignment of each task to a robot that reaches it.
void for_each_assignment(const Problem& problem,
                         const std::function<void(const std::vector<std::uint32_t>&)>& f) {
  std::vector<std::uint32_t> sets(problem.n_robots(), 0);
  std::function<void(int)> go = [&](int p) {
    if (p == problem.n_tasks()) {
      f(sets);
      return;
    }
    for (int b = 0; b < problem.n_robots(); ++b) {
      if (!problem.robot(b).reachable(p)) continue;
      sets[b] |= 1u << p;
      go(p + 1);
      sets[b] &= ~(1u << p);
    }
  };
  go(0);
}

/// The tours of (robot, set), computed once.
class TourCache {
 public:
  explicit TourCache(const Problem& problem) : problem_(problem) {}
  const Tours& get(int robot, std::uint32_t set) {
    auto it = cache_.find({robot, set});
    if (it == cache_.end())
      it = cache_.emplace(std::make_pair(robot, set), all_tours(problem_, robot, set)).first;
    return it->second;
  }
  double best(int robot, std::uint32_t set) {
    double b = kInf;
    for (const auto& [nodes, t] : get(robot, set)) b = std::min(b, t);
    return b;
  }

 private:
  const Problem& problem_;
  std::map<std::pair<int, std::uint32_t>, Tours> cache_;
};

double brute_relaxed(const Problem& problem) {
  TourCache cache(problem);
  double best = kInf;
  for_each_assignment(problem, [&](const std::vector<std::uint32_t>& sets) {
    double t = 0.0;
    for (int b = 0; b < problem.n_robots(); ++b) t = std::max(t, cache.best(b, sets[b]));
    best = std::min(best, t);
  });
  return best;
}

std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

/// A deterministic stand-in for the collision model over the whole timeline of every tour.
int hash_collisions(const std::vector<std::vector<int>>& tours, std::uint64_t salt, int percent) {
  std::uint64_t h = mix(salt + 1);
  for (const std::vector<int>& tour : tours) {
    for (int v : tour) h = mix(h ^ static_cast<std::uint64_t>(v + 1));
    h = mix(h ^ 0xABCDEFULL);
  }
  if (static_cast<int>(h % 100) >= percent) return 0;
  return 1 + static_cast<int>((h >> 20) % 3);
}

std::vector<std::vector<int>> nodes_of(const Problem& problem, const Schedule& s) {
  std::vector<std::vector<int>> out;
  for (std::size_t b = 0; b < s.tours.size(); ++b) {
    out.emplace_back();
    for (const Visit& v : s.tours[b].visits)
      out.back().push_back(problem.robot(static_cast<int>(b)).node(v.task, v.config));
  }
  return out;
}

/// The hash model, and every schedule with T below `below` colliding once.
exact::CollisionCount hash_model(const Problem& problem, std::uint64_t salt, int percent,
                                 double below = 0.0) {
  return [&problem, salt, percent, below](const Schedule& s) {
    return s.cycle_time() < below ? 1 : hash_collisions(nodes_of(problem, s), salt, percent);
  };
}

struct BruteOptimum {
  double objective = kInf;
  double collision_free_time = kInf;
};

/// Every schedule of every assignment (all tours of every robot), the hash model's collisions.
BruteOptimum brute_optimum_hash(const Problem& problem, std::uint64_t salt, int percent,
                                double below = 0.0) {
  TourCache cache(problem);
  const double ct = problem.cell().collision.penalty;
  const int m = problem.n_robots();
  BruteOptimum best;
  for_each_assignment(problem, [&](const std::vector<std::uint32_t>& sets) {
    std::vector<const Tours*> tours;
    for (int b = 0; b < m; ++b) tours.push_back(&cache.get(b, sets[b]));
    std::vector<std::vector<int>> pick(m);
    std::function<void(int, double)> go = [&](int b, double t) {
      if (t >= best.objective) return;  // E ≥ T: cannot improve either result
      if (b == m) {
        const int c = t < below ? 1 : hash_collisions(pick, salt, percent);
        best.objective = std::min(best.objective, std::exp(ct * c) * t);
        if (c == 0) best.collision_free_time = std::min(best.collision_free_time, t);
        return;
      }
      for (const auto& [nodes, time] : *tours[b]) {
        pick[b] = nodes;
        go(b + 1, std::max(t, time));
      }
    };
    go(0, 0.0);
  });
  return best;
}

exact::Options quiet_options() {
  exact::Options o;
  o.budget_s = 20;
  o.threads = 2;
  return o;
}

// ---- Relaxed optimum ---------------------------------------------------------------------------

TEST(MultiRelaxed, MatchesBruteForceOverAllAssignments) {
  struct Case {
    int n, m;
    std::uint64_t seed;
  };
  for (const Case& c :
       {Case{3, 3, 1}, Case{4, 3, 2}, Case{5, 3, 3}, Case{6, 3, 4}, Case{4, 4, 5}, Case{5, 4, 6}}) {
    const Problem problem(ring_cell(c.n, c.seed, c.m));
    const double brute = brute_relaxed(problem);
    const exact::Result r = exact::relaxed_optimum(problem, quiet_options());
    const std::string what = "N " + std::to_string(c.n) + " M " + std::to_string(c.m);
    EXPECT_NEAR(r.relaxed_optimum, brute, kTimeTol) << what;
    ASSERT_EQ(static_cast<int>(r.relaxed_schedule.tours.size()), c.m) << what;
    EXPECT_NEAR(BatchEvaluator(problem, false).evaluate(r.relaxed_schedule).cycle_time, brute,
                kTimeTol)
        << what;
    EXPECT_EQ(BatchEvaluator(problem, false).evaluate(r.relaxed_schedule).unreachable, 0) << what;
  }
}

TEST(MultiRelaxed, TasksARobotMayNotDoAreLeftToTheOthers) {
  Cell cell = ring_cell(5, 8, 3, 0.05);
  cell.tasks[0].allowed = 0b001;  // left only
  cell.tasks[1].allowed = 0b110;  // right or back
  cell.tasks[2].allowed = 0b100;  // back only
  const Problem problem(cell);
  const exact::Result r = exact::relaxed_optimum(problem, quiet_options());
  EXPECT_NEAR(r.relaxed_optimum, brute_relaxed(problem), kTimeTol);
  for (int b = 0; b < 3; ++b)
    for (const Visit& v : r.relaxed_schedule.tours[b].visits)
      EXPECT_TRUE(cell.tasks[v.task].allows(b)) << "robot " << b << " task " << v.task;
  // The exact optimum too, against brute force (schedules giving a task to a robot that may not
  // do it are not among those the search certifies against: their T can drop to 0, MODEL.md §4).
  exact::Options o = quiet_options();
  o.collisions = hash_model(problem, 9, 95, 1.1 * r.relaxed_optimum);
  const exact::Result e = exact::solve(problem, o);
  const BruteOptimum b = brute_optimum_hash(problem, 9, 95, 1.1 * r.relaxed_optimum);
  EXPECT_EQ(e.evaluation.collisions, 0);
  EXPECT_NEAR(e.evaluation.cycle_time, b.collision_free_time, kTimeTol);
  EXPECT_GT(e.objective_lower_bound, 0.0);
}

TEST(MultiRelaxed, ARobotMayStayEmpty) {
  // Two tasks and three robots: some robot gets nothing and rests at home.
  const Problem problem(ring_cell(2, 7, 3));
  const exact::Result r = exact::relaxed_optimum(problem, quiet_options());
  EXPECT_NEAR(r.relaxed_optimum, brute_relaxed(problem), kTimeTol);
  int empty = 0;
  for (const RobotTour& t : r.relaxed_schedule.tours) empty += t.visits.empty() ? 1 : 0;
  EXPECT_GE(empty, 1);
}

TEST(MultiRelaxed, ARobotThatReachesNothingRestsAtHome) {
  Cell cell = ring_cell(5, 12, 4, 0.05);
  cell.robots[3].base = make_pose({0.6, -3.0, 0.0}, Vec3(0, 0, M_PI / 2));  // far away
  const Problem problem(cell);
  for (int p = 0; p < 5; ++p) ASSERT_FALSE(problem.robot(3).reachable(p));
  exact::Options o = quiet_options();
  o.collisions = hash_model(problem, 3, 90, 0.0);
  const exact::Result r = exact::solve(problem, o);
  EXPECT_NEAR(r.relaxed_optimum, brute_relaxed(problem), kTimeTol);
  ASSERT_EQ(r.schedule.tours.size(), 4u);
  EXPECT_TRUE(r.schedule.tours[3].visits.empty());
  EXPECT_TRUE(r.schedule.tours[3].unreachable_tasks.empty());
  EXPECT_NEAR(r.evaluation.cycle_time, brute_optimum_hash(problem, 3, 90).collision_free_time,
              kTimeTol);
  const two_phase::Result t = two_phase::solve(problem);
  EXPECT_TRUE(t.schedule.tours[3].visits.empty());
  EXPECT_EQ(t.evaluation.unreachable, 0);
}

// ---- Exact optimum with collisions -------------------------------------------------------------

TEST(MultiExact, MatchesBruteForceWithSyntheticCollisions) {
  struct Case {
    int n, m;
    std::uint64_t seed;
    int percent;
    double below;  ///< every schedule with T < below·T* collides
  };
  // With dwell: a robot on one task without dwell would have t = 0, and a schedule of such tours
  // T = 0 = E whatever it hits (MODEL.md §4).
  int above_relaxed = 0;
  for (const Case& c : {Case{3, 3, 31, 90, 0}, Case{4, 3, 32, 97, 1.1}, Case{5, 3, 33, 99, 0},
                        Case{5, 3, 37, 95, 1.2}, Case{4, 3, 34, 60, 0}, Case{3, 4, 35, 95, 1.1},
                        Case{4, 4, 36, 99, 1.3}}) {
    const Problem problem(ring_cell(c.n, c.seed, c.m, 0.05));
    const double below = c.below * brute_relaxed(problem);
    const BruteOptimum b = brute_optimum_hash(problem, c.seed, c.percent, below);
    ASSERT_LT(b.collision_free_time, kInf);
    exact::Options o = quiet_options();
    o.collisions = hash_model(problem, c.seed, c.percent, below);
    const exact::Result r = exact::solve(problem, o);
    const std::string what = "N " + std::to_string(c.n) + " M " + std::to_string(c.m);
    EXPECT_EQ(r.stop, exact::StopReason::optimal) << what;
    EXPECT_EQ(r.evaluation.collisions, 0) << what;
    EXPECT_EQ(r.evaluation.unreachable, 0) << what;
    EXPECT_NEAR(r.evaluation.cycle_time, b.collision_free_time, kTimeTol) << what;
    EXPECT_NEAR(r.lower_bound, r.evaluation.cycle_time, kTimeTol) << what;
    EXPECT_NEAR(r.relaxed_optimum, brute_relaxed(problem), kTimeTol) << what;
    EXPECT_EQ(o.collisions(r.schedule), 0) << what;
    // Certified only where no assignment of an unreachable task can undercut it (MODEL.md §7).
    if (r.certified) {
      EXPECT_NEAR(r.evaluation.objective, b.objective, kTimeTol) << what;
    }
    if (r.evaluation.cycle_time > r.relaxed_optimum + kTimeTol) ++above_relaxed;
    std::printf("[ info ] %s: T* %.6f, optimum %.6f, %llu schedules checked\n", what.c_str(),
                r.relaxed_optimum, r.evaluation.cycle_time,
                static_cast<unsigned long long>(r.schedules_checked));
  }
  EXPECT_GE(above_relaxed, 3) << "the cases should make the optimum differ from T*";
}

TEST(MultiExact, MatchesBruteForceWithTheRealCollisionModel) {
  for (const auto& [n, robots, seed] : std::vector<std::tuple<int, int, std::uint64_t>>{
           {3, 3, 51}, {4, 3, 52}, {4, 3, 53}, {3, 4, 54}, {4, 4, 55}}) {
    const int m = robots;  // a named copy: clang 14 cannot capture a structured binding
    const Problem problem(ring_cell(n, seed, m));
    const BatchEvaluator evaluator(problem);
    const double cap = 1.25 * brute_relaxed(problem);
    TourCache cache(problem);
    std::vector<std::pair<double, std::vector<std::vector<int>>>> all;
    for_each_assignment(problem, [&](const std::vector<std::uint32_t>& sets) {
      std::vector<std::vector<int>> pick(m);
      std::function<void(int, double)> go = [&](int b, double t) {
        if (t > cap) return;
        if (b == m) {
          all.emplace_back(t, pick);
          return;
        }
        for (const auto& [nodes, time] : cache.get(b, sets[b])) {
          pick[b] = nodes;
          go(b + 1, std::max(t, time));
        }
      };
      go(0, 0.0);
    });
    std::stable_sort(all.begin(), all.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    double brute = kInf;
    for (const auto& [t, tours] : all) {
      Schedule s;
      s.tours.resize(m);
      for (int b = 0; b < m; ++b)
        for (int v : tours[b]) s.tours[b].visits.push_back({v / kConfigs, v % kConfigs, 0.0});
      if (evaluator.evaluate(s).collisions == 0) {
        brute = t;
        break;
      }
    }
    const exact::Result r = exact::solve(problem, quiet_options());
    const std::string what = "N " + std::to_string(n) + " M " + std::to_string(m);
    if (brute < kInf) {
      EXPECT_EQ(r.evaluation.collisions, 0) << what;
      EXPECT_NEAR(r.evaluation.cycle_time, brute, kTimeTol) << what;
      EXPECT_EQ(evaluator.evaluate(r.schedule).collisions, 0) << what;
    } else {
      EXPECT_TRUE(r.evaluation.collisions > 0 || r.evaluation.cycle_time > cap) << what;
      EXPECT_GE(r.lower_bound, std::min(cap, r.evaluation.cycle_time) - kTimeTol) << what;
    }
    // Never below the brute-force collision-free optimum.
    if (r.evaluation.collisions == 0) {
      EXPECT_GE(r.evaluation.cycle_time, brute - kTimeTol);
    }
  }
}

TEST(MultiExact, BudgetStopsWithAnHonestBound) {
  const Problem problem(ring_cell(9, 61, 3));
  exact::Options o = quiet_options();
  o.budget_s = 0.3;
  o.collisions = [](const Schedule&) { return 1; };
  const exact::Result r = exact::solve(problem, o);
  EXPECT_EQ(r.stop, exact::StopReason::budget);
  EXPECT_FALSE(r.certified);
  EXPECT_EQ(r.evaluation.collisions, 1);
  EXPECT_GE(r.lower_bound, r.relaxed_optimum - kTimeTol);
  EXPECT_LE(r.objective_lower_bound, r.evaluation.objective);
  EXPECT_NEAR(r.evaluation.cycle_time, r.relaxed_optimum, kTimeTol);
  EXPECT_GT(r.schedules_checked, 1u);
}

TEST(MultiExact, DeterministicAcrossThreadCounts) {
  const Problem problem(ring_cell(7, 81, 3));
  exact::Options o = quiet_options();
  const double t_star = exact::relaxed_optimum(problem, o).relaxed_optimum;
  o.collisions = hash_model(problem, 81, 95, 1.1 * t_star);
  o.threads = 1;
  const exact::Result a = exact::solve(problem, o);
  o.threads = 2;
  const exact::Result b = exact::solve(problem, o);
  EXPECT_EQ(nodes_of(problem, a.schedule), nodes_of(problem, b.schedule));
  EXPECT_EQ(a.schedules_checked, b.schedules_checked);
  EXPECT_EQ(a.relaxed_optimum, b.relaxed_optimum);
  EXPECT_GT(a.schedules_checked, 100u);
}

TEST(MultiLimits, TheRobotDpIsRefusedBeyondTheBudget) {
  const Problem problem(ring_cell(22, 91, 3));
  try {
    exact::check_solvable(problem, std::size_t{1} << 40, 1.0);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--budget"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(exact::check_solvable(Problem(ring_cell(12, 92, 3)), std::size_t{1} << 33, 60));
  EXPECT_NO_THROW(exact::check_solvable(Problem(ring_cell(10, 93, 4)), std::size_t{1} << 33, 60));
}

// ---- Two-phase ---------------------------------------------------------------------------------

double distance(const Problem& problem, int p, int q) {
  return (problem.cell().tasks[p].xyz - problem.cell().tasks[q].xyz).norm();
}

double brute_length(const Problem& problem, std::uint32_t set) {
  std::vector<int> tasks;
  for (int p = 0; p < problem.n_tasks(); ++p)
    if (set >> p & 1) tasks.push_back(p);
  if (tasks.size() < 2) return 0.0;
  double best = kInf;
  do {
    double len = 0.0;
    for (std::size_t i = 0; i < tasks.size(); ++i)
      len += distance(problem, tasks[i], tasks[(i + 1) % tasks.size()]);
    best = std::min(best, len);
  } while (std::next_permutation(tasks.begin(), tasks.end()));
  return best;
}

void expect_valid_plan(const Problem& problem, const two_phase::CartesianPlan& plan) {
  ASSERT_EQ(static_cast<int>(plan.tours.size()), problem.n_robots());
  std::vector<int> seen(problem.n_tasks(), 0);
  for (int b = 0; b < problem.n_robots(); ++b) {
    for (int p : plan.tours[b]) {
      ++seen[p];
      EXPECT_TRUE(problem.robot(b).reachable(p)) << "robot " << b << " task " << p;
    }
    EXPECT_NEAR(plan.length[b], two_phase::tour_length(problem, plan.tours[b]), 1e-12);
  }
  for (int k : seen) EXPECT_EQ(k, 1);
}

TEST(MultiTwoPhase, ExactPhase1MatchesBruteForce) {
  for (const auto& [n, m, seed] : std::vector<std::tuple<int, int, std::uint64_t>>{
           {4, 3, 1}, {6, 3, 2}, {7, 3, 3}, {5, 4, 4}, {6, 4, 5}}) {
    const Problem problem(ring_cell(n, seed, m));
    const two_phase::CartesianPlan plan = two_phase::plan_cartesian_exact(problem);
    EXPECT_TRUE(plan.exact);
    expect_valid_plan(problem, plan);
    std::map<std::uint32_t, double> len;
    double longest = kInf;
    for_each_assignment(problem, [&](const std::vector<std::uint32_t>& sets) {
      double l = 0.0;
      for (std::uint32_t s : sets) {
        if (!len.count(s)) len[s] = brute_length(problem, s);
        l = std::max(l, len[s]);
      }
      longest = std::min(longest, l);
    });
    EXPECT_NEAR(plan.longest(), longest, 1e-12) << "N " << n << " M " << m;
  }
}

TEST(MultiTwoPhase, ScheduleIsValidAndNeverBelowTStar) {
  for (const auto& [n, m, seed] :
       std::vector<std::tuple<int, int, std::uint64_t>>{{7, 3, 20}, {8, 4, 21}, {14, 3, 22}}) {
    const Problem problem(ring_cell(n, seed, m));
    const two_phase::Result r = two_phase::solve(problem);
    EXPECT_EQ(r.plan.exact, n <= two_phase::kExactMaxTasks);
    expect_valid_plan(problem, r.plan);
    ASSERT_EQ(static_cast<int>(r.schedule.tours.size()), m);
    const Evaluation e = BatchEvaluator(problem).evaluate(r.schedule);
    EXPECT_EQ(e.unreachable, 0);
    EXPECT_EQ(r.evaluation.collisions, e.collisions);
    EXPECT_NEAR(r.evaluation.objective, e.objective, 1e-12 * e.objective);
    if (n <= 10) {
      const double t_star = exact::relaxed_optimum(problem, quiet_options()).relaxed_optimum;
      EXPECT_GE(r.evaluation.cycle_time, t_star - kTimeTol);
    }
  }
}

TEST(MultiTwoPhase, HeuristicIsValidAndNeverBeatsTheExactSplit) {
  for (const auto& [n, m, seed] :
       std::vector<std::tuple<int, int, std::uint64_t>>{{8, 3, 30}, {10, 3, 31}, {9, 4, 32}}) {
    const Problem problem(ring_cell(n, seed, m));
    const two_phase::CartesianPlan h = two_phase::plan_cartesian_heuristic(problem);
    const two_phase::CartesianPlan e = two_phase::plan_cartesian_exact(problem);
    EXPECT_FALSE(h.exact);
    expect_valid_plan(problem, h);
    EXPECT_GE(h.longest(), e.longest() - 1e-12);
    EXPECT_LE(h.longest(), 1.25 * e.longest()) << "N " << n << " M " << m;
  }
}

// ---- CLI ---------------------------------------------------------------------------------------

TEST(MultiCli, ExactAndTwoPhaseWriteResultsForRingCells) {
  const test::TempDir dir("exact-multi");
  for (const std::string name : {"ring3_n12.json", "ring4_n10.json"}) {
    const std::string config = test::source_path("tests/data/" + name);
    for (const std::string command : {"two-phase", "exact --budget 30 --threads 2"}) {
      const test::CliResult r =
          test::run_cli(command + " " + test::shell_quote(config), dir.path());
      ASSERT_EQ(r.exit_code, 0) << command << " " << name << ": " << r.err;
      const nlohmann::json j = nlohmann::json::parse(r.out);
      const std::size_t robots = name[4] == '3' ? 3 : 4;
      ASSERT_EQ(j["robots"].size(), robots);
      std::size_t visits = 0;
      for (const auto& robot : j["robots"]) visits += robot["tour"].size();
      EXPECT_EQ(visits, name[4] == '3' ? 12u : 10u);
      if (command == "two-phase") continue;
      // Both cells are certified well within the default budget (every robot reaches every task).
      EXPECT_TRUE(j["search"]["certified"].get<bool>()) << name;
      EXPECT_EQ(j["collisions"], 0);
      EXPECT_NEAR(j["search"]["lower_bound_s"].get<double>(), j["cycle_time_s"].get<double>(),
                  kTimeTol);
    }
  }
}

}  // namespace
}  // namespace cellsched
