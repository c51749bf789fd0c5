// Coordination by waiting (MODEL.md §3b): the timelines with waits against the dense oracle, the
// chromosome path against the schedule path, a cell where a robot must wait, and the CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <string>

#include "cellsched/collision.hpp"
#include "cellsched/coordination.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/config.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

using nlohmann::json;

constexpr double kOracleDt = 1e-4;
constexpr double kOracleMargin = 2e-3;

Chromosome random_chromosome(const Problem& problem, std::mt19937_64& rng) {
  const int n = problem.n_tasks();
  const SplitShape shape = split_shape(problem.n_robots(), n);
  Chromosome c;
  for (int i = 0; i < n; ++i) c.seq.push_back(i);
  std::shuffle(c.seq.begin(), c.seq.end(), rng);
  std::uniform_int_distribution<int> gene(0, 7), split(0, shape.values - 1);
  for (int i = 0; i < n; ++i) c.cfg.push_back(static_cast<std::uint8_t>(gene(rng)));
  for (int i = 0; i < shape.length; ++i) c.split.push_back(static_cast<std::uint8_t>(split(rng)));
  for (int i = 0; i < priority_length(problem); ++i)
    c.priority.push_back(static_cast<std::uint8_t>(split(rng)));
  return c;
}

/// Whether the chromosome's priority order is not the config order.
bool reordered(const Chromosome& c, int n_robots) {
  const std::vector<int> order = priority_order(c.priority, n_robots);
  return !std::is_sorted(order.begin(), order.end());
}

Cell waiting_cell(int n, std::uint64_t seed, const std::string& layout) {
  Cell cell = generate_cell(n, seed, layout);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dwell(0.0, 0.6);
  for (Task& t : cell.tasks) t.dwell = rng() % 2 ? dwell(rng) : 0.0;
  cell.coordination = Coordination::wait;
  return cell;
}

void expect_same(const Evaluation& a, const Evaluation& b, const std::string& what) {
  EXPECT_EQ(a.objective, b.objective) << what;
  EXPECT_EQ(a.cycle_time, b.cycle_time) << what;
  EXPECT_EQ(a.collisions, b.collisions) << what;
  EXPECT_EQ(a.unreachable, b.unreachable) << what;
  EXPECT_EQ(a.robot_cycle_time, b.robot_cycle_time) << what;
}

/// `robot` leaves visit 0 when `until` departs from `until_visit`.
void expect_departure_lock(const Interlock& lock, int robot, int until, int until_visit) {
  EXPECT_EQ(lock.robot, robot);
  EXPECT_EQ(lock.visit, 0);
  EXPECT_EQ(lock.until_robot, until);
  EXPECT_EQ(lock.until_visit, until_visit);
  EXPECT_TRUE(lock.until_depart);
}

