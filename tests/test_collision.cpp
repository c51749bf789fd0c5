// Continuous collision check and evaluator (MODEL.md §2–§5): the fast check against the dense
// oracle on seeded random schedules, known answers, speed bounds, the link-pair distance kernel,
// cycle times by hand, and the chromosome fast path against decode() + evaluate(Schedule).
//
// CELLSCHED_COLLISION_SCHEDULES overrides the number of random schedules compared with the oracle.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <new>
#include <thread>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <numeric>
#include <random>
#include <set>
#include <string>

#include "cellsched/collision.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/timeline.hpp"

/// Heap allocations made by this process (counted by the replaced operator new below).
std::atomic<long> g_allocations{0};

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // new and delete below pair malloc/free
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace cellsched {
namespace {

constexpr double kPi = std::numbers::pi;
/// Oracle sampling step (s).
constexpr double kOracleDt = 1e-4;
/// Extra clearance of the oracle that bounds the fast check's reports from above (m).
constexpr double kOracleMargin = 2e-3;

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

Chromosome random_chromosome(int n, std::mt19937_64& rng) {
  Chromosome c;
  c.seq.resize(n);
  for (int i = 0; i < n; ++i) c.seq[i] = i;
  std::shuffle(c.seq.begin(), c.seq.end(), rng);
  std::uniform_int_distribution<int> gene(0, 7), bit(0, 1);
  for (int i = 0; i < n; ++i) c.cfg.push_back(static_cast<std::uint8_t>(gene(rng)));
  for (int i = 0; i < n - 2; ++i) c.split.push_back(static_cast<std::uint8_t>(bit(rng)));
  return c;
}

/// Tilts the second robot's base a little (about x and y), as a base on a slope would be, and
/// gives it a tool whose TCP is off the flange axis.
void tilt_second_base(Cell& cell) {
  cell.robots[1].base =
      cell.robots[1].base * make_pose(Vec3(0.02, -0.01, 0.0), Vec3(0.06, -0.04, 0.0));
  cell.robots[1].model.tool = make_pose(Vec3(0.03, -0.02, 0.11), Vec3(0.0, 0.2, 0.0));
}

/// A generated cell with dwell times on some tasks and the given clearance.
Cell test_cell(int n, std::uint64_t seed, const std::string& layout, double max_dwell,
               double clearance, bool tilted = false) {
  Cell cell = generate_cell(n, seed, layout);
  if (tilted) tilt_second_base(cell);
  std::mt19937_64 rng(seed * 7919 + 1);
  std::uniform_real_distribution<double> dwell(0.0, max_dwell);
  for (Task& t : cell.tasks) t.dwell = (max_dwell > 0 && rng() % 2) ? dwell(rng) : 0.0;
  cell.collision.clearance = clearance;
  return cell;
}

Robot puma(const std::string& name, const Vec3& xyz, double yaw) {
  return Robot{name, *builtin_model("puma560"), make_pose(xyz, {0, 0, yaw}), {}};
}

Task task(int id, const Vec3& xyz, double dwell = 0.0) {
  Task t;
  t.id = id;
  t.xyz = xyz;
  t.rpy = {kPi, 0, 0};
  t.dwell = dwell;
  return t;
}

/// First valid configuration of robot b at task p.
int first_config(const Problem& problem, int b, int p) {
  const RobotTables& t = problem.robot(b);
  for (int k = 0; k < kConfigs; ++k)
    if (t.valid[t.node(p, k)]) return k;
  ADD_FAILURE() << "task " << p << " unreachable for robot " << b;
  return 0;
}

Schedule make_schedule(const Problem& problem, const std::vector<std::vector<int>>& tasks) {
  Schedule s;
  for (int b = 0; b < static_cast<int>(tasks.size()); ++b) {
    RobotTour tour;
    for (int p : tasks[b]) tour.visits.push_back({p, first_config(problem, b, p), 0.0});
    s.tours.push_back(tour);
  }
  compute_times(problem, s);
  return s;
}

/// Every SIMD level this CPU can run.
std::vector<SimdLevel> supported_levels() {
  std::vector<SimdLevel> levels;
  for (SimdLevel l : {SimdLevel::baseline, SimdLevel::avx2, SimdLevel::avx512})
    if (static_cast<int>(l) <= static_cast<int>(best_simd_level())) levels.push_back(l);
  return levels;
}

std::vector<IntervalPair> fast_pairs(const CollisionChecker& checker, const Schedule& s) {
  const std::vector<Timeline> tl = build_timelines(checker.problem(), s);
  std::vector<IntervalPair> pairs;
  checker.count(0, tl[0], 1, tl[1], &pairs);
  return pairs;
}

// ---- Link-pair distance kernel -------------------------------------------------------------

/// Brute-force segment distance over sampled points.
double sampled_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1, int n) {
  double best = 1e300;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      best = std::min(
          best, ((p0 + (p1 - p0) * (double(i) / n)) - (q0 + (q1 - q0) * (double(j) / n))).norm());
  return best;
}

/// Polyline whose first segment is [a, b] and whose other points are far away.
std::array<Vec3, kLinkPoints> polyline(const Vec3& a, const Vec3& b, double far) {
  std::array<Vec3, kLinkPoints> p;
  p[0] = a;
  p[1] = b;
  for (int i = 2; i < kLinkPoints; ++i) p[i] = Vec3(far, far + i, far);
  return p;
}

TEST(LinkPairDistances, SpecialCases) {
  struct Case {
    const char* name;
    Vec3 p0, p1, q0, q1;
    double expected;
  };
  const Case cases[] = {
      {"parallel offset", {0, 0, 0}, {1, 0, 0}, {0.2, 0.3, 0}, {0.8, 0.3, 0}, 0.3},
      {"parallel shifted past the end",
       {0, 0, 0},
       {1, 0, 0},
       {1.5, 0.4, 0},
       {2.5, 0.4, 0},
       std::hypot(0.5, 0.4)},
      {"collinear overlapping", {0, 0, 0}, {1, 0, 0}, {0.5, 0, 0}, {1.5, 0, 0}, 0.0},
      {"collinear disjoint", {0, 0, 0}, {1, 0, 0}, {1.25, 0, 0}, {2, 0, 0}, 0.25},
      {"antiparallel", {0, 0, 0}, {0, 0, 1}, {0.1, 0, 0.9}, {0.1, 0, 0.1}, 0.1},
      {"both points", {0.1, 0.2, 0.3}, {0.1, 0.2, 0.3}, {0.4, 0.6, 0.3}, {0.4, 0.6, 0.3}, 0.5},
      {"point to segment", {0.5, 1, 0}, {0.5, 1, 0}, {0, 0, 0}, {1, 0, 0}, 1.0},
      {"segment to point beyond the end", {0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 0, 0}, 1.0},
      {"crossing", {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, 0.0},
      {"skew", {-1, 0, 0}, {1, 0, 0}, {0, -1, 0.7}, {0, 1, 0.7}, 0.7},
      {"skew, closest at ends", {0, 0, 0}, {1, 0, 0}, {2, 1, 1}, {2, 3, 1}, std::sqrt(3.0)},
      {"nearly parallel", {0, 0, 0}, {1, 0, 0}, {0, 0.2, 0}, {1, 0.2 + 1e-9, 0}, 0.2},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto a = polyline(c.p0, c.p1, 50.0), b = polyline(c.q0, c.q1, -50.0);
    const auto d = link_pair_distances(a, b);
    EXPECT_NEAR(d[0], c.expected, 1e-12);
    EXPECT_NEAR(d[0], segment_distance(c.p0, c.p1, c.q0, c.q1), 1e-12);
    const auto d_swapped = link_pair_distances(b, a);
    EXPECT_NEAR(d_swapped[0], d[0], 1e-12);
  }
}

TEST(LinkPairDistances, AgreesWithBruteForceOnRandomPolylines) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  auto point = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  for (int trial = 0; trial < 60; ++trial) {
    std::array<Vec3, kLinkPoints> a, b;
    for (auto& p : a) p = point();
    for (auto& p : b) p = point();
    if (trial % 5 == 0) a[3] = a[2];                  // a zero-length segment
    if (trial % 7 == 0) b[2] = b[1] + (b[1] - b[0]);  // collinear continuation
    const auto d = link_pair_distances(a, b);
    const auto d_swapped = link_pair_distances(b, a);
    for (int i = 0; i < kLinks; ++i) {
      for (int j = 0; j < kLinks; ++j) {
        const double expected = segment_distance(a[i], a[i + 1], b[j], b[j + 1]);
        EXPECT_NEAR(d[i * kLinks + j], expected, 1e-12);
        EXPECT_NEAR(d_swapped[j * kLinks + i], d[i * kLinks + j], 1e-12);
        const int n = 60;
        const double brute = sampled_distance(a[i], a[i + 1], b[j], b[j + 1], n);
        const double step = ((a[i + 1] - a[i]).norm() + (b[j + 1] - b[j]).norm()) / n;
        EXPECT_LE(d[i * kLinks + j], brute + 1e-12);
        EXPECT_GE(d[i * kLinks + j], brute - step);
      }
    }
  }
}

// ---- Speed bounds ----------------------------------------------------------------------------

TEST(CollisionChecker, LinkSpeedBoundsHoldAlongMoves) {
  for (const char* layout : {"facing", "mixed"}) {
    const Problem problem(generate_cell(6, 3, layout));
    const CollisionChecker checker(problem);
    std::mt19937_64 rng(5);
    for (int b = 0; b < 2; ++b) {
      const RobotTables& tab = problem.robot(b);
      const Robot& robot = problem.cell().robots[b];
      std::vector<int> nodes;
      for (int node = 0; node < tab.home_node(); ++node)
        if (tab.valid[node]) nodes.push_back(node);
      double ratio_sum = 0;
      int ratio_count = 0;
      for (int trial = 0; trial < 40; ++trial) {
        const int from = nodes[rng() % nodes.size()], to = nodes[rng() % nodes.size()];
        if (from == to) continue;
        const double tau = tab.tau(from, to);
        const auto bound = checker.link_speed_bounds(b, from, to);
        constexpr int kSteps = 2000;
        std::array<double, kLinkPoints> max_speed{};
        std::array<Vec3, kLinkPoints> prev;
        for (int s = 0; s <= kSteps; ++s) {
          Joints q;
          for (int j = 0; j < kJoints; ++j)
            q[j] = tab.joints[from][j] + (tab.joints[to][j] - tab.joints[from][j]) * s / kSteps;
          const auto pts = link_points(robot.model, q);
          for (int i = 0; i < kLinkPoints; ++i) {
            const Vec3 w = robot.base * pts[i];
            if (s > 0) max_speed[i] = std::max(max_speed[i], (w - prev[i]).norm() / (tau / kSteps));
            prev[i] = w;
          }
        }
        for (int l = 0; l < kLinks; ++l) {
          const double measured = std::max(max_speed[l], max_speed[l + 1]);
          EXPECT_LE(measured, bound[l] * (1 + 1e-9) + 1e-12)
              << layout << " robot " << b << " link " << l << " move " << from << "→" << to;
          if (l >= 2 && measured > 0) {
            ratio_sum += bound[l] / measured;
            ++ratio_count;
          }
        }
      }
      // On average the bounds of the moving links stay within a small factor of the true peak.
      std::printf("%s robot %d: mean bound / peak speed %.2f\n", layout, b,
                  ratio_sum / ratio_count);
      EXPECT_LT(ratio_sum / ratio_count, 2.5) << layout;
    }
  }
}

TEST(CollisionChecker, OwnKinematicsMatchesLinkPoints) {
  for (const std::string layout : {"facing", "side-by-side", "mixed", "tilted"}) {
    Cell cell = generate_cell(8, 21, layout == "tilted" ? "facing" : layout);
    if (layout == "tilted") tilt_second_base(cell);
    const Problem problem(cell);
    for (SimdLevel level : supported_levels()) {
      const CollisionChecker checker(problem, level);
      std::mt19937_64 rng(2);
      for (int k = 0; k < 20; ++k) {
        const Schedule s = decode(problem, random_chromosome(problem.n_tasks(), rng));
        const std::vector<Timeline> tl = build_timelines(problem, s);
        for (int b = 0; b < 2; ++b) {
          const Robot& robot = problem.cell().robots[b];
          const RobotTables& tab = problem.robot(b);
          for (const TimelineInterval& iv : tl[b]) {
            for (double f : {0.0, 0.3, 0.5, 0.77, 1.0}) {
              const double t = iv.start + f * (iv.end - iv.start);
              const double u = iv.is_static() ? 0.0 : (t - iv.start) / tab.tau(iv.from, iv.to);
              Joints q;
              for (int j = 0; j < kJoints; ++j)
                q[j] = tab.joints[iv.from][j] + u * (tab.joints[iv.to][j] - tab.joints[iv.from][j]);
              const auto expected = link_points(robot.model, q);
              const auto got = checker.link_points_at(b, iv, t);
              for (int i = 0; i < kLinkPoints; ++i)
                EXPECT_LT((got[i] - robot.base * expected[i]).norm(), 1e-9)
                    << layout << " point " << i << " SIMD level " << static_cast<int>(level);
            }
          }
        }
      }
    }
  }
}

// ---- Fast check against the dense oracle -----------------------------------------------------

struct OracleStats {
  int schedules = 0, fast = 0, oracle = 0, oracle_margin = 0;
};

void compare_with_oracle(const Cell& cell, int schedules, std::uint64_t seed, OracleStats& stats) {
  const Problem problem(cell);
  std::vector<std::unique_ptr<CollisionChecker>> checkers;
  for (SimdLevel level : supported_levels())
    checkers.push_back(std::make_unique<CollisionChecker>(problem, level));
  std::mt19937_64 rng(seed);
  for (int k = 0; k < schedules; ++k) {
    const Chromosome c = random_chromosome(problem.n_tasks(), rng);
    const Schedule s = decode(problem, c);
    const DenseCollisionResult exact = collisions_dense(problem, s, 0, 1, kOracleDt, 0.0);
    const std::vector<Timeline> tl = build_timelines(problem, s);
    ASSERT_EQ(tl[0], exact.timeline_a);
    ASSERT_EQ(tl[1], exact.timeline_b);
    const std::set<IntervalPair> lo(exact.pairs.begin(), exact.pairs.end());
    std::set<IntervalPair> hi;
    for (const DenseOverlap& o : exact.overlaps)
      if (o.min_gap < kOracleMargin) hi.insert(o.pair);
    for (const auto& checker : checkers) {
      const auto fast = fast_pairs(*checker, s);
      const std::set<IntervalPair> f(fast.begin(), fast.end());
      const int level = static_cast<int>(checker->simd_level());
      for (const IntervalPair& p : lo)
        EXPECT_TRUE(f.count(p)) << cell.name << " schedule " << k << " SIMD level " << level
                                << ": fast check misses pair (" << p.first << ", " << p.second
                                << ")";
      for (const IntervalPair& p : f)
        EXPECT_TRUE(hi.count(p)) << cell.name << " schedule " << k << " SIMD level " << level
                                 << ": fast check reports pair (" << p.first << ", " << p.second
                                 << ") the +2 mm oracle does not";
      EXPECT_EQ(checker->count(s), static_cast<int>(fast.size()));
      if (checker == checkers.back()) stats.fast += static_cast<int>(f.size());
    }
    ++stats.schedules;
    stats.oracle += static_cast<int>(lo.size());
    stats.oracle_margin += static_cast<int>(hi.size());
  }
}

TEST(CollisionChecker, NeverMissesOracleContactsNorReportsBeyondTheMargin) {
  const int total = env_int("CELLSCHED_COLLISION_SCHEDULES", 1000);
  struct Setup {
    const char* layout;
    int n;
    double max_dwell, clearance;
    bool tilted = false;
  };
  const Setup setups[] = {
      {"facing", 4, 0.0, 0.0},       {"facing", 5, 0.4, 0.02},       {"facing", 3, 0.3, 0.0},
      {"side-by-side", 4, 0.3, 0.0}, {"side-by-side", 5, 0.0, 0.05}, {"mixed", 4, 0.2, 0.0},
      {"mixed", 5, 0.3, 0.01},       {"facing", 6, 0.2, 0.0},        {"facing", 5, 0.2, 0.01, true},
  };
  const int per_cell = std::max(1, total / static_cast<int>(std::size(setups)));
  OracleStats stats;
  std::uint64_t seed = 100;
  for (const Setup& st : setups) {
    compare_with_oracle(test_cell(st.n, seed, st.layout, st.max_dwell, st.clearance, st.tilted),
                        per_cell, seed, stats);
    ++seed;
  }
  // The comparison is only meaningful when both outcomes occur often.
  EXPECT_GT(stats.oracle, stats.schedules / 4);
  EXPECT_LT(stats.oracle, stats.schedules * 20);
  RecordProperty("schedules", stats.schedules);
  RecordProperty("fast_pairs", stats.fast);
  RecordProperty("oracle_pairs", stats.oracle);
  RecordProperty("oracle_margin_pairs", stats.oracle_margin);
  std::printf("schedules %d: colliding pairs fast %d, oracle %d, oracle +2 mm %d\n",
              stats.schedules, stats.fast, stats.oracle, stats.oracle_margin);
}

TEST(CollisionChecker, CountUpToIsTheCountCappedAtTheLimit) {
  // The early-stopping count (exact's enumeration uses it) against the full count, on random
  // schedules of crowded cells where many pairs are in contact.
  std::mt19937 rng(5);
  int above_two = 0;
  for (const char* layout : {"mixed", "facing"}) {
    const Problem problem(test_cell(8, 31, layout, 0.2, 0.02));
    const CollisionChecker checker(problem);
    const BatchEvaluator evaluator(problem);
    for (int draw = 0; draw < 60; ++draw) {
      std::vector<int> tasks(8);
      std::iota(tasks.begin(), tasks.end(), 0);
      std::shuffle(tasks.begin(), tasks.end(), rng);
      const int n1 = 1 + static_cast<int>(rng() % 7);
      Schedule s = make_schedule(problem, {std::vector<int>(tasks.begin(), tasks.begin() + n1),
                                           std::vector<int>(tasks.begin() + n1, tasks.end())});
      for (RobotTour& tour : s.tours)
        for (Visit& v : tour.visits) {
          const RobotTables& t = problem.robot(static_cast<int>(&tour - s.tours.data()));
          const int k = static_cast<int>(rng() % kConfigs);
          if (t.valid[t.node(v.task, k)]) v.config = k;
        }
      compute_times(problem, s);
      const int full = checker.count(s);
      if (full > 2) ++above_two;
      const Evaluation whole = evaluator.evaluate(s);
      for (int limit = 1; limit <= 6; ++limit) {
        EXPECT_EQ(checker.count_up_to(s, limit), std::min(full, limit))
            << layout << " draw " << draw << " limit " << limit;
        // The evaluator's capped evaluation (the large-cell local search's): exact below the limit.
        const Evaluation capped = evaluator.evaluate(s, limit);
        EXPECT_EQ(capped.collisions, std::min(whole.collisions, limit));
        EXPECT_EQ(capped.cycle_time, whole.cycle_time);
        if (whole.collisions < limit) {
          EXPECT_EQ(capped.objective, whole.objective);
        }
      }
    }
  }
  EXPECT_GT(above_two, 10) << "too few schedules with several contacts for the test to mean much";
}

// ---- Known answers ---------------------------------------------------------------------------

TEST(CollisionChecker, RobotsFarApartNeverCollide) {
  Cell cell;
  cell.name = "far";
  cell.robots = {puma("a", {0, 0, 0}, 0), puma("b", {10, 0, 0}, kPi)};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(0.35, 0.7), y(-0.3, 0.3), z(0.2, 0.6);
  for (int i = 0; i < 8; ++i) {
    const double xi = x(rng);
    cell.tasks.push_back(task(i + 1, {i < 4 ? xi : 10 - xi, y(rng), z(rng)}, 0.1 * (i % 3)));
  }
  const Problem problem(cell);
  const BatchEvaluator eval(problem, true);
  const CollisionChecker checker(problem);
  for (int k = 0; k < 50; ++k) {
    Schedule s;
    s.tours.resize(2);
    for (int p = 0; p < 8; ++p) {
      const int b = p < 4 ? 0 : 1;
      const RobotTables& t = problem.robot(b);
      std::vector<int> valid;
      for (int c = 0; c < kConfigs; ++c)
        if (t.valid[t.node(p, c)]) valid.push_back(c);
      ASSERT_FALSE(valid.empty());
      s.tours[b].visits.push_back({p, valid[rng() % valid.size()], 0.0});
    }
    std::shuffle(s.tours[0].visits.begin(), s.tours[0].visits.end(), rng);
    std::shuffle(s.tours[1].visits.begin(), s.tours[1].visits.end(), rng);
    compute_times(problem, s);
    EXPECT_EQ(checker.count(s), 0);
    const Evaluation e = eval.evaluate(s);
    EXPECT_EQ(e.collisions, 0);
    EXPECT_EQ(e.objective, e.cycle_time);
  }
}

Cell facing_cell_with(std::vector<Task> tasks) {
  Cell cell;
  cell.name = "facing-known";
  cell.robots = {puma("left", {0, 0, 0}, 0), puma("right", {1.2, 0, 0}, kPi)};
  cell.tasks = std::move(tasks);
  return cell;
}

TEST(CollisionChecker, RobotsAtTheSamePointAtTheSameTimeCollide) {
  // Tasks 0 and 1 are the same point; each robot starts there.
  const Problem problem(facing_cell_with({task(1, {0.6, 0.05, 0.35}), task(2, {0.6, 0.05, 0.35}),
                                          task(3, {0.45, -0.3, 0.4}), task(4, {0.75, 0.3, 0.45})}));
  const CollisionChecker checker(problem);
  const Schedule s = make_schedule(problem, {{0, 2}, {1, 3}});
  const auto pairs = fast_pairs(checker, s);
  ASSERT_FALSE(pairs.empty());
  EXPECT_EQ(pairs.front(), (IntervalPair{0, 0}));
  const DenseCollisionResult oracle = collisions_dense(problem, s, 0, 1, kOracleDt, 0.0);
  EXPECT_FALSE(oracle.pairs.empty());
}

TEST(CollisionChecker, RobotPassingThroughAnotherRobotsDwellPointCollides) {
  // Left dwells at X for 20 s; right moves 3 → 2 (= X) → 4 and passes X at one instant.
  const Problem problem(
      facing_cell_with({task(1, {0.6, 0.0, 0.4}, 20.0), task(2, {0.6, 0.0, 0.4}),
                        task(3, {0.7, -0.35, 0.35}), task(4, {0.7, 0.35, 0.45})}));
  const CollisionChecker checker(problem);
  const Schedule s = make_schedule(problem, {{0}, {2, 1, 3}});
  const std::vector<Timeline> tl = build_timelines(problem, s);
  ASSERT_EQ(tl[0].size(), 1u);  // one dwell over the whole cycle
  ASSERT_GE(tl[1].size(), 3u);  // moves 3 → X, X → 4, 4 → 3, then the rest
  const auto pairs = fast_pairs(checker, s);
  const std::set<IntervalPair> f(pairs.begin(), pairs.end());
  EXPECT_TRUE(f.count({0, 0}));  // arriving at X
  EXPECT_TRUE(f.count({0, 1}));  // leaving X
  const DenseCollisionResult oracle = collisions_dense(problem, s, 0, 1, kOracleDt, 0.0);
  const std::set<IntervalPair> o(oracle.pairs.begin(), oracle.pairs.end());
  EXPECT_TRUE(o.count({0, 0}));
  EXPECT_TRUE(o.count({0, 1}));
}

TEST(CollisionChecker, StaticOverlapCountsEveryIntervalPair) {
  // Both robots stand at the same point: left dwells 2 s; right dwells 1 s, then rests until T.
  const Problem problem(
      facing_cell_with({task(1, {0.6, 0.0, 0.4}, 2.0), task(2, {0.6, 0.0, 0.4}, 1.0)}));
  const BatchEvaluator eval(problem, true);
  const Schedule s = make_schedule(problem, {{0}, {1}});
  const Evaluation e = eval.evaluate(s);
  EXPECT_EQ(e.collisions, 2);
  EXPECT_DOUBLE_EQ(e.cycle_time, 2.0);
  EXPECT_DOUBLE_EQ(e.objective, std::exp(5.0 * 2) * 2.0);
  EXPECT_EQ(count_collisions_dense(problem, s, kOracleDt, 0.0), 2);
}

TEST(CollisionChecker, ClearanceTurnsNearMissIntoContact) {
  // Both robots stand still with their tools 0.3 m apart horizontally.
  std::vector<Task> tasks = {task(1, {0.45, 0.0, 0.3}, 1.0), task(2, {0.75, 0.0, 0.3}, 1.0)};
  Cell cell = facing_cell_with(tasks);
  const Problem far(cell);
  const Schedule s = make_schedule(far, {{0}, {1}});
  // Smallest capsule gap between the two static arms, from the library's kinematics.
  double gap = 1e9;
  std::array<std::array<Capsule, kLinks>, 2> caps;
  for (int b = 0; b < 2; ++b) {
    const Robot& r = far.cell().robots[b];
    const Visit& v = s.tours[b].visits[0];
    const auto pts = link_points(r.model, far.robot(b).joints[far.robot(b).node(v.task, v.config)]);
    for (int l = 0; l < kLinks; ++l)
      caps[b][l] = {r.base * pts[l], r.base * pts[l + 1], r.model.link_radius[l]};
  }
  for (const Capsule& a : caps[0])
    for (const Capsule& b : caps[1]) gap = std::min(gap, capsule_distance(a, b));
  ASSERT_GT(gap, 0.01);
  EXPECT_EQ(CollisionChecker(far).count(s), 0);
  cell.collision.clearance = gap + 0.002;
  const Problem near(cell);
  EXPECT_EQ(CollisionChecker(near).count(s), 1);
  cell.collision.clearance = gap - 0.002;
  const Problem just_clear(cell);
  EXPECT_EQ(CollisionChecker(just_clear).count(s), 0);
}

// ---- Cycle times and the evaluator -------------------------------------------------------------

TEST(BatchEvaluator, CycleTimesMatchAHandComputation) {
  Cell cell = facing_cell_with({task(1, {0.5, 0.2, 0.35}, 0.5), task(2, {0.7, -0.2, 0.4}, 0.0),
                                task(3, {0.55, -0.1, 0.3}, 0.25), task(4, {0.65, 0.3, 0.45}, 1.0),
                                task(5, {0.6, 0.0, 0.5}, 0.125)});
  cell.robots[1].model.joint_speed = {1.5, 1.3, 2.0, 5.0, 5.0, 5.5};
  const Problem problem(cell);
  Chromosome c;
  c.seq = {3, 0, 4, 1, 2};
  c.cfg = {5, 2, 7, 0, 6};
  c.split = {1, 0, 1};  // N1 = 3
  // By hand: gene g → first valid of g, g+1, … (mod 8) from ik(); τ = max_j |Δq_j| / ω_j.
  double t_beta[2] = {0, 0};
  for (int b = 0; b < 2; ++b) {
    const Robot& r = cell.robots[b];
    std::vector<Joints> q;
    std::vector<double> dwell;
    for (int i = b == 0 ? 0 : 3; i < (b == 0 ? 3 : 5); ++i) {
      const IkSolutions sol = ik(r.model, task_in_base(r, cell.tasks[c.seq[i]]));
      int k = c.cfg[i];
      while (!sol.valid[k]) k = (k + 1) % kConfigs;
      q.push_back(sol.joints[k]);
      dwell.push_back(cell.tasks[c.seq[i]].dwell);
    }
    for (std::size_t i = 0; i < q.size(); ++i) {
      const Joints& from = q[i];
      const Joints& to = q[(i + 1) % q.size()];
      double tau = 0;
      for (int j = 0; j < kJoints; ++j)
        tau = std::max(tau, std::abs(to[j] - from[j]) / r.model.joint_speed[j]);
      t_beta[b] += tau + dwell[i];
    }
  }
  for (bool collisions : {false, true}) {
    const BatchEvaluator eval(problem, collisions);
    const Evaluation e = eval.evaluate(c);
    EXPECT_NEAR(e.robot_cycle_time[0], t_beta[0], 1e-12);
    EXPECT_NEAR(e.robot_cycle_time[1], t_beta[1], 1e-12);
    EXPECT_NEAR(e.cycle_time, std::max(t_beta[0], t_beta[1]), 1e-12);
    EXPECT_EQ(e.unreachable, 0);
    EXPECT_DOUBLE_EQ(e.objective, std::exp(5.0 * e.collisions) * e.cycle_time);
    if (!collisions) {
      EXPECT_EQ(e.collisions, 0);
    }
  }
}

TEST(BatchEvaluator, UnreachableTasksArePenalisedAndLeftOut) {
  // Task 3 is out of the right robot's reach.
  Cell cell = facing_cell_with(
      {task(1, {0.5, 0.2, 0.35}), task(2, {0.7, -0.2, 0.4}), task(3, {0.05, 0.45, 0.4})});
  const Problem problem(cell);
  ASSERT_FALSE(problem.robot(1).reachable(2));
  Chromosome c;
  c.seq = {0, 1, 2};
  c.cfg = {0, 0, 0};
  c.split = {0};  // N1 = 1: right gets tasks 1 and 2
  const BatchEvaluator eval(problem, false);
  const Evaluation e = eval.evaluate(c);
  EXPECT_EQ(e.unreachable, 1);
  EXPECT_DOUBLE_EQ(e.robot_cycle_time[0], 0.0);  // one task, no move, no dwell
  const Schedule s = decode(problem, c);
  EXPECT_DOUBLE_EQ(e.robot_cycle_time[1], s.tours[1].cycle_time);
  // Both tours take no time (one visit each, no move, no dwell): with a penalty, E saturates
  // rather than scoring 0 and beating every real schedule (MODEL.md §4).
  ASSERT_EQ(e.cycle_time, 0.0);
  EXPECT_EQ(e.objective, kMaxObjective);
  // With two visits for robot 0 (its tour moves), E is Eq. 7.
  c.split = {1};  // N1 = 2: left gets tasks 1 and 2, right task 3
  const Evaluation f = eval.evaluate(c);
  EXPECT_EQ(f.unreachable, 1);
  ASSERT_GT(f.cycle_time, 0.0);
  EXPECT_DOUBLE_EQ(f.objective, std::exp(5.0) * f.cycle_time);
}

void expect_same(const Evaluation& a, const Evaluation& b) {
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.cycle_time, b.cycle_time);
  EXPECT_EQ(a.robot_cycle_time[0], b.robot_cycle_time[0]);
  EXPECT_EQ(a.robot_cycle_time[1], b.robot_cycle_time[1]);
  EXPECT_EQ(a.collisions, b.collisions);
  EXPECT_EQ(a.unreachable, b.unreachable);
}

