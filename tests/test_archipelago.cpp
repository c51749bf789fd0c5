// The island model (MODEL.md §6 on oneTBB): determinism over thread counts, stopping rules,
// seeding, migration and the evaluation cache.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/island.hpp"
#include "cellsched/ga/memetic.hpp"
#include "cellsched/ga/operators.hpp"
#include "cellsched/ga/settings.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/problem.hpp"

namespace cellsched::ga {
namespace {

/// A small cell shared by the tests (built once: IK and tables).
const Problem& small_problem() {
  static const Problem problem(generate_cell(9, 3, "facing"));
  return problem;
}

SearchSettings small_options() {
  SearchSettings o;
  o.seed = 5;
  o.ga.population = 24;
  o.islands = 3;
  o.migration_interval = 4;
  o.migrants = 3;
  o.stopping.generations = 20;
  return o;
}

SearchResult run(const SearchSettings& o, const RunControl& control = {},
                 std::optional<Chromosome> seed = std::nullopt) {
  static const BatchEvaluator evaluator(small_problem());
  Archipelago a(evaluator, o, std::move(seed));
  return a.run(control);
}

/// Everything of a result that must not depend on the thread count or the wall clock.
void expect_same_search(const SearchResult& a, const SearchResult& b) {
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.best_evaluation.objective, b.best_evaluation.objective);
  EXPECT_EQ(a.best_island, b.best_island);
  EXPECT_EQ(a.best_generation, b.best_generation);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.generations, b.generations);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.cache_hits, b.cache_hits);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t g = 0; g < a.history.size(); ++g) {
    const GenerationRecord &x = a.history[g], &y = b.history[g];
    ASSERT_EQ(x.generation, y.generation);
    ASSERT_EQ(x.evaluations, y.evaluations) << g;
    ASSERT_EQ(x.cache_hits, y.cache_hits) << g;
    ASSERT_EQ(x.best, y.best) << g;
    ASSERT_EQ(x.mean, y.mean) << g;
    ASSERT_EQ(x.island_best, y.island_best) << g;
    ASSERT_EQ(x.island_mean, y.island_mean) << g;
  }
}

TEST(Archipelago, SameSeedSameResultForAnyThreadCount) {
  for (Topology t : {Topology::ring, Topology::fully_connected}) {
    SearchSettings o = small_options();
    o.topology = t;
    o.threads = 1;
    const SearchResult one = run(o);
    o.threads = 2;
    const SearchResult two = run(o);
    o.threads = 8;
    const SearchResult eight = run(o);
    expect_same_search(one, two);
    expect_same_search(one, eight);
    EXPECT_EQ(one.threads, 1);
    EXPECT_EQ(eight.threads, std::min(8, resolve_threads(0)));  // capped at the cores
  }
}

TEST(Archipelago, OneIslandParallelBatchesAreDeterministic) {
  SearchSettings o = small_options();
  o.islands = 1;
  o.threads = 1;
  const SearchResult serial = run(o);
  o.threads = 4;  // one island on four threads spreads its batches
  expect_same_search(serial, run(o));
}

TEST(Archipelago, MemeticOnALargeCellIsTheSameForAnyThreadCount) {
  // N ≥ kNeighbourListMinTasks: neighbour lists, the deep search of promising children and,
  // once the island stagnates, ruined elites among the children (MODEL.md §6a). The run goes
  // through stagnation: its best stays the same over more than ruin_after generations.
  static const Problem problem(generate_cell(66, 2, "facing"));
  static const BatchEvaluator evaluator(problem);
  SearchSettings o;
  apply_preset(o, Preset::memetic);
  o.seed = 3;
  o.ga.population = 6;
  o.islands = 1;
  o.stopping.generations = 45;
  const auto solve = [&](int threads) {
    o.threads = threads;
    Archipelago a(evaluator, o, std::nullopt);
    return a.run({});
  };
  const SearchResult one = solve(1);
  expect_same_search(one, solve(2));
  int longest = 0;
  for (std::size_t g = 0, from = 0; g < one.history.size(); ++g) {
    if (one.history[g].best != one.history[from].best) from = g;
    longest = std::max(longest, static_cast<int>(g - from));
  }
  EXPECT_GT(longest, MemeticSettings{}.ruin_after);
}

