// Reference solver `exact` (MODEL.md §7): the Held–Karp tables against brute force over every
// order and configuration, T* against brute force over every split, and the exact optimum under
// the collision model against brute-force enumeration of every schedule (all splits, all orders
// with every start task and direction, all configurations), with a synthetic collision model and
// with the real one. Plus the memory refusal, budgets, determinism and the CLI.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/collision.hpp"
#include "cellsched/collision_obstacles.hpp"
#include "cellsched/error.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/solvers/exact.hpp"
#include "cellsched/timeline.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Cycle times that went through different summation orders agree to this (s).
constexpr double kTimeTol = 1e-9;

// ---- Brute force
// ---------------------------------------------------------------------------------

/// Cycle time of a closed tour given as nodes p·8 + k, summed independently of the library.
double tour_time(const Problem& problem, int robot, const std::vector<int>& nodes) {
  const RobotTables& t = problem.robot(robot);
  double time = 0.0;
  for (int v : nodes) time += problem.dwell(v / kConfigs);
  if (nodes.size() >= 2)
    for (std::size_t i = 0; i < nodes.size(); ++i)
      time += t.tau(nodes[i], nodes[(i + 1) % nodes.size()]);
  return time;
}

/// Calls f(nodes, t) for every closed tour of the robot over the tasks: every permutation (so every
/// start task and both directions) and every valid configuration of every visit.
void for_each_tour(const Problem& problem, int robot, std::vector<int> tasks,
                   const std::function<void(const std::vector<int>&, double)>& f) {
  const RobotTables& t = problem.robot(robot);
  std::sort(tasks.begin(), tasks.end());
  std::vector<int> nodes(tasks.size());
  std::function<void(std::size_t)> assign = [&](std::size_t i) {
    if (i == tasks.size()) {
      f(nodes, tour_time(problem, robot, nodes));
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
}

std::vector<int> tasks_of(std::uint32_t set) {
  std::vector<int> tasks;
  for (int p = 0; p < 32; ++p)
    if (set >> p & 1) tasks.push_back(p);
  return tasks;
}

bool reaches_all(const Problem& problem, int robot, std::uint32_t set) {
  for (int p : tasks_of(set))
    if (!problem.robot(robot).reachable(p)) return false;
  return true;
}

/// Which closed tours (robot, nodes) a brute force takes; empty: all.
using TourFilter = std::function<bool(int, const std::vector<int>&)>;

/// Brute-force f_β(S): least cycle time over every tour (that `keep` takes).
double brute_tour(const Problem& problem, int robot, std::uint32_t set,
                  const TourFilter& keep = {}) {
  if (!reaches_all(problem, robot, set)) return kInf;
  double best = kInf;
  for_each_tour(problem, robot, tasks_of(set), [&](const std::vector<int>& nodes, double t) {
    if (!keep || keep(robot, nodes)) best = std::min(best, t);
  });
  return best;
}

/// Brute-force T*: every split with both sides non-empty and reachable.
double brute_relaxed(const Problem& problem, const TourFilter& keep = {}) {
  const std::uint32_t full = (1u << problem.n_tasks()) - 1;
  std::vector<std::array<double, 2>> f(full + 1);
  for (std::uint32_t s = 1; s <= full; ++s)
    for (int b = 0; b < 2; ++b) f[s][b] = brute_tour(problem, b, s, keep);
  double best = kInf;
  for (std::uint32_t s0 = 1; s0 < full; ++s0)
    best = std::min(best, std::max(f[s0][0], f[full ^ s0][1]));
  return best;
}

/// A deterministic stand-in for the collision model that depends on the whole timeline (tasks,
/// configurations, start task and direction of both tours): `percent` % of schedules collide,
/// with 1…3 collisions.
std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

int hash_collisions(const std::vector<int>& tour0, const std::vector<int>& tour1,
                    std::uint64_t salt, int percent) {
  std::uint64_t h = mix(salt + 1);
  for (int v : tour0) h = mix(h ^ static_cast<std::uint64_t>(v + 1));
  h = mix(h ^ 0xABCDEFULL);
  for (int v : tour1) h = mix(h ^ static_cast<std::uint64_t>(v + 1));
  if (static_cast<int>(h % 100) >= percent) return 0;
  return 1 + static_cast<int>((h >> 20) % 3);
}

std::vector<int> nodes_of(const Problem& problem, int robot, const RobotTour& tour) {
  std::vector<int> nodes;
  for (const Visit& v : tour.visits) nodes.push_back(problem.robot(robot).node(v.task, v.config));
  return nodes;
}

exact::CollisionCount hash_model(const Problem& problem, std::uint64_t salt, int percent) {
  return [&problem, salt, percent](const Schedule& s) {
    return hash_collisions(nodes_of(problem, 0, s.tours[0]), nodes_of(problem, 1, s.tours[1]), salt,
                           percent);
  };
}

/// Brute-force optimum of E = e^(ct·n_coll)·T over every schedule, and the least T of a schedule
/// without collision.
struct BruteOptimum {
  double objective = kInf;
  double collision_free_time = kInf;
};

BruteOptimum brute_optimum_hash(const Problem& problem, std::uint64_t salt, int percent) {
  const std::uint32_t full = (1u << problem.n_tasks()) - 1;
  const double ct = problem.cell().collision.penalty;
  BruteOptimum best;
  for (std::uint32_t s0 = 1; s0 < full; ++s0) {
    if (!reaches_all(problem, 0, s0) || !reaches_all(problem, 1, full ^ s0)) continue;
    std::vector<std::pair<std::vector<int>, double>> tours1;
    for_each_tour(problem, 1, tasks_of(full ^ s0),
                  [&](const std::vector<int>& n, double t) { tours1.emplace_back(n, t); });
    for_each_tour(problem, 0, tasks_of(s0), [&](const std::vector<int>& n0, double t0) {
      for (const auto& [n1, t1] : tours1) {
        const double T = std::max(t0, t1);
        if (T >= best.objective) continue;  // E ≥ T: cannot improve either result
        const int c = hash_collisions(n0, n1, salt, percent);
        best.objective = std::min(best.objective, std::exp(ct * c) * T);
        if (c == 0) best.collision_free_time = std::min(best.collision_free_time, T);
      }
    });
  }
  return best;
}

Cell facing(int n, std::uint64_t seed, double penalty = 5.0) {
  Cell cell = generate_cell(n, seed, "facing");
  cell.collision.penalty = penalty;
  return cell;
}

exact::Options quiet_options() {
  exact::Options o;
  o.budget_s = 20;
  o.threads = 2;
  return o;
}

// ---- Held–Karp --------------------------------------------------------------------------------

TEST(HeldKarp, SingleRobotToursMatchBruteForce) {
  for (std::uint64_t seed : {1, 2}) {
    const Problem problem(facing(6, seed));
    for (int b = 0; b < 2; ++b) {
      const exact::HeldKarp hk(problem, b, 2);
      for (std::uint32_t set = 1; set < 64; ++set) {
        const double brute = brute_tour(problem, b, set);
        EXPECT_NEAR(hk.tour_time(set), brute, 1e-5 * brute)
            << "seed " << seed << " robot " << b << " set " << set;
        const RobotTour tour = hk.optimal_tour(problem, set);
        ASSERT_EQ(static_cast<int>(tour.visits.size()), std::popcount(set));
        EXPECT_NEAR(tour.cycle_time, brute, kTimeTol) << "seed " << seed << " set " << set;
      }
    }
  }
}

TEST(HeldKarp, PathTableIsALowerBoundOnEveryOpenPath) {
  // D[S][j][l][c] against every path from (min S, c) through S to (j, l).
  const Problem problem(facing(5, 3));
  const exact::HeldKarp hk(problem, 0, 1);
  const RobotTables& t = problem.robot(0);
  const std::uint32_t set = 0b11011;
  std::map<std::tuple<int, int, int>, double> best;  // (j, l, c) → least move time
  const int s = 0;
  for (int j : {1, 3, 4}) {
    std::vector<int> inner;
    for (int p : tasks_of(set))
      if (p != s && p != j) inner.push_back(p);
    std::sort(inner.begin(), inner.end());
    do {
      std::vector<int> order = {s};
      order.insert(order.end(), inner.begin(), inner.end());
      order.push_back(j);
      std::vector<int> nodes(order.size());
      std::function<void(std::size_t, double)> go = [&](std::size_t i, double acc) {
        if (i == order.size()) {
          auto key = std::make_tuple(j, nodes.back() % kConfigs, nodes.front() % kConfigs);
          auto it = best.find(key);
          if (it == best.end() || acc < it->second) best[key] = acc;
          return;
        }
        for (int k = 0; k < kConfigs; ++k) {
          if (!t.valid[t.node(order[i], k)]) continue;
          nodes[i] = t.node(order[i], k);
          go(i + 1, i == 0 ? 0.0 : acc + t.tau(nodes[i - 1], nodes[i]));
        }
      };
      go(0, 0.0);
    } while (std::next_permutation(inner.begin(), inner.end()));
  }
  int checked = 0;
  for (int j : {1, 3, 4})
    for (int l = 0; l < kConfigs; ++l)
      for (int c = 0; c < kConfigs; ++c) {
        const auto it = best.find({j, l, c});
        const float d = hk.path_time(set, j, l, c);
        if (it == best.end()) {
          EXPECT_EQ(d, std::numeric_limits<float>::infinity());
        } else {
          EXPECT_NEAR(d, it->second, 1e-5 * it->second);
          ++checked;
        }
      }
  EXPECT_GT(checked, 0);
}

// ---- Relaxed optimum T* -----------------------------------------------------------------------

TEST(Relaxed, MatchesBruteForceOverAllSplits) {
  for (int n : {3, 4, 5, 6}) {
    for (std::uint64_t seed : {11, 12}) {
      const Problem problem(facing(n, seed));
      const double brute = brute_relaxed(problem);
      exact::Options o = quiet_options();
      const exact::Result r = exact::relaxed_optimum(problem, o);
      EXPECT_NEAR(r.relaxed_optimum, brute, kTimeTol) << "N " << n << " seed " << seed;
      EXPECT_NEAR(r.relaxed_schedule.cycle_time(), brute, kTimeTol);
      EXPECT_NEAR(BatchEvaluator(problem, false).evaluate(r.relaxed_schedule).cycle_time, brute,
                  kTimeTol);
    }
  }
}

TEST(Relaxed, WithDwellAndATaskOnlyOneRobotReaches) {
  // Task 0 pulled next to the left robot, out of the right one's reach: only robot 0 may take it.
  Cell cell = facing(5, 21);
  for (std::size_t i = 0; i < cell.tasks.size(); ++i)
    cell.tasks[i].dwell = 0.1 * static_cast<double>(i);
  bool placed = false;
  for (double x = 0.15; x <= 0.45 && !placed; x += 0.02) {
    for (double y = -0.4; y <= 0.4 && !placed; y += 0.05) {
      cell.tasks[0].xyz = {x, y, 0.3};
      const Problem probe(cell);
      placed = probe.robot(0).reachable(0) && !probe.robot(1).reachable(0);
    }
  }
  ASSERT_TRUE(placed) << "no point reachable by the left robot only";
  const Problem problem(cell);
  const exact::HeldKarp hk1(problem, 1, 1);
  EXPECT_EQ(hk1.reachable_mask() & 1u, 0u);
  EXPECT_EQ(hk1.tour_time(0b00011), kInf);
  const double brute = brute_relaxed(problem);
  const exact::Result r = exact::relaxed_optimum(problem, quiet_options());
  EXPECT_NEAR(r.relaxed_optimum, brute, kTimeTol);
  for (const Visit& v : r.relaxed_schedule.tours[1].visits) EXPECT_NE(v.task, 0);

  // The exact optimum with a synthetic collision model, against brute force.
  exact::Options o = quiet_options();
  o.collisions = hash_model(problem, 5, 80);
  const exact::Result e = exact::solve(problem, o);
  const BruteOptimum b = brute_optimum_hash(problem, 5, 80);
  EXPECT_NEAR(e.evaluation.cycle_time, b.collision_free_time, kTimeTol);
  EXPECT_EQ(e.evaluation.collisions, 0);
  EXPECT_TRUE(e.certified);
}

// ---- Exact optimum with collisions ------------------------------------------------------------

TEST(Exact, MatchesBruteForceWithSyntheticCollisions) {
  struct Case {
    int n;
    std::uint64_t seed;
    int percent;
  };
  int above_relaxed = 0;
  for (const Case& c : {Case{3, 31, 90}, Case{4, 32, 95}, Case{4, 33, 99}, Case{5, 34, 97},
                        Case{5, 35, 60}, Case{6, 36, 97}, Case{6, 37, 99}}) {
    const Problem problem(facing(c.n, c.seed));
    const BruteOptimum b = brute_optimum_hash(problem, c.seed, c.percent);
    ASSERT_LT(b.collision_free_time, kInf);
    exact::Options o = quiet_options();
    o.collisions = hash_model(problem, c.seed, c.percent);
    const exact::Result r = exact::solve(problem, o);
    const std::string what = "N " + std::to_string(c.n) + " seed " + std::to_string(c.seed);
    EXPECT_EQ(r.stop, exact::StopReason::optimal) << what;
    EXPECT_TRUE(r.certified) << what;
    EXPECT_EQ(r.evaluation.collisions, 0) << what;
    EXPECT_NEAR(r.evaluation.cycle_time, b.collision_free_time, kTimeTol) << what;
    EXPECT_NEAR(r.evaluation.objective, b.objective, kTimeTol) << what;
    EXPECT_NEAR(r.lower_bound, r.evaluation.cycle_time, kTimeTol) << what;
    EXPECT_NEAR(r.relaxed_optimum, brute_relaxed(problem), kTimeTol) << what;
    EXPECT_LE(r.relaxed_optimum, r.evaluation.cycle_time + kTimeTol) << what;
    EXPECT_EQ(o.collisions(r.schedule), 0) << what;
    if (r.evaluation.cycle_time > r.relaxed_optimum + kTimeTol) ++above_relaxed;
  }
  EXPECT_GE(above_relaxed, 3) << "the cases should make the optimum differ from T*";
}

TEST(Exact, SmallPenaltyMakesACollidingScheduleOptimal) {
  // With ct = 0.02 a schedule with one collision and a shorter cycle can beat every
  // collision-free one; the search must keep going until T passes the best E.
  int colliding_optimum = 0;
  for (std::uint64_t seed : {41, 42, 43}) {
    const Problem problem(facing(4, seed, 0.02));
    const BruteOptimum b = brute_optimum_hash(problem, seed, 97);
    exact::Options o = quiet_options();
    o.collisions = hash_model(problem, seed, 97);
    o.use_two_phase_incumbent = false;
    const exact::Result r = exact::solve(problem, o);
    EXPECT_TRUE(r.certified) << "seed " << seed;
    EXPECT_NEAR(r.evaluation.objective, b.objective, kTimeTol) << "seed " << seed;
    if (r.evaluation.collisions > 0) ++colliding_optimum;
  }
  EXPECT_GE(colliding_optimum, 1);
}

/// A two-robot schedule by its tours' nodes p·8 + k, with its cycle time T.
struct Candidate {
  double T;
  std::vector<int> n0, n1;
  Schedule schedule() const {
    Schedule s;
    s.tours.resize(2);
    for (int v : n0) s.tours[0].visits.push_back({v / kConfigs, v % kConfigs, 0.0});
    for (int v : n1) s.tours[1].visits.push_back({v / kConfigs, v % kConfigs, 0.0});
    return s;
  }
};

/// Every two-robot schedule (all splits, orders and configurations) with T ≤ cap, by T.
std::vector<Candidate> schedules_up_to(const Problem& problem, double cap) {
  const std::uint32_t full = (1u << problem.n_tasks()) - 1;
  std::vector<Candidate> all;
  for (std::uint32_t s0 = 1; s0 < full; ++s0) {
    std::vector<std::pair<std::vector<int>, double>> tours1;
    for_each_tour(problem, 1, tasks_of(full ^ s0), [&](const std::vector<int>& v, double t) {
      if (t <= cap) tours1.emplace_back(v, t);
    });
    for_each_tour(problem, 0, tasks_of(s0), [&](const std::vector<int>& v0, double t0) {
      if (t0 > cap) return;
      for (const auto& tour1 : tours1) all.push_back({std::max(t0, tour1.second), v0, tour1.first});
    });
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const Candidate& a, const Candidate& b) { return a.T < b.T; });
  return all;
}

TEST(Exact, MatchesBruteForceWithTheRealCollisionModel) {
  // Brute force: every schedule with T ≤ cap, sorted by T, checked with the evaluator in that
  // order.
  int collided_at_relaxed = 0;
  for (const auto& [n, seed] : std::vector<std::pair<int, std::uint64_t>>{
           {4, 51}, {4, 52}, {4, 53}, {5, 54}, {5, 55}, {6, 56}, {6, 57}}) {
    const Problem problem(facing(n, seed));
    const BatchEvaluator evaluator(problem);
    const double t_star = brute_relaxed(problem);
    const double cap = 1.25 * t_star;
    double brute = kInf;
    for (const Candidate& c : schedules_up_to(problem, cap)) {
      const Schedule s = c.schedule();
      if (evaluator.evaluate(s).collisions == 0) {
        brute = c.T;
        break;
      }
    }
    const exact::Result r = exact::solve(problem, quiet_options());
    const std::string what = "N " + std::to_string(n) + " seed " + std::to_string(seed);
    if (r.relaxed_schedule.tours.size() == 2 &&
        evaluator.evaluate(r.relaxed_schedule).collisions > 0)
      ++collided_at_relaxed;
    if (brute < kInf) {
      EXPECT_TRUE(r.certified) << what;
      EXPECT_EQ(r.evaluation.collisions, 0) << what;
      EXPECT_NEAR(r.evaluation.cycle_time, brute, kTimeTol) << what;
      EXPECT_EQ(evaluator.evaluate(r.schedule).collisions, 0) << what;
    } else {
      // No collision-free schedule up to the cap: the search must prove at least that much.
      EXPECT_TRUE(r.evaluation.collisions > 0 || r.evaluation.cycle_time > cap) << what;
      EXPECT_GE(r.lower_bound, std::min(cap, r.evaluation.cycle_time) - kTimeTol) << what;
    }
  }
  std::printf("[ info ] cells whose T* schedule collides: %d of 7\n", collided_at_relaxed);
}

TEST(Exact, WaitModeMatchesBruteForceOverEveryScheduleAndBothPriorities) {
  // `wait` mode (MODEL.md §7): brute force over every schedule by relaxed T, each evaluated with
  // the waits of both priority orders, until T reaches the least E found (waits only add time).
  // exact must certify that least E. Facing cells with dwells, where arms meet and wait.
  int waited = 0, cells = 0;
  for (const auto& [n, seed] : std::vector<std::pair<int, std::uint64_t>>{
           {4, 0}, {4, 61}, {4, 62}, {5, 63}, {5, 64}, {5, 65}}) {
    // Seed 0: configs/shared_station.json, where the optimum waits (and beats the penalty one).
    Cell cell = seed == 0 ? io::load_cell(test::config_path("shared_station.json")) : facing(n, seed);
    std::mt19937_64 rng(seed);
    if (seed != 0)
      for (Task& t : cell.tasks) t.dwell = rng() % 2 ? 0.3 : 0.0;
    cell.coordination = Coordination::wait;
    const Problem problem(cell);
    const BatchEvaluator evaluator(problem);
    const double cap = 1.5 * brute_relaxed(problem);
    double brute = kInf;
    for (const Candidate& c : schedules_up_to(problem, cap)) {
      if (c.T >= brute * (1 - 1e-12)) break;
      for (const std::vector<int>& order : {std::vector<int>{0, 1}, std::vector<int>{1, 0}}) {
        Schedule s = c.schedule();
        s.priority = order;
        brute = std::min(brute, evaluator.evaluate(s).objective);
      }
    }
    const exact::Result r = exact::solve(problem, quiet_options());
    const std::string what = "N " + std::to_string(n) + " seed " + std::to_string(seed);
    EXPECT_GE(r.evaluation.objective, r.relaxed_optimum - kTimeTol) << what;  // T* bounds it
    Schedule written = r.schedule;
    EXPECT_TRUE(written.waits_given) << what;
    EXPECT_EQ(evaluator.evaluate(written).objective, r.evaluation.objective) << what;
    written.waits_given = false;  // the waits the rule chooses in the written priority order
    EXPECT_EQ(evaluator.evaluate(written).objective, r.evaluation.objective) << what;
    for (const RobotTour& t : r.schedule.tours)
      for (const Visit& v : t.visits) waited += v.wait > 0;
    if (brute <= cap) {
      ++cells;
      EXPECT_TRUE(r.certified) << what;
      EXPECT_NEAR(r.evaluation.objective, brute, kTimeTol) << what;
    }
  }
  EXPECT_GE(cells, 4) << "too few cells with an optimum below the cap";
  EXPECT_GT(waited, 0) << "no certified optimum waits: the test checks nothing new";
  std::printf("[ info ] waits in the certified wait-mode optima: %d\n", waited);
}

/// The cell with a small ball on a link at the mid-time of a move of `s` between two tasks, the
/// first (robot, link 2, 1, 3, move) where every visit of `s` stays valid; false where none.
bool ball_on_a_move(const Problem& plain, const Schedule& s, Cell& out) {
  const std::vector<Timeline> timelines = build_timelines(plain, s);
  for (int robot = 0; robot < 2; ++robot)
    for (const int link : {2, 1, 3})
      for (const TimelineInterval& iv : timelines[robot]) {
        const int home = plain.robot(robot).home_node();
        if (iv.is_static() || iv.from == iv.to || iv.from >= home || iv.to >= home) continue;
        const auto p = world_link_points_at(plain, robot, iv, 0.5 * (iv.start + iv.end));
        Obstacle ball;
        ball.name = "ball";
        ball.kind = ShapeKind::sphere;
        ball.radius = 0.02;
        ball.pose = Pose::Identity();
        ball.pose.translation() = 0.5 * (p[link] + p[link + 1]);
        out = plain.cell();
        out.environment.obstacles = {ball};
        const Problem with(out);
        bool valid = true;
        for (int b = 0; b < 2; ++b)
          for (const Visit& v : s.tours[b].visits)
            valid = valid && with.robot(b).valid[with.robot(b).node(v.task, v.config)];
        if (valid) return true;
      }
  return false;
}

TEST(Exact, LeavesOutMovesThatTouchAnObstacleAndMatchesBruteForce) {
  // A ball on the path of the T* schedule of the empty cell: the tables must leave the moves
  // through it out (T* rises to the brute-force T* over tours without them), and the exact
  // optimum must be the brute-force one under the real evaluator, obstacles included.
  int cells = 0;
  for (const std::uint64_t seed : {61u, 62u, 63u, 64u}) {
    const Problem plain(facing(5, seed));
    const exact::Result r0 = exact::relaxed_optimum(plain, quiet_options());
    Cell with;
    if (!ball_on_a_move(plain, r0.relaxed_schedule, with)) continue;
    const Problem problem(with);
    const BatchEvaluator evaluator(problem);
    const std::string what = "seed " + std::to_string(seed);
    ASSERT_GT(evaluator.evaluate(r0.relaxed_schedule).obstacle_collisions, 0) << what;
    ++cells;
    const CollisionChecker checker(problem);
    const ObstacleChecker obstacles(problem, checker);
    const TourFilter clear = [&](int robot, const std::vector<int>& nodes) {
      if (nodes.size() < 2) return true;
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        const int u = nodes[i], v = nodes[(i + 1) % nodes.size()];
        if (obstacles.interval_count(robot, u, v) > 0 && obstacles.interval_count(robot, v, u) > 0)
          return false;
      }
      return true;
    };
    const double t_clear = brute_relaxed(problem, clear);
    const exact::Result relaxed = exact::relaxed_optimum(problem, quiet_options());
    EXPECT_NEAR(relaxed.relaxed_optimum, t_clear, kTimeTol) << what;
    EXPECT_GT(relaxed.relaxed_optimum, r0.relaxed_optimum + 1e-6) << what;

    // Every schedule up to the cap, in increasing T, with the evaluator: the least E.
    const double cap = 1.5 * t_clear;
    double brute = kInf;
    for (const Candidate& c : schedules_up_to(problem, cap)) {
      if (c.T > brute) break;  // E ≥ T from here on
      brute = std::min(brute, evaluator.evaluate(c.schedule()).objective);
    }
    ASSERT_LT(brute, kInf) << what;
    const exact::Result r = exact::solve(problem, quiet_options());
    EXPECT_TRUE(r.certified) << what;
    EXPECT_NEAR(r.evaluation.objective, brute, 1e-9 * brute) << what;
    EXPECT_EQ(r.evaluation.obstacle_collisions, 0) << what;
    EXPECT_EQ(evaluator.evaluate(r.schedule).penalties(), 0) << what;
    EXPECT_NEAR(evaluator.evaluate(r.schedule).objective, r.evaluation.objective, kTimeTol) << what;
  }
  EXPECT_GE(cells, 3);
}

