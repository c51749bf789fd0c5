// What static obstacles cost the search (issue 14, docs/model.md §3a), on the same work: the
// distinct schedules the paper preset assesses at N = 18 in a cell with 10 primitive obstacles and
// the 1,344-triangle fixture mesh, evaluated in that cell and in the same cell without obstacles.
//
//   build/bench/bench_obstacles --benchmark_counters_tabular=true
//
// Fixture: `generate --points 18 --seed 3 --obstacles 10` (a table and 9 posts) plus
// configs/meshes/fixture.stl on the table (as scripts/obstacles_study.sh builds it). One island of
// the paper preset (150 members, 400 generations, seed `seed`) runs in the cell with obstacles;
// every member of every generation is written with its configuration genes resolved (encode ∘
// decode), so that it decodes to the same schedule in both cells, and the distinct ones are kept
// in the order the search first met them: the evaluations the search made (its cache answers the
// repeats). Members whose schedule differs between the two cells (a task that only obstacles make
// unreachable for a robot) are left out; `kept_%` says how many stay.
//
// BM_SearchMembers/obstacles:0|1 evaluates that list, from a new evaluator each iteration (so the
// obstacle memo starts cold, as in a search, and warms as the list goes on), on one thread.
// Compare members/s of obstacles:1 with obstacles:0 at the same seed: a ratio within one run.
// BM_ColdEvaluation evaluates one schedule (the run's best) with a new evaluator (nothing
// memoised); the evaluator's construction is not timed.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/island.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/cell_json.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"

#ifndef CELLSCHED_SOURCE_DIR
#error "CELLSCHED_SOURCE_DIR: the source tree (for configs/meshes/fixture.stl)"
#endif

namespace cellsched {
namespace {

constexpr int kGenerations = 400;

/// The study's cell with obstacles (`with`) and without (`without`).
std::pair<Cell, Cell> cells() {
  GenerateSpec spec;
  spec.obstacles = 10;
  nlohmann::json j = io::cell_to_json(generate_cell(18, 3, spec));
  nlohmann::json table;
  for (const nlohmann::json& o : j["obstacles"])
    if (o["name"] == "table") table = o;
  const nlohmann::json& xyz = table["pose"]["xyz"];
  const double top = xyz[2].get<double>() + table["box"]["size"][2].get<double>() / 2;
  j["obstacles"].push_back(
      {{"name", "fixture"},
       {"pose", {{"xyz", {xyz[0], xyz[1], top}}}},
       {"mesh",
        {{"file", std::string(CELLSCHED_SOURCE_DIR) + "/configs/meshes/fixture.stl"},
         {"scale", 0.0005}}}});
  nlohmann::json plain = j;
  plain.erase("obstacles");
  plain.erase("floor");
  return {io::parse_cell(j, "bench_obstacles"), io::parse_cell(plain, "bench_obstacles")};
}

using Key = std::tuple<std::vector<int>, std::vector<std::uint8_t>, std::vector<std::uint8_t>>;

bool same_visits(const Schedule& a, const Schedule& b) {
  if (a.tours.size() != b.tours.size()) return false;
  for (std::size_t r = 0; r < a.tours.size(); ++r) {
    const std::vector<Visit>& x = a.tours[r].visits;
    const std::vector<Visit>& y = b.tours[r].visits;
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (x[i].task != y[i].task || x[i].config != y[i].config) return false;
  }
  return true;
}

struct Fixture {
  Problem with, without;
  std::vector<Chromosome> members;  ///< distinct, resolved, in the order first met
  std::int64_t assessed = 0;        ///< members of every generation, repeats included
  std::int64_t dropped = 0;         ///< distinct members whose schedule differs without obstacles
  Chromosome best;

  Fixture(std::pair<Cell, Cell> c, int seed) : with(c.first), without(c.second) {
    const BatchEvaluator evaluator(with);
    ga::Island island(evaluator, ga::GaParameters{}, ga::Rng(static_cast<std::uint64_t>(seed)));
    island.initialise(nullptr, false);
    std::set<Key> seen;
    for (int g = 0;; ++g) {
      for (const Chromosome& m : island.members()) take(m, seen);
      if (g == kGenerations) break;
      island.evolve(false);
    }
    best = encode(with, decode(with, island.best().chromosome));
  }

  void take(const Chromosome& m, std::set<Key>& seen) {
    ++assessed;
    const Chromosome r = encode(with, decode(with, m));
    if (!seen.insert(Key{r.seq, r.cfg, r.split}).second) return;
    if (!same_visits(decode(with, r), decode(without, r))) {
      ++dropped;
      return;
    }
    members.push_back(r);
  }
};

const Fixture& fixture(int seed) {
  static std::map<int, std::unique_ptr<Fixture>> made;
  std::unique_ptr<Fixture>& f = made[seed];
  if (!f) f = std::make_unique<Fixture>(cells(), seed);
  return *f;
}

/// Args: seed of the paper run, obstacles (0: the cell without them, 1: with).
void BM_SearchMembers(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const Problem& problem = state.range(1) == 1 ? f.with : f.without;
  std::int64_t collisions = 0, obstacle_collisions = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto evaluator = std::make_unique<BatchEvaluator>(problem);
    collisions = obstacle_collisions = 0;
    state.ResumeTiming();
    for (const Chromosome& m : f.members) {
      const Evaluation e = evaluator->evaluate(m);
      collisions += e.collisions;
      obstacle_collisions += e.obstacle_collisions;
    }
    state.PauseTiming();
    evaluator.reset();
    state.ResumeTiming();
  }
  const double n = static_cast<double>(f.members.size());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(f.members.size()));
  state.counters["members"] = n;
  state.counters["kept_%"] = 100.0 * n / (n + static_cast<double>(f.dropped));
  state.counters["assessed"] = static_cast<double>(f.assessed);
  state.counters["n_coll"] = static_cast<double>(collisions) / n;
  state.counters["n_obst"] = static_cast<double>(obstacle_collisions) / n;
}
BENCHMARK(BM_SearchMembers)
    ->ArgNames({"seed", "obstacles"})
    ->ArgsProduct({{1, 2, 3}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

/// Args: obstacles (0, 1). One evaluation of the seed-1 run's best with nothing memoised.
void BM_ColdEvaluation(benchmark::State& state) {
  const Fixture& f = fixture(1);
  const Problem& problem = state.range(0) == 1 ? f.with : f.without;
  for (auto _ : state) {
    state.PauseTiming();
    auto evaluator = std::make_unique<BatchEvaluator>(problem);
    state.ResumeTiming();
    benchmark::DoNotOptimize(evaluator->evaluate(f.best).objective);
    state.PauseTiming();
    evaluator.reset();
    state.ResumeTiming();
  }
}
BENCHMARK(BM_ColdEvaluation)->ArgNames({"obstacles"})->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cellsched

BENCHMARK_MAIN();