TEST(Archipelago, OtherSeedOtherRun) {
  SearchSettings o = small_options();
  const SearchResult a = run(o);
  o.seed = 6;
  const SearchResult b = run(o);
  EXPECT_NE(a.history[0].mean, b.history[0].mean);
}

TEST(Archipelago, BestEverIsReportedAndReEvaluates) {
  SearchSettings o = small_options();
  const SearchResult r = run(o);
  EXPECT_EQ(r.status, Status::completed);
  EXPECT_EQ(r.generations, 20);
  ASSERT_EQ(r.history.size(), 21u);
  const BatchEvaluator evaluator(small_problem());
  const Evaluation again = evaluator.evaluate(r.best);
  EXPECT_DOUBLE_EQ(again.objective, r.best_evaluation.objective);
  EXPECT_DOUBLE_EQ(r.history.back().best, r.best_evaluation.objective);
  for (std::size_t g = 0; g < r.history.size(); ++g) {
    const GenerationRecord& row = r.history[g];
    EXPECT_EQ(row.generation, static_cast<int>(g));
    if (g > 0) {
      EXPECT_LE(row.best, r.history[g - 1].best);  // best-ever never gets worse
      EXPECT_GE(row.evaluations, r.history[g - 1].evaluations);
    }
    // Every member of every generation was either evaluated or taken from a cache.
    EXPECT_EQ(row.evaluations + row.cache_hits,
              static_cast<std::int64_t>(o.islands) * o.ga.population * (row.generation + 1));
    ASSERT_EQ(row.island_best.size(), 3u);
    for (double b : row.island_best) EXPECT_GE(b, row.best);
  }
  EXPECT_EQ(r.evaluations, r.history.back().evaluations);
}

TEST(Archipelago, CacheAvoidsReEvaluatingConvergedPopulations) {
  SearchSettings o = small_options();
  o.islands = 1;
  o.ga.population = 40;
  o.stopping.generations = 60;
  const SearchResult r = run(o);
  // A converging population repeats members; each repeat is a cache hit, not an evaluation.
  EXPECT_GT(r.cache_hits, 0);
  EXPECT_LT(r.evaluations, 40 * 61);
}

TEST(Archipelago, IndependentIslandsReproduceThePlainGa) {
  SearchSettings o = small_options();
  o.islands = 1;
  const SearchResult plain = run(o);
  o.islands = 3;
  o.topology = Topology::none;
  const SearchResult independent = run(o);
  ASSERT_EQ(plain.history.size(), independent.history.size());
  for (std::size_t g = 0; g < plain.history.size(); ++g) {
    EXPECT_EQ(plain.history[g].island_best[0], independent.history[g].island_best[0]);
    EXPECT_EQ(plain.history[g].island_mean[0], independent.history[g].island_mean[0]);
  }
}

TEST(Archipelago, MigrationChangesTheRunOnlyWhereItHappens) {
  SearchSettings o = small_options();
  o.topology = Topology::none;
  const SearchResult none = run(o);
  o.topology = Topology::ring;
  const SearchResult ring = run(o);
  // Identical up to and including the first migration's generation; then the ring differs.
  for (int g = 0; g <= o.migration_interval; ++g)
    EXPECT_EQ(none.history[g].island_mean, ring.history[g].island_mean) << g;
  bool differs = false;
  for (std::size_t g = o.migration_interval + 1; g < ring.history.size(); ++g)
    differs = differs || none.history[g].island_mean != ring.history[g].island_mean;
  EXPECT_TRUE(differs);
}