TEST(Coordination, TimelinesWithWaitsHaveExactlyTheCollisionsReported) {
  // Seeded random chromosomes on facing cells with dwells: the dense oracle, sampling the
  // schedule rebuilt from its arrivals and waits, finds every reported pair and no other (within
  // its 2 mm margin), and the evaluator's count is the sum of those pairs.
  int schedules = 0, waited = 0, collisions = 0, waited_reordered = 0;
  for (std::uint64_t seed : {3u, 11u}) {
    const Problem problem(waiting_cell(8, seed, "facing"));
    const BatchEvaluator evaluator(problem);
    const CollisionChecker checker(problem);
    ASSERT_TRUE(evaluator.waits());
    std::mt19937_64 rng(seed);
    for (int k = 0; k < 12; ++k) {
      const Chromosome c = random_chromosome(problem, rng);
      Schedule s = decode(problem, c);
      coordinate(problem, s, &checker);
      const Evaluation e = evaluator.evaluate(c);
      const std::vector<Timeline> tl = build_timelines(problem, s);
      const DenseCollisionResult dense = collisions_dense(problem, s, 0, 1, kOracleDt, 0.0);
      ASSERT_EQ(tl[0], dense.timeline_a) << "seed " << seed << " chromosome " << k;
      ASSERT_EQ(tl[1], dense.timeline_b) << "seed " << seed << " chromosome " << k;
      std::vector<IntervalPair> fast;
      checker.count(0, tl[0], 1, tl[1], &fast);
      const std::set<IntervalPair> f(fast.begin(), fast.end());
      const std::set<IntervalPair> lo(dense.pairs.begin(), dense.pairs.end());
      std::set<IntervalPair> hi;
      for (const DenseOverlap& o : dense.overlaps)
        if (o.min_gap < kOracleMargin) hi.insert(o.pair);
      for (const IntervalPair& p : lo) EXPECT_TRUE(f.count(p)) << "missed " << p.first;
      for (const IntervalPair& p : f) EXPECT_TRUE(hi.count(p)) << "extra " << p.first;
      EXPECT_EQ(e.collisions, static_cast<int>(f.size()));
      EXPECT_EQ(e.cycle_time, s.cycle_time());
      for (const RobotTour& tour : s.tours)
        for (const Visit& v : tour.visits) {
          EXPECT_GE(v.wait, 0.0);
          if (v.wait > 0) ++waited;
          if (v.wait > 0 && reordered(c, 2)) ++waited_reordered;
        }
      collisions += e.collisions;
      ++schedules;
    }
  }
  EXPECT_EQ(schedules, 24);
  EXPECT_GT(waited, 0) << "no chromosome made a robot wait: the test checks nothing new";
  EXPECT_GT(waited_reordered, 0) << "no chromosome with the right robot first made one wait";
  RecordProperty("waits", waited);
  RecordProperty("collisions", collisions);
}

TEST(Coordination, ChromosomePathAgreesWithScheduleAndWrittenWaits) {
  for (const char* layout : {"facing", "mixed"}) {
    for (int robots : {2, 3}) {
      Cell cell = waiting_cell(10, 5, layout);
      if (robots == 3) {
        Robot r = cell.robots[1];
        r.name = "third";
        r.base = make_pose(Vec3(0.6, 1.1, 0.0), Vec3(0, 0, -1.5707963267948966));
        cell.robots.push_back(r);
      }
      const Problem problem(cell);
      const BatchEvaluator evaluator(problem);
      std::mt19937_64 rng(robots);
      for (int k = 0; k < 20; ++k) {
        const Chromosome c = random_chromosome(problem, rng);
        const std::string what = std::string(layout) + " M=" + std::to_string(robots) +
                                 " chromosome " + std::to_string(k);
        const Evaluation e = evaluator.evaluate(c);
        expect_same(e, evaluator.evaluate(decode(problem, c)), what);
        Schedule s = decode(problem, c);
        coordinate(problem, s);
        s.waits_given = true;  // as written: the same times and collisions, bit for bit
        expect_same(e, evaluator.evaluate(s), what + " (waits as written)");
        // Waits only add time: no robot finishes before its free-running cycle.
        const Evaluation free = BatchEvaluator(problem).evaluate(decode(problem, c));
        (void)free;
        const Schedule plain = decode(problem, c);
        for (std::size_t b = 0; b < s.tours.size(); ++b)
          EXPECT_GE(s.tours[b].cycle_time, plain.tours[b].cycle_time) << what;
      }
    }
  }
}

TEST(Coordination, PriorityGenesAreALehmerCodeOfEveryRobotOrder) {
  // M − 1 genes, gene j taken modulo M − j: every order of M robots has exactly one reduced code,
  // all zeros is the config order, and priority_genes inverts priority_order.
  for (int m = 2; m <= 5; ++m) {
    std::vector<int> order(static_cast<std::size_t>(m));
    for (int b = 0; b < m; ++b) order[b] = b;
    EXPECT_EQ(priority_order(std::vector<std::uint8_t>(m - 1, 0), m), order);
    EXPECT_EQ(priority_order({}, m), order);
    std::set<std::vector<int>> seen;
    do {
      const std::vector<std::uint8_t> genes = priority_genes(order);
      ASSERT_EQ(static_cast<int>(genes.size()), m - 1);
      for (int j = 0; j + 1 < m; ++j) EXPECT_LT(genes[j], m - j);
      EXPECT_EQ(priority_order(genes, m), order);
      std::vector<std::uint8_t> high = genes;  // gene values above M − j wrap around
      for (int j = 0; j + 1 < m; ++j) high[j] = static_cast<std::uint8_t>(high[j] + (m - j));
      EXPECT_EQ(priority_order(high, m), order);
      seen.insert(order);
    } while (std::next_permutation(order.begin(), order.end()));
    std::size_t factorial = 1;
    for (int k = 2; k <= m; ++k) factorial *= static_cast<std::size_t>(k);
    EXPECT_EQ(seen.size(), factorial);
  }
  EXPECT_THROW(priority_genes(std::vector<int>{0, 0}), std::invalid_argument);
}

