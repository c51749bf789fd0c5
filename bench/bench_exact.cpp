// `exact`'s enumeration (MODEL.md §7) with the cell's own collision count, which stops once more
// contacts could not make a schedule the best, against the same count given from outside, which
// is always complete. Both give the same schedule and counters (tests/test_exact.cpp); the ratio
// of their times is the gain of counting only as far as it matters.
//
//   build/bench/bench_exact --benchmark_counters_tabular=true
//
// Times are wall time of whole solves on 2 threads (the tables included); compare the two rows of
// one cell within one run.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>

#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/solvers/exact.hpp"

namespace cellsched {
namespace {

/// Cells by index: generated N = 14 cells whose T* schedule collides.
const char* const kLayouts[] = {"mixed", "side-by-side", "mixed"};
constexpr std::uint64_t kSeeds[] = {2, 3, 1};

const Problem& cell(int i) {
  static std::map<int, std::unique_ptr<Problem>> cache;
  auto& p = cache[i];
  if (!p) p = std::make_unique<Problem>(generate_cell(14, kSeeds[i], kLayouts[i]));
  return *p;
}

void run(benchmark::State& state, bool capped) {
  const Problem& problem = cell(static_cast<int>(state.range(0)));
  const BatchEvaluator evaluator(problem);
  exact::Options o;
  o.budget_s = 0;
  o.threads = 2;
  if (!capped)
    o.collisions = [&](const Schedule& s) {
      const Evaluation e = evaluator.evaluate(s);
      return e.collisions + e.obstacle_collisions;
    };
  std::uint64_t checked = 0;
  bool certified = true;
  for (auto _ : state) {
    const exact::Result r = exact::solve(problem, o);
    checked = r.schedules_checked;
    certified = certified && r.certified;
  }
  state.counters["schedules"] = static_cast<double>(checked);
  state.counters["certified"] = certified ? 1 : 0;
  state.SetLabel(std::string(kLayouts[state.range(0)]) + " N=14 seed " +
                 std::to_string(kSeeds[state.range(0)]));
}

void BM_ExactCappedCount(benchmark::State& state) { run(state, true); }
void BM_ExactFullCount(benchmark::State& state) { run(state, false); }

BENCHMARK(BM_ExactCappedCount)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ExactFullCount)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace cellsched

BENCHMARK_MAIN();