TEST(Archipelago, TargetStopsAtTheFirstGenerationReachingIt) {
  SearchSettings o = small_options();
  o.stopping.target = 1e300;
  const SearchResult r = run(o);
  EXPECT_EQ(r.status, Status::target_reached);
  EXPECT_EQ(r.generations, 0);
  EXPECT_EQ(r.history.size(), 1u);
}

TEST(Archipelago, StallStopsInsideAnEpochExactlyLikeAShorterRun) {
  SearchSettings o = small_options();
  o.islands = 2;
  o.ga.population = 12;
  o.migration_interval = 7;
  o.stopping.generations = 2000;
  o.stopping.stall_generations = 9;
  const SearchResult stalled = run(o);
  ASSERT_EQ(stalled.status, Status::stalled);
  EXPECT_EQ(stalled.generations - stalled.best_generation, 9);
  ASSERT_EQ(static_cast<int>(stalled.history.size()), stalled.generations + 1);
  // The same run bounded by generations instead gives the same search.
  o.stopping.stall_generations = 0;
  o.stopping.generations = stalled.generations;
  SearchResult bounded = run(o);
  EXPECT_EQ(bounded.status, Status::completed);
  bounded.status = Status::stalled;
  expect_same_search(stalled, bounded);
}

TEST(Archipelago, TimeLimitStopsALongRun) {
  SearchSettings o = small_options();
  o.stopping.generations = 100000000;
  o.stopping.time_limit_s = 0.2;
  const SearchResult r = run(o);
  EXPECT_EQ(r.status, Status::time_limit);
  EXPECT_GE(r.wall_time_s, 0.2);
  EXPECT_LT(r.wall_time_s, 5.0);
  // Every generation while they fit, then the bounded history (ga/history.hpp).
  EXPECT_EQ(r.history.back().generation, r.generations);
  if (r.generations < static_cast<int>(BoundedHistory::kMaxRows)) {
    EXPECT_EQ(static_cast<int>(r.history.size()), r.generations + 1);
  }
  EXPECT_LE(r.history.size(), BoundedHistory::kMaxRows);
}

TEST(Archipelago, InterruptStopsAtAGenerationBoundaryWithTheBestSoFar) {
  SearchSettings o = small_options();
  o.stopping.generations = 100000000;
  std::atomic<bool> stop{false};
  RunControl control;
  control.interrupt = &stop;
  int epochs = 0;
  control.on_epoch = [&](const EpochReport& e) {
    EXPECT_NE(e.best, nullptr);
    if (++epochs == 3) stop = true;
  };
  const SearchResult r = run(o, control);
  EXPECT_EQ(r.status, Status::interrupted);
  EXPECT_EQ(r.generations, 2 * o.migration_interval);  // set after the second epoch's report
  const BatchEvaluator evaluator(small_problem());
  EXPECT_DOUBLE_EQ(evaluator.evaluate(r.best).objective, r.best_evaluation.objective);
  EXPECT_LE(r.best_evaluation.objective, r.history.back().best);
}

TEST(Archipelago, SeedingCopiesThePreviousResultIntoEveryIsland) {
  SearchSettings o = small_options();
  o.stopping.generations = 0;
  o.ga.population = 30;
  o.ga.seeding_fraction = 0.1;
  const SearchResult first = run(o);
  // A fresh seed stream would not find this chromosome at generation 0 without seeding.
  o.seed = 99;
  const SearchResult seeded = run(o, {}, first.best);
  EXPECT_LE(seeded.best_evaluation.objective, first.best_evaluation.objective);
  for (double b : seeded.history[0].island_best) EXPECT_LE(b, first.best_evaluation.objective);
  // 3 copies per island of 30: two of them are cache hits.
  EXPECT_GE(seeded.cache_hits, 3 * 2);
}