TEST(Exact, BudgetStopsWithAnHonestBound) {
  // Every schedule collides: the search cannot finish (N = 8 has far too many schedules to check
  // in 0.3 s; at N = 6 a fast machine exhausts them all and rightly certifies) and must say so.
  const Problem problem(facing(8, 61));
  exact::Options o = quiet_options();
  o.budget_s = 0.3;
  o.collisions = [](const Schedule&) { return 1; };
  const exact::Result r = exact::solve(problem, o);
  EXPECT_EQ(r.stop, exact::StopReason::budget);
  EXPECT_FALSE(r.certified);
  EXPECT_EQ(r.evaluation.collisions, 1);
  EXPECT_GE(r.lower_bound, r.relaxed_optimum - kTimeTol);
  EXPECT_LE(r.objective_lower_bound, r.evaluation.objective);
  EXPECT_NEAR(r.evaluation.objective, std::exp(5.0) * r.evaluation.cycle_time,
              1e-9 * r.evaluation.objective);
  // The least-E schedule among those checked is the T* one (every one has exactly one collision).
  EXPECT_NEAR(r.evaluation.cycle_time, r.relaxed_optimum, kTimeTol);
  EXPECT_GT(r.schedules_checked, 1u);
}

TEST(Exact, ACollisionFreeIncumbentEndsTheSearchAtItsCycleTime) {
  const Problem problem(facing(5, 71));
  exact::Options o = quiet_options();
  o.use_two_phase_incumbent = false;
  o.collisions = [](const Schedule&) { return 1; };
  const exact::Result first = exact::relaxed_optimum(problem, o);
  // An incumbent 2 % above T*, declared collision-free by a model that frees exactly it.
  Schedule incumbent = first.relaxed_schedule;
  std::swap(incumbent.tours[0].visits.front(), incumbent.tours[0].visits.back());
  compute_times(problem, incumbent);
  const std::vector<int> free0 = nodes_of(problem, 0, incumbent.tours[0]);
  const std::vector<int> free1 = nodes_of(problem, 1, incumbent.tours[1]);
  o.collisions = [&](const Schedule& s) {
    return nodes_of(problem, 0, s.tours[0]) == free0 && nodes_of(problem, 1, s.tours[1]) == free1
               ? 0
               : 1;
  };
  o.incumbents = {incumbent};
  const exact::Result r = exact::solve(problem, o);
  EXPECT_TRUE(r.certified);
  EXPECT_EQ(r.evaluation.collisions, 0);
  EXPECT_NEAR(r.evaluation.cycle_time, incumbent.cycle_time(), kTimeTol);
}