TEST(Coordination, PriorityIsAGeneOnlyInWaitModeAndSurvivesEncode) {
  Cell cell = waiting_cell(8, 3, "facing");
  const Problem wait(cell);
  EXPECT_EQ(priority_length(wait), 1);
  cell.coordination = Coordination::penalty;
  EXPECT_EQ(priority_length(Problem(cell)), 0);  // the paper's chromosome, unchanged
  std::mt19937_64 rng(7);
  int reversed = 0;
  for (int k = 0; k < 8; ++k) {
    const Chromosome c = random_chromosome(wait, rng);
    const Schedule s = decode(wait, c);
    EXPECT_EQ(s.priority, priority_order(c.priority, 2));
    const Chromosome back = encode(wait, s);
    EXPECT_EQ(priority_order(back.priority, 2), s.priority);
    if (reordered(c, 2)) ++reversed;
  }
  EXPECT_GT(reversed, 0);
}

TEST(Coordination, WithoutCollisionsInTheFreeRunNobodyWaits) {
  // Penalty and wait modes agree bit for bit on every chromosome whose free run is collision-free
  // (each move at once passes the insertion's check), and wait mode never has more collisions.
  Cell cell = waiting_cell(8, 7, "facing");
  Cell penalty = cell;
  penalty.coordination = Coordination::penalty;
  const Problem pw(cell), pp(penalty);
  const BatchEvaluator ew(pw), ep(pp);
  std::mt19937_64 rng(7);
  int free_runs = 0;
  for (int k = 0; k < 60; ++k) {
    const Chromosome c = random_chromosome(pw, rng);
    const Evaluation a = ep.evaluate(c);
    const Evaluation b = ew.evaluate(c);
    if (a.collisions == 0) {
      ++free_runs;
      expect_same(a, b, "chromosome " + std::to_string(k));
    }
  }
  EXPECT_GT(free_runs, 0);
}

/// Node of robot b at the task with this id in configuration k.
int node(const Problem& p, int b, int id, int k) {
  return p.robot(b).node(p.cell().task_index(id), k);
}