TEST(Island, BestDistinctAndFairReplacement) {
  const BatchEvaluator evaluator(small_problem());
  GaParameters p;
  p.population = 16;
  Island island(evaluator, p, Rng(1));
  island.initialise(nullptr, false);
  const std::vector<int> best = island.best_distinct(5);
  ASSERT_EQ(best.size(), 5u);
  for (std::size_t i = 1; i < best.size(); ++i)
    EXPECT_LE(island.evaluations()[best[i - 1]].objective, island.evaluations()[best[i]].objective);
  double least = island.evaluations()[0].objective;
  for (const Evaluation& e : island.evaluations()) least = std::min(least, e.objective);
  EXPECT_EQ(island.evaluations()[best[0]].objective, least);

  // Immigrants: one excellent chromosome twice (taken once) and one worse than everything.
  Island donor(evaluator, p, Rng(2));
  donor.initialise(nullptr, false);
  const int d = donor.best_distinct(1)[0];
  Chromosome good = donor.members()[d];
  Evaluation good_e = donor.evaluations()[d];
  good_e.objective = 0.5 * least;  // pretend it is better than anything here
  Evaluation awful = good_e;
  awful.objective = 1e308;
  const std::vector<Chromosome> in = {good, good, donor.members()[(d + 1) % 16]};
  const std::vector<Evaluation> in_e = {good_e, good_e, awful};
  EXPECT_EQ(island.receive(in, in_e, 3), 1);
  EXPECT_EQ(island.evaluations()[island.best_distinct(1)[0]].objective, good_e.objective);
  EXPECT_EQ(island.receive(in, in_e, 3), 0);  // already present
}

TEST(Island, CachedEvaluationsAreTheEvaluatorsOwn) {
  const BatchEvaluator evaluator(small_problem());
  GaParameters p;
  p.population = 30;
  Island island(evaluator, p, Rng(8));
  island.initialise(nullptr, false);
  for (int g = 0; g < 25; ++g) island.evolve(false);
  EXPECT_GT(island.cache_hits(), 0);
  EXPECT_EQ(island.evaluation_count() + island.cache_hits(), 30 * 26);
  for (std::size_t i = 0; i < island.members().size(); ++i) {
    const Evaluation fresh = evaluator.evaluate(island.members()[i]);
    EXPECT_EQ(fresh.objective, island.evaluations()[i].objective) << i;
    EXPECT_EQ(fresh.collisions, island.evaluations()[i].collisions) << i;
  }
}

TEST(Archipelago, SmallestCells) {
  for (int n : {2, 3}) {
    const Problem problem(generate_cell(n, 1, "facing"));
    const BatchEvaluator evaluator(problem);
    SearchSettings o = small_options();
    o.stopping.generations = 6;
    const SearchResult r = Archipelago(evaluator, o).run();
    EXPECT_TRUE(is_valid(r.best, n));
    EXPECT_EQ(r.best.n1(), n == 2 ? 1 : r.best.n1());
    EXPECT_DOUBLE_EQ(evaluator.evaluate(r.best).objective, r.best_evaluation.objective);
  }
}

TEST(Archipelago, SettingsThatFailValidationAreACallersBug) {
  // The one validation is ga::validate (tests/test_settings.cpp); the archipelago refuses what it
  // refuses, as a precondition.
  const BatchEvaluator evaluator(small_problem());
  SearchSettings o = small_options();
  o.ga.population = 1;
  try {
    Archipelago a(evaluator, o);
    ADD_FAILURE() << "no error for a population of 1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("search.population"), std::string::npos) << e.what();
  }
  o = small_options();
  o.migrants = 25;  // more than an island's 24 members, with migration on
  EXPECT_THROW(Archipelago(evaluator, o), std::invalid_argument);
  o.topology = Topology::none;
  EXPECT_NO_THROW(Archipelago(evaluator, o));  // no migration, no limit
  Chromosome wrong{{0, 1, 2}, {0, 0, 0}, {0}, {}};
  EXPECT_THROW(Archipelago(evaluator, small_options(), wrong), std::invalid_argument);
  EXPECT_EQ(resolve_threads(3), 3);
  EXPECT_GE(resolve_threads(0), 1);
}

}  // namespace
}  // namespace cellsched::ga
