// Throughput of the island model (evaluations per second) for 1, 2, 4, 8 islands on 1 and 2
// threads, and a full paper-preset run (150 × 400) on a generated N = 18 facing cell.
//
//   build/bench/bench_archipelago --benchmark_counters_tabular=true
//
// Counters: `evals/s` evaluator calls per second, `members/s` members assessed per second (cache
// hits included), `cache_hit_%`. Parallel efficiency at 2 threads = members/s on 2 threads over
// twice members/s on 1 thread for the same islands; both runs do identical work (determinism).
#include <cstdint>

#include <benchmark/benchmark.h>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/problem.hpp"

namespace {

using namespace cellsched;

const Problem& cell_of(int n) {
  static const Problem p12(generate_cell(12, 1, "facing"));
  static const Problem p18(generate_cell(18, 1, "facing"));
  return n == 12 ? p12 : p18;
}

void set_counters(benchmark::State& state, std::int64_t evaluations, std::int64_t hits) {
  const double members = static_cast<double>(evaluations + hits);
  state.counters["evals/s"] =
      benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate);
  state.counters["members/s"] = benchmark::Counter(members, benchmark::Counter::kIsRate);
  state.counters["cache_hit_%"] = members > 0 ? 100.0 * static_cast<double>(hits) / members : 0.0;
}

/// Args: islands, threads. N = 12, 150 members per island, 20 generations from random starts
/// (few cache hits: this measures evaluation throughput), ring migration every 10.
void BM_ArchipelagoThroughput(benchmark::State& state) {
  const BatchEvaluator evaluator(cell_of(12));
  ga::SearchSettings o;
  o.islands = static_cast<int>(state.range(0));
  o.threads = static_cast<int>(state.range(1));
  o.stopping.generations = 20;
  std::int64_t evaluations = 0, hits = 0;
  for (auto _ : state) {
    ga::Archipelago archipelago(evaluator, o);
    const ga::SearchResult r = archipelago.run();
    evaluations += r.evaluations;
    hits += r.cache_hits;
    benchmark::DoNotOptimize(r.best_evaluation.objective);
  }
  set_counters(state, evaluations, hits);
  state.counters["threads_used"] = static_cast<double>(ga::resolve_threads(o.threads));
}
BENCHMARK(BM_ArchipelagoThroughput)
    ->ArgNames({"islands", "threads"})
    ->ArgsProduct({{1, 2, 4, 8}, {1, 2}})
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

/// The paper preset exactly (one island, 150 members, 400 generations) on a generated N = 18
/// facing cell, one thread: wall time of the whole run and its rates, cache included.
void BM_PaperPresetN18OneThread(benchmark::State& state) {
  const BatchEvaluator evaluator(cell_of(18));
  ga::SearchSettings o;  // the paper's values
  o.threads = 1;
  std::int64_t evaluations = 0, hits = 0;
  double best = 0;
  for (auto _ : state) {
    ga::Archipelago archipelago(evaluator, o);
    const ga::SearchResult r = archipelago.run();
    evaluations += r.evaluations;
    hits += r.cache_hits;
    best = r.best_evaluation.objective;
  }
  set_counters(state, evaluations, hits);
  state.counters["best_E"] = best;
}
BENCHMARK(BM_PaperPresetN18OneThread)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