TEST(Exact, DeterministicAcrossThreadCounts) {
  const Problem problem(facing(7, 81));
  exact::Options o = quiet_options();
  o.collisions = hash_model(problem, 81, 95);
  o.threads = 1;
  const exact::Result a = exact::solve(problem, o);
  o.threads = 2;
  const exact::Result b = exact::solve(problem, o);
  ASSERT_EQ(a.schedule.tours.size(), 2u);
  for (int r = 0; r < 2; ++r) {
    ASSERT_EQ(a.schedule.tours[r].visits.size(), b.schedule.tours[r].visits.size());
    for (std::size_t i = 0; i < a.schedule.tours[r].visits.size(); ++i) {
      EXPECT_EQ(a.schedule.tours[r].visits[i].task, b.schedule.tours[r].visits[i].task);
      EXPECT_EQ(a.schedule.tours[r].visits[i].config, b.schedule.tours[r].visits[i].config);
    }
  }
  EXPECT_EQ(a.schedules_checked, b.schedules_checked);
  EXPECT_EQ(a.relaxed_optimum, b.relaxed_optimum);
}

TEST(Exact, CountingCollisionsOnlyAsFarAsNeededChangesNothing) {
  // The cell's own count stops early where more collisions could not make a schedule the best
  // (MODEL.md §7); the same count given from outside is always complete. Both searches must give
  // the same schedule, bound and counters.
  int collided = 0;
  for (const std::uint64_t seed : {2u, 3u, 4u}) {
    const Problem problem(generate_cell(9, seed, "mixed"));
    exact::Options o = quiet_options();
    const exact::Result fast = exact::solve(problem, o);
    const BatchEvaluator evaluator(problem);
    o.collisions = [&](const Schedule& s) { return evaluator.evaluate(s).collisions; };
    const exact::Result full = exact::solve(problem, o);
    ASSERT_TRUE(full.certified) << seed;
    EXPECT_EQ(fast.certified, full.certified) << seed;
    EXPECT_EQ(fast.evaluation.objective, full.evaluation.objective) << seed;
    EXPECT_EQ(fast.lower_bound, full.lower_bound) << seed;
    EXPECT_EQ(fast.schedules_checked, full.schedules_checked) << seed;
    EXPECT_EQ(fast.tours_enumerated, full.tours_enumerated) << seed;
    for (int r = 0; r < 2; ++r) {
      ASSERT_EQ(fast.schedule.tours[r].visits.size(), full.schedule.tours[r].visits.size());
      for (std::size_t i = 0; i < fast.schedule.tours[r].visits.size(); ++i) {
        EXPECT_EQ(fast.schedule.tours[r].visits[i].task, full.schedule.tours[r].visits[i].task);
        EXPECT_EQ(fast.schedule.tours[r].visits[i].config, full.schedule.tours[r].visits[i].config);
      }
    }
    if (full.schedules_checked > 1) ++collided;
  }
  EXPECT_GE(collided, 2) << "the cells' T* schedules should mostly collide";
}