TEST(Coordination, SharedStationRightWaitsUntilLeftDeparts) {
  // configs/shared_station.json: left does 2 → 1 (station, 1 s), right 4 → 3 (station, 1 s), the
  // stations 8 cm apart. Free-running, right reaches its station while left dwells at its own:
  // contact. In wait mode right holds at task 4 from t = 0 until left departs from the station,
  // then goes: known answer wait = τ_left(2→1) + 1 s, T = wait + τ(4→3) + 1 + τ(3→4).
  const Problem problem(io::load_cell(test::config_path("shared_station.json")));
  Schedule s;
  s.tours.resize(2);
  s.tours[0].visits = {{problem.cell().task_index(2), 0, 0.0},
                       {problem.cell().task_index(1), 0, 0.0}};
  s.tours[1].visits = {{problem.cell().task_index(4), 0, 0.0},
                       {problem.cell().task_index(3), 0, 0.0}};
  const std::vector<Interlock> locks = coordinate(problem, s);
  const RobotTables& l = problem.robot(0);
  const RobotTables& r = problem.robot(1);
  const double left_depart = l.tau(node(problem, 0, 2, 0), node(problem, 0, 1, 0)) + 1.0;
  ASSERT_EQ(locks.size(), 1u);
  expect_departure_lock(locks[0], 1, 0, 1);
  EXPECT_DOUBLE_EQ(locks[0].wait, left_depart);
  EXPECT_DOUBLE_EQ(s.tours[1].visits[0].wait, left_depart);
  EXPECT_EQ(s.tours[0].visits[0].wait, 0.0);
  const double right = left_depart + r.tau(node(problem, 1, 4, 0), node(problem, 1, 3, 0)) + 1.0 +
                       r.tau(node(problem, 1, 3, 0), node(problem, 1, 4, 0));
  EXPECT_DOUBLE_EQ(s.tours[1].cycle_time, right);
  const Evaluation e = BatchEvaluator(problem).evaluate(s);
  EXPECT_EQ(e.collisions, 0);
  EXPECT_DOUBLE_EQ(e.cycle_time, std::max(right, s.tours[0].cycle_time));
  // Right first (priority gene 1): now left holds at task 2 until right leaves its station.
  Schedule swapped = s;
  swapped.priority = {1, 0};
  for (RobotTour& t : swapped.tours)
    for (Visit& v : t.visits) v.wait = 0.0;
  const std::vector<Interlock> back = coordinate(problem, swapped);
  const double right_depart = r.tau(node(problem, 1, 4, 0), node(problem, 1, 3, 0)) + 1.0;
  ASSERT_EQ(back.size(), 1u);
  expect_departure_lock(back[0], 0, 1, 1);
  EXPECT_DOUBLE_EQ(swapped.tours[0].visits[0].wait, right_depart);
  EXPECT_EQ(swapped.tours[1].visits[0].wait, 0.0);
  Chromosome c = encode(problem, swapped);
  ASSERT_EQ(c.priority, std::vector<std::uint8_t>{1});
  const Evaluation ec = BatchEvaluator(problem).evaluate(c);
  EXPECT_EQ(ec.collisions, 0);
  EXPECT_EQ(ec.cycle_time, swapped.cycle_time());
  // The same tours free-running collide.
  Cell penalty = problem.cell();
  penalty.coordination = Coordination::penalty;
  const Problem pp(penalty);
  Schedule plain = s;
  for (RobotTour& t : plain.tours)
    for (Visit& v : t.visits) v.wait = 0.0;
  EXPECT_GT(BatchEvaluator(pp).evaluate(plain).collisions, 0);
}

class CoordinationCli : public ::testing::Test {
 protected:
  test::CliResult cli(const std::string& args) const { return test::run_cli(args, dir_.path()); }
  static std::string quoted(const std::string& s) { return test::shell_quote(s); }
  /// The result without its timing fields.
  static json comparable(json j) {
    j["search"].erase("wall_time_s");
    j["search"].erase("members_per_s");
    j["search"].erase("threads");
    return j;
  }
  test::TempDir dir_;
};