TEST(BatchEvaluator, ChromosomePathAgreesExactlyWithDecodedSchedule) {
  int collisions_seen = 0;
  for (const char* layout : {"facing", "side-by-side", "mixed"}) {
    for (int n : {2, 5, 12}) {
      const Cell cell = test_cell(n, 40 + n, layout, 0.3, 0.01);
      const Problem problem(cell);
      const BatchEvaluator with(problem, true), without(problem, false);
      std::mt19937_64 rng(n);
      std::vector<Chromosome> batch;
      for (int k = 0; k < 40; ++k) batch.push_back(random_chromosome(n, rng));
      std::vector<Evaluation> results(batch.size());
      with.evaluate(batch, results);
      for (std::size_t k = 0; k < batch.size(); ++k) {
        const Schedule s = decode(problem, batch[k]);
        const Evaluation e = with.evaluate(s);
        expect_same(with.evaluate(batch[k]), e);
        expect_same(results[k], e);
        const Evaluation e0 = without.evaluate(batch[k]);
        expect_same(e0, without.evaluate(s));
        EXPECT_EQ(e0.cycle_time, e.cycle_time);
        EXPECT_EQ(e0.cycle_time, s.cycle_time());
        EXPECT_EQ(e0.robot_cycle_time[0], s.tours[0].cycle_time);
        EXPECT_EQ(e0.robot_cycle_time[1], s.tours[1].cycle_time);
        collisions_seen += e.collisions;
      }
    }
  }
  EXPECT_GT(collisions_seen, 0);
}

