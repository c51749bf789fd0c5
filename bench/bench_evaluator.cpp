// Evaluations per second of the BatchEvaluator (one thread) on generated `facing` cells with random
// chromosomes: cycle time only, with collisions, robot-gene chromosomes on `line` cells of M
// robots, and the dense oracle (1 ms sampling) over the same chromosomes, whose benchmark also
// reports the fast check's speed-up measured in the same run.
//
//   build/bench/bench_evaluator --benchmark_counters_tabular=true
//
// Rates are per CPU second of the benchmark thread (Google Benchmark's items_per_second uses CPU
// time too), so that other load on a shared machine distorts them less.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <map>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "cellsched/collision.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/timeline.hpp"

namespace cellsched {
namespace {

constexpr int kBatch = 1024;          ///< chromosomes per evaluate(span) call
constexpr int kOracleSchedules = 96;  ///< chromosomes the dense oracle evaluates
constexpr double kOracleDt = 1e-3;    ///< oracle sampling step (s)
constexpr std::uint64_t kCellSeed = 1;

struct Fixture {
  Problem problem;
  std::vector<Chromosome> chromosomes;
  explicit Fixture(int n) : problem(generate_cell(n, kCellSeed, "facing")) {
    std::mt19937_64 rng(1000 + n);
    std::uniform_int_distribution<int> gene(0, 7), bit(0, 1);
    for (int k = 0; k < kBatch; ++k) {
      Chromosome c;
      for (int i = 0; i < n; ++i) c.seq.push_back(i);
      std::shuffle(c.seq.begin(), c.seq.end(), rng);
      for (int i = 0; i < n; ++i) c.cfg.push_back(static_cast<std::uint8_t>(gene(rng)));
      for (int i = 0; i < n - 2; ++i) c.split.push_back(static_cast<std::uint8_t>(bit(rng)));
      chromosomes.push_back(std::move(c));
    }
  }
};

const Fixture& fixture(int n) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& f = cache[n];
  if (!f) f = std::make_unique<Fixture>(n);
  return *f;
}

void run_batch(benchmark::State& state, bool collisions) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const BatchEvaluator eval(f.problem, collisions);
  std::vector<Evaluation> results(f.chromosomes.size());
  for (auto _ : state) {
    eval.evaluate(f.chromosomes, results);
    benchmark::DoNotOptimize(results.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(f.chromosomes.size()));
  double coll = 0, cycle = 0;
  for (const Evaluation& e : results) {
    coll += e.collisions;
    cycle += e.cycle_time;
  }
  state.counters["collisions"] = coll / static_cast<double>(results.size());
  state.counters["T_s"] = cycle / static_cast<double>(results.size());
}

void BM_CycleTimeOnly(benchmark::State& state) { run_batch(state, false); }
void BM_WithCollisions(benchmark::State& state) { run_batch(state, true); }

/// CPU time of this thread (s): unlike wall time, it does not count other processes' turns on a
/// shared machine.
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BM_DenseOracle1ms(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const std::vector<Chromosome> subset(f.chromosomes.begin(),
                                       f.chromosomes.begin() + kOracleSchedules);
  std::vector<Schedule> schedules;
  schedules.reserve(subset.size());
  for (const Chromosome& c : subset) schedules.push_back(decode(f.problem, c));
  int oracle_collisions = 0;
  const double start = thread_seconds();
  for (auto _ : state) {
    oracle_collisions = 0;
    for (const Schedule& s : schedules)
      oracle_collisions += count_collisions_dense(f.problem, s, kOracleDt, 0.0);
    benchmark::DoNotOptimize(oracle_collisions);
  }
  const double oracle_s = thread_seconds() - start;
  state.SetItemsProcessed(state.iterations() * kOracleSchedules);

  // The fast check over the same chromosomes, timed here so both figures come from one run.
  const BatchEvaluator eval(f.problem, true);
  std::vector<Evaluation> results(subset.size());
  int fast_collisions = 0;
  long fast_evals = 0;
  const double t0 = thread_seconds();
  double fast_s = 0;
  do {
    eval.evaluate(subset, results);
    fast_evals += static_cast<long>(subset.size());
    fast_s = thread_seconds() - t0;
  } while (fast_s < 0.5);
  for (const Evaluation& e : results) fast_collisions += e.collisions;

  const double fast_rate = static_cast<double>(fast_evals) / fast_s;
  const double oracle_rate = static_cast<double>(state.iterations() * kOracleSchedules) / oracle_s;
  state.counters["fast_evals_per_s"] = fast_rate;
  state.counters["oracle_evals_per_s"] = oracle_rate;
  state.counters["speedup"] = fast_rate / oracle_rate;
  state.counters["collisions_fast"] = fast_collisions;
  state.counters["collisions_oracle"] = oracle_collisions;
}

/// The collision check alone at each instruction-set level (0 baseline SSE2, 1 AVX2, 2 AVX-512),
/// on the decoded schedules of the batch: how much each level of the kernels brings.
void BM_CollisionCheckLevel(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const auto level = static_cast<SimdLevel>(state.range(1));
  if (static_cast<int>(level) > static_cast<int>(best_simd_level())) {
    state.SkipWithError("this CPU lacks the instruction-set level");
    return;
  }
  const CollisionChecker checker(f.problem, level);
  std::vector<std::vector<Timeline>> timelines;
  timelines.reserve(f.chromosomes.size());
  for (const Chromosome& c : f.chromosomes)
    timelines.push_back(build_timelines(f.problem, decode(f.problem, c)));
  long collisions = 0;
  for (auto _ : state) {
    collisions = 0;
    for (const auto& tl : timelines) collisions += checker.count(0, tl[0], 1, tl[1]);
    benchmark::DoNotOptimize(collisions);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(timelines.size()));
  state.counters["collisions"] =
      static_cast<double>(collisions) / static_cast<double>(timelines.size());
}

/// Robot-gene chromosomes (MODEL.md §5) on a generated `line` cell of M robots and N tasks, with
/// collisions over every robot pair: args N, M.
void BM_ManyRobotsLine(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  static std::map<std::pair<int, int>, std::unique_ptr<Problem>> problems;
  auto& problem = problems[{n, m}];
  if (!problem)
    problem = std::make_unique<Problem>(generate_cell(n, kCellSeed, GenerateSpec{"line", m, 0.0}));
  std::mt19937_64 rng(2000 + n);
  std::uniform_int_distribution<int> gene(0, 7), robot(0, m - 1);
  std::vector<Chromosome> chromosomes(kBatch);
  for (Chromosome& c : chromosomes) {
    for (int i = 0; i < n; ++i) c.seq.push_back(i);
    std::shuffle(c.seq.begin(), c.seq.end(), rng);
    for (int i = 0; i < n; ++i) c.cfg.push_back(static_cast<std::uint8_t>(gene(rng)));
    for (int i = 0; i < n; ++i) c.split.push_back(static_cast<std::uint8_t>(robot(rng)));
  }
  const BatchEvaluator eval(*problem, true);
  std::vector<Evaluation> results(chromosomes.size());
  for (auto _ : state) {
    eval.evaluate(chromosomes, results);
    benchmark::DoNotOptimize(results.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(chromosomes.size()));
  double coll = 0;
  for (const Evaluation& e : results) coll += e.collisions;
  state.counters["collisions"] = coll / static_cast<double>(results.size());
}

BENCHMARK(BM_CycleTimeOnly)->Arg(8)->Arg(12)->Arg(18);
BENCHMARK(BM_ManyRobotsLine)->Args({40, 4})->Args({40, 8})->Args({18, 3});
BENCHMARK(BM_WithCollisions)->Arg(8)->Arg(12)->Arg(18);
BENCHMARK(BM_CollisionCheckLevel)->ArgsProduct({{18}, {0, 1, 2}});
BENCHMARK(BM_DenseOracle1ms)
    ->Arg(8)
    ->Arg(12)
    ->Arg(18)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace cellsched

BENCHMARK_MAIN();