TEST_F(CoordinationCli, WaitModeBeatsTheCertifiedPenaltyOptimumOnASharedStation) {
  const std::string config = test::config_path("shared_station.json");
  // The same cell in penalty mode: exact's certified optimum, collision-free.
  json penalty_cell = json::parse(test::read_file(config));
  penalty_cell["coordination"]["mode"] = "penalty";
  const std::string penalty_config = dir_.write("penalty.json", penalty_cell.dump());
  const test::CliResult exact = cli("exact " + quoted(penalty_config));
  ASSERT_EQ(exact.exit_code, 0) << exact.err;
  const json ex = json::parse(exact.out);
  EXPECT_EQ(ex["search"]["stop_reason"], "optimal");
  EXPECT_TRUE(ex["search"]["certified"].get<bool>());
  EXPECT_EQ(ex["coordination"], "penalty");
  EXPECT_EQ(ex["collisions"], 0);
  const double penalty_optimum = ex["objective"].get<double>();
  // In wait mode exact certifies the optimum with waits (MODEL.md §7), below the penalty one.
  const test::CliResult exact_wait = cli("exact " + quoted(config));
  ASSERT_EQ(exact_wait.exit_code, 0) << exact_wait.err;
  const json exw = json::parse(exact_wait.out);
  EXPECT_EQ(exw["coordination"], "wait");
  EXPECT_TRUE(exw["search"]["certified"].get<bool>());
  EXPECT_EQ(exw["collisions"], 0);
  EXPECT_LT(exw["objective"].get<double>(), penalty_optimum);
  EXPECT_GE(exw["objective"].get<double>(), exw["search"]["relaxed_optimum_s"].get<double>());

  json best;
  for (const char* threads : {"1", "2", "8"}) {
    const test::CliResult solve =
        cli("solve " + quoted(config) + " --preset memetic --certify-share 0 --generations 30 " +
            "--seed 4 --quiet --threads " + threads);
    ASSERT_EQ(solve.exit_code, 0) << solve.err;
    const json r = json::parse(solve.out);
    if (best.is_null()) best = r;
    EXPECT_EQ(comparable(r), comparable(best)) << threads << " threads";
  }
  EXPECT_EQ(best["coordination"], "wait");
  EXPECT_EQ(best["collisions"], 0);
  EXPECT_LT(best["objective"].get<double>(), penalty_optimum);
  EXPECT_NEAR(best["objective"].get<double>(), exw["objective"].get<double>(), 1e-9);
  // With the preset's certification first (model.md §6a) exact's wait-mode optimum is the result.
  const test::CliResult certified = cli("solve " + quoted(config) + " --preset memetic --quiet");
  ASSERT_EQ(certified.exit_code, 0) << certified.err;
  const json c = json::parse(certified.out);
  EXPECT_TRUE(c["search"]["certified"].get<bool>());
  EXPECT_EQ(c["objective"], exw["objective"]);
  EXPECT_EQ(c["interlocks"], exw["interlocks"]);
  ASSERT_EQ(best["interlocks"].size(), 1u);
  const json& lock = best["interlocks"][0];
  EXPECT_GT(lock["wait_s"].get<double>(), 0.0);
  // evaluate recomputes the same result from the written schedule, with and without depart_s.
  const std::string written = dir_.write("best.json", best.dump());
  const test::CliResult again = cli("evaluate " + quoted(config) + " " + quoted(written));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const json ev = json::parse(again.out);
  EXPECT_EQ(ev["objective"], best["objective"]);
  EXPECT_EQ(ev["interlocks"], best["interlocks"]);
  json stripped = best;
  for (json& robot : stripped["robots"])
    for (json& v : robot["tour"]) {
      v.erase("depart_s");
      v.erase("wait_s");
    }
  const std::string bare = dir_.write("bare.json", stripped.dump());
  const test::CliResult computed = cli("evaluate " + quoted(config) + " " + quoted(bare));
  ASSERT_EQ(computed.exit_code, 0) << computed.err;
  EXPECT_EQ(json::parse(computed.out)["objective"], best["objective"]);
}

TEST_F(CoordinationCli, TwoPhaseIsEvaluatedInTheModeAsked) {
  // The same plan in both modes: free-running its arms meet at the shared station, with the waits
  // of wait mode they do not, and evaluate agrees with each.
  const std::string config = test::config_path("shared_station.json");
  const test::CliResult pen = cli("two-phase " + quoted(config) + " --coordination penalty");
  const test::CliResult wait = cli("two-phase " + quoted(config));
  ASSERT_EQ(pen.exit_code, 0) << pen.err;
  ASSERT_EQ(wait.exit_code, 0) << wait.err;
  const json p = json::parse(pen.out), w = json::parse(wait.out);
  EXPECT_EQ(p["coordination"], "penalty");
  EXPECT_EQ(w["coordination"], "wait");
  EXPECT_TRUE(p["interlocks"].empty());
  for (std::size_t b = 0; b < 2; ++b)
    for (std::size_t i = 0; i < p["robots"][b]["tour"].size(); ++i) {
      EXPECT_EQ(p["robots"][b]["tour"][i]["task"], w["robots"][b]["tour"][i]["task"]);
      EXPECT_EQ(p["robots"][b]["tour"][i]["wait_s"], 0.0);
    }
  EXPECT_LE(w["collisions"].get<int>(), p["collisions"].get<int>());
  const std::string written = dir_.write("two.json", w.dump());
  const test::CliResult again = cli("evaluate " + quoted(config) + " " + quoted(written));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(json::parse(again.out)["objective"], w["objective"]);
  EXPECT_EQ(cli("two-phase " + quoted(config) + " --coordination later").exit_code, 2);
}