TEST(BatchEvaluator, SteadyStateEvaluationAllocatesNothing) {
  const Problem problem(test_cell(12, 5, "facing", 0.2, 0.0));
  const BatchEvaluator eval(problem, true);
  std::mt19937_64 rng(4);
  std::vector<Chromosome> batch;
  for (int k = 0; k < 200; ++k) batch.push_back(random_chromosome(12, rng));
  std::vector<Evaluation> results(batch.size());
  eval.evaluate(batch, results);  // warms this thread's buffers
  const long before = g_allocations.load();
  eval.evaluate(batch, results);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(BatchEvaluator, ConcurrentBatchesAgreeWithOneThread) {
  const Problem problem(test_cell(10, 6, "side-by-side", 0.2, 0.01));
  const BatchEvaluator eval(problem, true);
  std::mt19937_64 rng(8);
  std::vector<Chromosome> batch;
  for (int k = 0; k < 300; ++k) batch.push_back(random_chromosome(10, rng));
  std::vector<Evaluation> expected(batch.size());
  eval.evaluate(batch, expected);
  std::vector<std::vector<Evaluation>> got(2, std::vector<Evaluation>(batch.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) threads.emplace_back([&, t] { eval.evaluate(batch, got[t]); });
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < 2; ++t)
    for (std::size_t k = 0; k < batch.size(); ++k) expect_same(got[t][k], expected[k]);
}

TEST(BatchEvaluator, RejectsChromosomesOfTheWrongSize) {
  const Problem problem(generate_cell(5, 2, "facing"));
  const BatchEvaluator eval(problem, true);
  std::mt19937_64 rng(3);
  Chromosome c = random_chromosome(5, rng);
  EXPECT_NO_THROW(eval.evaluate(c));
  Chromosome short_seq = c;
  short_seq.seq.pop_back();
  EXPECT_THROW(eval.evaluate(short_seq), std::invalid_argument);
  Chromosome long_split = c;
  long_split.split.push_back(1);
  EXPECT_THROW(eval.evaluate(long_split), std::invalid_argument);
}

TEST(BatchEvaluator, SchedulesAreRetimedFromTheirVisits) {
  const Problem problem(test_cell(6, 9, "facing", 0.3, 0.0));
  const BatchEvaluator eval(problem, true);
  std::mt19937_64 rng(1);
  const Chromosome c = random_chromosome(6, rng);
  Schedule s = decode(problem, c);
  const Evaluation expected = eval.evaluate(s);
  for (RobotTour& tour : s.tours) {
    tour.cycle_time = 123.0;
    for (Visit& v : tour.visits) v.arrive = -1.0;
  }
  expect_same(eval.evaluate(s), expected);
}

}  // namespace
}  // namespace cellsched