TEST(Exact, WorkBudgetStopsAtTheSameScheduleForEveryThreadCount) {
  // Every schedule collides, so only the work budget (schedules checked, looked at between
  // batches of 256) ends the search; where it ends must not depend on the threads.
  const Problem problem(facing(8, 61));
  exact::Options o = quiet_options();
  o.budget_s = 0;
  o.max_schedules = 3000;
  o.collisions = [](const Schedule&) { return 1; };
  o.threads = 1;
  const exact::Result a = exact::solve(problem, o);
  o.threads = 2;
  const exact::Result b = exact::solve(problem, o);
  for (const exact::Result* r : {&a, &b}) {
    EXPECT_EQ(r->stop, exact::StopReason::budget);
    EXPECT_FALSE(r->certified);
    EXPECT_GE(r->schedules_checked, o.max_schedules);
    EXPECT_LT(r->schedules_checked, o.max_schedules + 256);
  }
  EXPECT_EQ(a.schedules_checked, b.schedules_checked);
  EXPECT_EQ(a.lower_bound, b.lower_bound);
  EXPECT_EQ(a.evaluation.objective, b.evaluation.objective);
  // Without the work budget the same search goes on past it.
  o.max_schedules = 0;
  o.budget_s = 0.5;
  const exact::Result c = exact::solve(problem, o);
  EXPECT_GT(c.schedules_checked, a.schedules_checked);
}