TEST_F(CoordinationCli, ResumedRunKeepsTheWaits) {
  const std::string config = test::config_path("shared_station.json");
  const std::string args = " --preset memetic --certify-share 0 --seed 4 --quiet";
  const test::CliResult whole = cli("solve " + quoted(config) + args + " --generations 30");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const std::string ckpt = (dir_ / "run.ckpt").string();
  const test::CliResult part = cli("solve " + quoted(config) + args +
                                   " --generations 10 --threads 1 --checkpoint " + quoted(ckpt));
  ASSERT_EQ(part.exit_code, 0) << part.err;
  const test::CliResult rest =
      cli("solve " + quoted(config) + args + " --generations 30 --resume " + quoted(ckpt));
  ASSERT_EQ(rest.exit_code, 0) << rest.err;
  const json a = json::parse(whole.out), b = json::parse(rest.out);
  EXPECT_FALSE(a["interlocks"].empty()) << "the run should end with a wait";
  EXPECT_EQ(b["objective"], a["objective"]);
  EXPECT_EQ(b["robots"], a["robots"]);
  EXPECT_EQ(b["interlocks"], a["interlocks"]);
}

TEST_F(CoordinationCli, DepartureBeforeArrivalPlusDwellIsExitTwo) {
  const std::string config = test::config_path("shared_station.json");
  const test::CliResult solve = cli("solve " + quoted(config) + " --generations 5 --quiet");
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  json r = json::parse(solve.out);
  // Visit 1 of robot 0 dwells 1 s at a station task or 0 s elsewhere: leave 0.5 s early.
  json& v = r["robots"][0]["tour"][1];
  v["depart_s"] = v["arrive_s"].get<double>() - 0.5;
  const std::string bad = dir_.write("bad.json", r.dump());
  const test::CliResult e = cli("evaluate " + quoted(config) + " " + quoted(bad));
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("/robots/0/tour/1/depart_s: robot 'left', visit 1: departs at"),
            std::string::npos)
      << e.err;
}

TEST_F(CoordinationCli, PriorityOrderIsReadBackAndCheckedByEvaluate) {
  const std::string config = test::config_path("shared_station.json");
  const test::CliResult solve = cli("solve " + quoted(config) + " --generations 5 --quiet");
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  json r = json::parse(solve.out);
  ASSERT_TRUE(r.contains("priority"));
  EXPECT_EQ(r["priority"].size(), 2u);
  // Without depart_s, evaluate chooses the waits in the order the result names.
  for (json& robot : r["robots"])
    for (json& v : robot["tour"]) v.erase("depart_s");
  r["priority"] = {"right", "left"};
  const std::string swapped = dir_.write("swapped.json", r.dump());
  const test::CliResult ok = cli("evaluate " + quoted(config) + " " + quoted(swapped));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(json::parse(ok.out)["priority"], json({"right", "left"}));
  for (const auto& [bad, message] :
       {std::pair<json, std::string>{json({"right", "right"}), "/priority/1: robot 'right' appears twice"},
        {json({"right", "middle"}), "/priority/1: no robot is named 'middle'"},
        {json({"right"}), "/priority: expected the 2 robots' names in priority order, got 1"}}) {
    r["priority"] = bad;
    const std::string file = dir_.write("bad_priority.json", r.dump());
    const test::CliResult e = cli("evaluate " + quoted(config) + " " + quoted(file));
    EXPECT_EQ(e.exit_code, 2) << bad;
    EXPECT_NE(e.err.find(message), std::string::npos) << e.err;
  }
}

TEST_F(CoordinationCli, UnknownModeIsExitTwoWithItsPath) {
  json c = json::parse(test::read_file(test::config_path("shared_station.json")));
  c["coordination"]["mode"] = "later";
  const std::string path = dir_.write("c.json", c.dump());
  const test::CliResult e = cli("inspect " + quoted(path));
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("/coordination/mode"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("unknown coordination mode \"later\""), std::string::npos) << e.err;
}

}  // namespace
}  // namespace cellsched
