// Cells of 3 to 8 robots (MODEL.md §2–§5): the robot-gene chromosome against decode() and the
// dense collision oracle over every robot pair, robots without a task, tasks[].robots, the random
// keys, the operators, thread-count independence of both presets, and the config's refusals.
//
// CELLSCHED_COLLISION_SCHEDULES scales the number of random schedules compared with the oracle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>
#include <set>
#include <string>

#include "cellsched/collision.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/operators.hpp"
#include "cellsched/io/cell_json.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/random_key.hpp"
#include "cellsched/timeline.hpp"

namespace cellsched {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kOracleDt = 1e-4;      ///< oracle sampling step (s)
constexpr double kOracleMargin = 2e-3;  ///< the fast check never reports beyond this gap (m)

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

/// "prefix" followed by the decimal digits of i (appended, not concatenated: GCC 12's -Wrestrict
/// misreads `"r" + std::to_string(i)` once inlined).
std::string numbered(const char* prefix, int i) {
  std::string s(prefix);
  s.append(std::to_string(i));
  return s;
}

/// M PUMAs on a circle of `radius` facing its centre, and N tasks in the shared middle that some
/// robot reaches; every third task, when `eligibility`, only for the two robots nearest to it.
Cell ring_cell(int m, int n, std::uint64_t seed, double radius, bool eligibility = false) {
  Cell cell;
  cell.name = numbered("ring", m);
  for (int b = 0; b < m; ++b) {
    const double a = 2 * kPi * b / m;
    cell.robots.push_back(
        Robot{numbered("r", b),
              *builtin_model("puma560"),
              make_pose(Vec3(radius * std::cos(a), radius * std::sin(a), 0), Vec3(0, 0, a + kPi)),
              {}});
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), z(0.05, 0.45), dwell(0.0, 0.3);
  while (static_cast<int>(cell.tasks.size()) < n) {
    Task t;
    t.id = static_cast<int>(cell.tasks.size()) + 1;
    t.xyz = Vec3(0.55 * radius * u(rng), 0.55 * radius * u(rng), z(rng));
    t.rpy = {kPi, 0, 0};
    t.dwell = rng() % 3 == 0 ? dwell(rng) : 0.0;
    if (eligibility && t.id % 3 == 0) {
      // The two robots whose bases are nearest to the task.
      int best = 0, second = 1;
      const auto d = [&](int b) { return (cell.robots[b].base.translation() - t.xyz).norm(); };
      if (d(second) < d(best)) std::swap(best, second);
      for (int b = 2; b < m; ++b) {
        if (d(b) < d(best)) {
          second = best;
          best = b;
        } else if (d(b) < d(second)) {
          second = b;
        }
      }
      t.allowed = static_cast<std::uint8_t>((1u << best) | (1u << second));
    }
    bool reachable = false;
    for (int b = 0; b < m && !reachable; ++b) {
      if (!t.allows(b)) continue;
      for (bool v : ik(cell.robots[b].model, task_in_base(cell.robots[b], t)).valid)
        reachable = reachable || v;
    }
    if (reachable) cell.tasks.push_back(t);
  }
  return cell;
}

Chromosome random_chromosome(int n, int m, std::uint64_t seed) {
  ga::Rng rng = ga::Rng::stream(seed, 0);
  Chromosome c;
  ga::randomise(c, n, rng, m);
  return c;
}

void expect_same_schedule(const Schedule& a, const Schedule& b) {
  ASSERT_EQ(a.tours.size(), b.tours.size());
  for (std::size_t r = 0; r < a.tours.size(); ++r) {
    ASSERT_EQ(a.tours[r].visits.size(), b.tours[r].visits.size()) << "robot " << r;
    for (std::size_t v = 0; v < a.tours[r].visits.size(); ++v) {
      EXPECT_EQ(a.tours[r].visits[v].task, b.tours[r].visits[v].task);
      EXPECT_EQ(a.tours[r].visits[v].config, b.tours[r].visits[v].config);
      EXPECT_EQ(a.tours[r].visits[v].arrive, b.tours[r].visits[v].arrive);
    }
    EXPECT_EQ(a.tours[r].unreachable_tasks, b.tours[r].unreachable_tasks);
    EXPECT_EQ(a.tours[r].cycle_time, b.tours[r].cycle_time);
  }
}

TEST(ManyRobots, DecodeVisitsEachRobotsPositionsInOrderAndEncodeInverts) {
  for (int m : {3, 4, 6, 8}) {
    const Problem problem(ring_cell(m, 9, 10 + m, 1.0, true));
    for (std::uint64_t k = 0; k < 40; ++k) {
      const Chromosome c = random_chromosome(9, m, 100 * m + k);
      ASSERT_TRUE(ga::is_valid(c, 9, m));
      const Schedule s = decode(problem, c);
      ASSERT_EQ(static_cast<int>(s.tours.size()), m);
      // Robot b visits the positions whose gene resolves to it, in sequence order: the first of
      // robots g, g + 1, … that reaches the task.
      for (int b = 0; b < m; ++b) {
        std::vector<int> expected, got;
        for (int i = 0; i < 9; ++i) {
          int r = c.split[i];
          while (!problem.robot(r).reachable(c.seq[i])) r = (r + 1) % m;
          if (r == b) expected.push_back(c.seq[i]);
        }
        const RobotTour& tour = s.tours[b];
        for (const Visit& v : tour.visits) got.push_back(v.task);
        EXPECT_EQ(got, expected);
        EXPECT_TRUE(tour.unreachable_tasks.empty());
      }
      const Chromosome e = encode(problem, s);
      expect_same_schedule(decode(problem, e), s);
      EXPECT_EQ(encode(problem, decode(problem, e)), e);
    }
  }
}

TEST(ManyRobots, ChromosomePathAgreesExactlyWithDecodedSchedule) {
  for (int m : {3, 4, 6}) {
    const Problem problem(ring_cell(m, 8, 20 + m, 0.6, true));
    const BatchEvaluator evaluator(problem);
    int collisions = 0;
    for (std::uint64_t k = 0; k < 60; ++k) {
      const Chromosome c = random_chromosome(8, m, 300 * m + k);
      const Evaluation fast = evaluator.evaluate(c);
      const Evaluation slow = evaluator.evaluate(decode(problem, c));
      EXPECT_EQ(fast.objective, slow.objective);
      EXPECT_EQ(fast.cycle_time, slow.cycle_time);
      EXPECT_EQ(fast.robot_cycle_time, slow.robot_cycle_time);
      EXPECT_EQ(fast.collisions, slow.collisions);
      EXPECT_EQ(fast.unreachable, slow.unreachable);
      for (int b = m; b < kMaxRobots; ++b) EXPECT_EQ(fast.robot_cycle_time[b], 0.0);
      EXPECT_EQ(fast.unreachable, 0);  // robot genes resolve to robots that reach the task
      collisions += fast.collisions;
    }
    EXPECT_GT(collisions, 0) << m;  // the comparison covers colliding schedules
  }
}

/// The fast check against the dense oracle on every robot pair of random schedules.
void compare_all_pairs_with_oracle(const Cell& cell, int schedules, std::uint64_t seed,
                                   int& oracle_pairs) {
  const Problem problem(cell);
  const CollisionChecker checker(problem);
  const int m = problem.n_robots();
  for (int k = 0; k < schedules; ++k) {
    const Schedule s = decode(problem, random_chromosome(problem.n_tasks(), m, seed + k));
    const std::vector<Timeline> tl = build_timelines(problem, s);
    int total = 0;
    for (int a = 0; a < m; ++a) {
      for (int b = a + 1; b < m; ++b) {
        const DenseCollisionResult oracle = collisions_dense(problem, s, a, b, kOracleDt, 0.0);
        ASSERT_EQ(tl[a], oracle.timeline_a);
        ASSERT_EQ(tl[b], oracle.timeline_b);
        std::vector<IntervalPair> fast;
        total += checker.count(a, tl[a], b, tl[b], &fast);
        const std::set<IntervalPair> f(fast.begin(), fast.end());
        std::set<IntervalPair> hi;
        for (const DenseOverlap& o : oracle.overlaps)
          if (o.min_gap < kOracleMargin) hi.insert(o.pair);
        for (const IntervalPair& p : oracle.pairs)
          EXPECT_TRUE(f.count(p)) << cell.name << " schedule " << k << " robots " << a << ", " << b
                                  << ": fast check misses (" << p.first << ", " << p.second << ")";
        for (const IntervalPair& p : f)
          EXPECT_TRUE(hi.count(p))
              << cell.name << " schedule " << k << " robots " << a << ", " << b << ": reports ("
              << p.first << ", " << p.second << ") beyond the +2 mm oracle";
        oracle_pairs += static_cast<int>(oracle.pairs.size());
      }
    }
    EXPECT_EQ(checker.count(s), total);
  }
}

TEST(ManyRobots, FastCheckNeverMissesOracleContactsOnAnyRobotPair) {
  // A tenth of the two-robot sweep's schedules, spread over M = 3, 4, 6.
  const int per_cell = std::max(2, env_int("CELLSCHED_COLLISION_SCHEDULES", 1000) / 30);
  int oracle_pairs = 0;
  int schedules = 0;
  for (int m : {3, 4, 6}) {
    Cell cell = ring_cell(m, 5, 40 + m, 0.6);
    cell.collision.clearance = m == 4 ? 0.02 : 0.0;
    compare_all_pairs_with_oracle(cell, per_cell, 1000 * m, oracle_pairs);
    schedules += per_cell;
  }
  EXPECT_GT(oracle_pairs, schedules / 4);  // both outcomes occur
  std::printf("schedules %d, colliding interval pairs (oracle) %d\n", schedules, oracle_pairs);
}

TEST(ManyRobots, RobotWithoutATaskRestsAtHomeAndStillCollides) {
  Cell cell = ring_cell(3, 4, 7, 0.6);
  // Robot 2 rests folded over the middle: its home pose reaches out to the centre.
  cell.robots[2].home = {0, 0.0, -kPi / 2 + 0.6, 0, 0, 0};
  const Problem problem(cell);
  Schedule s;
  s.tours.resize(3);
  for (int p = 0; p < 4; ++p) {
    const int b = p % 2;
    const RobotTables& t = problem.robot(b);
    for (int k = 0; k < kConfigs; ++k)
      if (t.valid[t.node(p, k)]) {
        s.tours[b].visits.push_back({p, k, 0.0});
        break;
      }
    if (s.tours[b].visits.empty() || s.tours[b].visits.back().task != p)
      s.tours[b].unreachable_tasks.push_back(p);
  }
  compute_times(problem, s);
  ASSERT_GT(s.cycle_time(), 0.0) << s.tours[0].visits.size() << " " << s.tours[1].visits.size();
  const std::vector<Timeline> tl = build_timelines(problem, s);
  ASSERT_EQ(tl[2].size(), 1u);
  EXPECT_EQ(tl[2][0].from, problem.robot(2).home_node());
  EXPECT_EQ(tl[2][0].start, 0.0);
  EXPECT_EQ(tl[2][0].end, s.cycle_time());
  const BatchEvaluator evaluator(problem);
  const Evaluation e = evaluator.evaluate(s);
  EXPECT_EQ(e.robot_cycle_time[2], 0.0);
  // The resting robot is checked like any other: the oracle bounds the count.
  EXPECT_GE(e.collisions, count_collisions_dense(problem, s, kOracleDt, 0.0));
  EXPECT_LE(e.collisions, count_collisions_dense(problem, s, kOracleDt, kOracleMargin));
  EXPECT_EQ(e.unreachable, static_cast<int>(s.tours[0].unreachable_tasks.size() +
                                            s.tours[1].unreachable_tasks.size()));
}

TEST(ManyRobots, TaskGivenToARobotThatMayNotDoItCountsAsUnreachable) {
  Cell cell = ring_cell(3, 5, 8, 0.6);
  const Problem all(cell);
  // Task 0, which robots 0 and 1 reach, may only be done by robot 1 or 2: robot 0's
  // configurations there vanish.
  ASSERT_TRUE(all.robot(0).reachable(0) && all.robot(1).reachable(0));
  cell.tasks[0].allowed = 0b110;
  const Problem some(cell);
  for (int k = 0; k < kConfigs; ++k) EXPECT_FALSE(some.robot(0).valid[some.robot(0).node(0, k)]);
  EXPECT_FALSE(some.robot(0).reachable(0));
  EXPECT_EQ(some.robot(1).valid, all.robot(1).valid);
  // A schedule that gives task 0 to robot 0 anyway: n_unreach counts it, T leaves it out.
  Schedule s;
  s.tours.resize(3);
  s.tours[0].unreachable_tasks.push_back(0);
  for (int p = 1; p < 5; ++p) {
    int b = 0;
    while (!some.robot(b).reachable(p)) ++b;
    for (int k = 0; k < kConfigs; ++k)
      if (some.robot(b).valid[some.robot(b).node(p, k)]) {
        s.tours[b].visits.push_back({p, k, 0.0});
        break;
      }
  }
  const BatchEvaluator e_some(some, false);
  const Evaluation e = e_some.evaluate(s);
  EXPECT_EQ(e.unreachable, 1);
  EXPECT_EQ(e.objective, penalised_objective(some.cell().collision.penalty, 1, e.cycle_time));
  // A robot gene of 0 at task 0 resolves to robot 1, the next that may do it.
  EXPECT_EQ(some.resolve_robot(0, 0), 1);
  EXPECT_EQ(all.resolve_robot(0, 0), 0);
  Chromosome c = encode(some, s);
  const Schedule d = decode(some, c);
  EXPECT_TRUE(d.tours[0].unreachable_tasks.empty());
  EXPECT_EQ(BatchEvaluator(some, false).evaluate(c).unreachable, 0);
}

TEST(ManyRobots, OperatorsKeepRobotGenesInRange) {
  for (int m : {3, 5, 8}) {
    ga::Rng rng = ga::Rng::stream(m, 1);
    std::vector<std::uint8_t> scratch;
    std::set<int> seen;
    for (int k = 0; k < 200; ++k) {
      Chromosome a, b, ca, cb;
      ga::randomise(a, 11, rng, m);
      ga::randomise(b, 11, rng, m);
      ga::breed_pair(a, b, ca, cb, 0.9, 0.2, 0.5, rng, scratch, split_shape(m, 11).values);
      ASSERT_TRUE(ga::is_valid(ca, 11, m));
      ASSERT_TRUE(ga::is_valid(cb, 11, m));
      for (std::uint8_t g : ca.split) seen.insert(g);
    }
    EXPECT_EQ(static_cast<int>(seen.size()), m);  // every robot gene occurs, none beyond
    Chromosome bad = random_chromosome(11, m, 5);
    bad.split[3] = static_cast<std::uint8_t>(m);
    EXPECT_FALSE(ga::is_valid(bad, 11, m));
    EXPECT_FALSE(ga::is_valid(bad, 11, 2));  // the paper's split has N − 2 bits
  }
}

TEST(ManyRobots, RandomKeysDecodeToEveryChromosome) {
  for (int m : {3, 4, 8}) {
    EXPECT_EQ(random_key_dimension(7, m), 21u);
    for (std::uint64_t k = 0; k < 30; ++k) {
      const Chromosome c = random_chromosome(7, m, 50 * m + k);
      EXPECT_EQ(decode_random_keys(encode_random_keys(c, m), 7, m), c);
    }
    std::vector<double> keys(21, 1.0);
    EXPECT_TRUE(ga::is_valid(decode_random_keys(keys, 7, m), 7, m));
    keys.assign(21, std::nan(""));
    EXPECT_TRUE(ga::is_valid(decode_random_keys(keys, 7, m), 7, m));
  }
  EXPECT_EQ(random_key_dimension(7, 2), 19u);  // the paper's 3N − 2
}

TEST(ManyRobots, BothPresetsGiveTheSameSearchForOneTwoAndEightThreads) {
  const Problem problem(ring_cell(4, 9, 61, 0.95, true));
  const BatchEvaluator evaluator(problem);
  for (ga::Preset preset : {ga::Preset::paper, ga::Preset::memetic}) {
    ga::SearchSettings o;
    ga::apply_preset(o, preset);
    o.seed = 9;
    o.ga.population = 16;
    o.islands = 2;
    o.migration_interval = 3;
    o.migrants = 2;
    o.stopping.generations = preset == ga::Preset::paper ? 30 : 6;
    std::vector<ga::SearchResult> runs;
    for (int threads : {1, 2, 8}) {
      o.threads = threads;
      ga::Archipelago a(evaluator, o, std::nullopt);
      runs.push_back(a.run({}));
    }
    for (const ga::SearchResult& r : runs) {
      EXPECT_EQ(r.best, runs[0].best);
      EXPECT_EQ(r.best_evaluation.objective, runs[0].best_evaluation.objective);
      EXPECT_EQ(r.best_generation, runs[0].best_generation);
      EXPECT_EQ(r.evaluations, runs[0].evaluations);
      ASSERT_TRUE(ga::is_valid(r.best, 9, 4));
      EXPECT_EQ(evaluator.evaluate(r.best).objective, r.best_evaluation.objective);
    }
  }
}

/// The config reader's message for `json`, or "" when it loads.
std::string config_error(const std::string& json) {
  try {
    io::parse_config_text(json, "cell.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string puma_json(const std::string& name, double x, double y) {
  nlohmann::json j = {{"name", name}, {"model", "puma560"}, {"base", {{"xyz", {x, y, 0.0}}}}};
  return j.dump();
}

std::string cell_json(int robots, const std::string& task_extra = "") {
  std::string r;
  for (int b = 0; b < robots; ++b) {
    if (b) r.append(", ");
    r.append(puma_json(numbered("r", b), 1.3 * b, 0.0));
  }
  std::string out(R"({"robots": [)");
  out.append(r).append(R"(], "tasks": [{"xyz": [0.6, 0.3, 0.3])").append(task_extra);
  out.append(R"(}, {"xyz": [0.7, -0.3, 0.3]}]})");
  return out;
}

TEST(ManyRobots, ConfigRefusesBadRobotCountsAndRobotLists) {
  EXPECT_EQ(config_error(cell_json(3)), "");
  EXPECT_EQ(config_error(cell_json(8)), "");
  EXPECT_EQ(config_error(cell_json(1)), "cell.json: /robots: expected 2 to 8 robots, got 1");
  EXPECT_EQ(config_error(cell_json(9)), "cell.json: /robots: expected 2 to 8 robots, got 9");
  EXPECT_EQ(config_error(cell_json(3, R"(, "robots": ["r0", "r2"])")), "");
  const std::string unknown = config_error(cell_json(3, R"(, "robots": ["r0", "welder"])"));
  EXPECT_NE(unknown.find("/tasks/0/robots/1: task id 1: unknown robot \"welder\""),
            std::string::npos)
      << unknown;
  const std::string empty = config_error(cell_json(3, R"(, "robots": [])"));
  EXPECT_NE(empty.find("/tasks/0/robots: task id 1: empty list of robots"), std::string::npos)
      << empty;
  const std::string twice = config_error(cell_json(3, R"(, "robots": ["r1", "r1"])"));
  EXPECT_NE(twice.find("/tasks/0/robots/1: task id 1: robot \"r1\" is named twice"),
            std::string::npos)
      << twice;
  // Only r2, which stands 2.6 m away, may do task 1: nobody allowed reaches it.
  const std::string far = config_error(cell_json(3, R"(, "robots": ["r2"])"));
  EXPECT_NE(far.find("/tasks/0: task id 1: no robot allowed to do it can reach this task"),
            std::string::npos)
      << far;
  EXPECT_NE(far.find("robot r2: out of reach"), std::string::npos) << far;
  // The third robot's base column overlaps the second's.
  nlohmann::json crowded = nlohmann::json::parse(cell_json(3));
  crowded["robots"][0]["name"] = "a";
  crowded["robots"][1]["name"] = "b";
  crowded["robots"][2] = nlohmann::json::parse(puma_json("c", 1.35, 0.05));
  const std::string close = config_error(crowded.dump());
  EXPECT_NE(close.find("/robots/2/base: robots b and c stand too close"), std::string::npos)
      << close;
}

TEST(ManyRobots, ConfigRoundTripKeepsTheRobotLists) {
  const io::Config c = io::parse_config_text(cell_json(3, R"(, "robots": ["r2", "r0"])"), "a.json");
  EXPECT_EQ(c.cell.tasks[0].allowed, 0b101);
  EXPECT_EQ(c.cell.tasks[1].allowed, 0xFF);
  const nlohmann::json j = io::cell_to_json(c.cell);
  EXPECT_EQ(j["tasks"][0]["robots"], (nlohmann::json{"r0", "r2"}));
  EXPECT_FALSE(j["tasks"][1].contains("robots"));
  EXPECT_EQ(io::parse_cell(j, "b.json").tasks[0].allowed, 0b101);
}

}  // namespace
}  // namespace cellsched