// ---- Limits
// ---------------------------------------------------------------------------------------

TEST(Limits, MemoryEstimateCoversTheTablesAndRefusesBeforeAllocating) {
  const Problem problem(facing(8, 91));
  const std::size_t estimate = exact::dp_memory_bytes(problem);
  const exact::HeldKarp hk0(problem, 0, 1), hk1(problem, 1, 1);
  EXPECT_GE(estimate, hk0.memory_bytes() + hk1.memory_bytes());
  EXPECT_LE(estimate, 2 * (hk0.memory_bytes() + hk1.memory_bytes()));
  try {
    exact::check_solvable(problem, estimate - 1);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--max-memory"), std::string::npos) << e.what();
  }
  exact::Options o;
  o.max_memory = 1024;
  EXPECT_THROW(exact::solve(problem, o), InputError);
  EXPECT_NO_THROW(exact::check_solvable(problem, estimate));
}

TEST(Limits, EstimateGrowsWithNAndLargeCellsAreRefused) {
  // Only valid configurations are stored: N = 16 needs well under 64 MiB; N = 24 needs several GiB
  // and is refused at 1 GiB; N = 25 is refused outright.
  const std::size_t n16 = exact::dp_memory_bytes(Problem(facing(16, 92)));
  EXPECT_LT(n16, std::size_t{64} << 20);
  const Problem big(facing(24, 93));
  EXPECT_GT(exact::dp_memory_bytes(big), std::size_t{1} << 30);
  EXPECT_THROW(exact::check_solvable(big, std::size_t{1} << 30), InputError);
  try {
    exact::check_solvable(Problem(facing(25, 94)), std::size_t{1} << 50);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 24"), std::string::npos) << e.what();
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
  const std::string stem = ::testing::TempDir() + "exact_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                           std::to_string(++calls);
  const std::string out = stem + ".out", err = stem + ".err";
  const std::string cmd = std::string(CELLSCHED_CLI) + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  return {WEXITSTATUS(status), slurp(out), slurp(err)};
}

TEST(Cli, ExactWritesACertifiedResult) {
  const std::string config = std::string(CELLSCHED_SOURCE_DIR) + "/configs/facing_pumas.json";
  const std::string result = ::testing::TempDir() + "exact_result.json";
  const CliRun r = run_cli("exact " + config + " --out " + result + " --threads 2 --budget 30");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  std::ifstream f(result);
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["format"], "cellsched.result/1");
  EXPECT_EQ(j["search"]["solver"], "exact");
  const double t_star = j["search"]["relaxed_optimum_s"];
  const double cycle = j["cycle_time_s"];
  EXPECT_GT(t_star, 0.0);
  EXPECT_LE(t_star, cycle + kTimeTol);
  if (j["search"]["certified"].get<bool>()) {
    EXPECT_EQ(j["status"], "completed");
    EXPECT_EQ(j["collisions"], 0);
    EXPECT_NEAR(j["search"]["lower_bound_s"].get<double>(), cycle, kTimeTol);
  }
}

TEST(Cli, ExactRefusesTooLittleMemoryWithExitTwo) {
  const std::string config = std::string(CELLSCHED_SOURCE_DIR) + "/configs/facing_pumas.json";
  const CliRun r = run_cli("exact " + config + " --max-memory 1K");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  const CliRun bad = run_cli("exact " + config + " --max-memory 12Q");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--max-memory"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace cellsched
