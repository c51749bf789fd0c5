// Evaluations per second of `wait` mode against `penalty` mode (MODEL.md §3b) on the same random
// N-task chromosomes of a generated facing cell with dwells: arg 0 is the mode (0 penalty,
// 1 wait), arg 1 the sample (0 random chromosomes, 1 only those collision-free when free-running,
// as a converged population mostly is).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"

namespace cellsched {
namespace {

constexpr int kBatch = 1024;

struct Fixture {
  Problem penalty, wait;
  std::vector<Chromosome> random, free;
  static Cell cell(int n, Coordination mode) {
    Cell c = generate_cell(n, 1, "facing");
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> dwell(0.0, 0.6);
    for (Task& t : c.tasks) t.dwell = rng() % 2 ? dwell(rng) : 0.0;
    c.coordination = mode;
    return c;
  }
  explicit Fixture(int n)
      : penalty(cell(n, Coordination::penalty)), wait(cell(n, Coordination::wait)) {
    std::mt19937_64 rng(1000 + n);
    std::uniform_int_distribution<int> gene(0, 7), bit(0, 1);
    const BatchEvaluator eval(penalty);
    // Free-running collision-free chromosomes are rare: at most 300,000 draws.
    for (int draw = 0; draw < 300000 && (random.size() < kBatch || free.size() < kBatch / 8);
         ++draw) {
      Chromosome c;
      for (int i = 0; i < n; ++i) c.seq.push_back(i);
      std::shuffle(c.seq.begin(), c.seq.end(), rng);
      for (int i = 0; i < n; ++i) c.cfg.push_back(static_cast<std::uint8_t>(gene(rng)));
      for (int i = 0; i < n - 2; ++i) c.split.push_back(static_cast<std::uint8_t>(bit(rng)));
      if (free.size() < kBatch / 8 && eval.evaluate(c).collisions == 0) free.push_back(c);
      if (random.size() < kBatch) random.push_back(std::move(c));
    }
  }
};

const Fixture& fixture(int n) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& f = cache[n];
  if (!f) f = std::make_unique<Fixture>(n);
  return *f;
}

void BM_Coordination(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const bool wait = state.range(1) == 1;
  const std::vector<Chromosome>& sample = state.range(2) == 1 ? f.free : f.random;
  if (sample.empty()) {
    state.SkipWithError("no collision-free chromosome drawn");
    return;
  }
  const BatchEvaluator eval(wait ? f.wait : f.penalty);
  std::vector<Evaluation> results(sample.size());
  for (auto _ : state) {
    eval.evaluate(sample, results);
    benchmark::DoNotOptimize(results.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sample.size()));
  double coll = 0, cycle = 0;
  for (const Evaluation& e : results) {
    coll += e.collisions;
    cycle += e.cycle_time;
  }
  state.counters["collisions"] = coll / static_cast<double>(results.size());
  state.counters["T_s"] = cycle / static_cast<double>(results.size());
}

BENCHMARK(BM_Coordination)->ArgNames({"N", "wait", "free"})->ArgsProduct({{18}, {0, 1}, {0, 1}});

}  // namespace
}  // namespace cellsched

BENCHMARK_MAIN();
