// Moves evaluated per second by the memetic local search's O(1) screening (one thread), per move
// type, on random tours of generated `facing` cells; plus whole improve() calls (screening, full
// evaluations with collisions of the surviving candidates, configuration choice) per second.
//
//   build/bench/bench_local_search --benchmark_counters_tabular=true
//
// Rates are per CPU second of the benchmark thread (items_per_second), so that other load on a
// shared machine distorts them less.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/local_search.hpp"
#include "cellsched/ga/operators.hpp"
#include "cellsched/generate.hpp"

namespace cellsched {
namespace {

constexpr int kTours = 64;  ///< random tours per robot and size
constexpr std::uint64_t kCellSeed = 1;

struct Fixture {
  Problem problem;
  std::vector<std::vector<int>> tours;  ///< robot 0 tours of valid nodes over every task
  explicit Fixture(int n) : problem(generate_cell(n, kCellSeed, "facing")) {
    std::mt19937_64 rng(7 + n);
    const RobotTables& t = problem.robot(0);
    for (int k = 0; k < kTours; ++k) {
      std::vector<int> tasks(n);
      for (int i = 0; i < n; ++i) tasks[i] = i;
      std::shuffle(tasks.begin(), tasks.end(), rng);
      std::vector<int> nodes;
      for (int p : tasks) {
        for (int c = 0; c < kConfigs; ++c)
          if (t.valid[t.node(p, c)]) {
            nodes.push_back(t.node(p, c));
            break;
          }
      }
      tours.push_back(std::move(nodes));
    }
  }
};

const Fixture& fixture(int n) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& f = cache[n];
  if (!f) f = std::make_unique<Fixture>(n);
  return *f;
}

void BM_TwoOpt(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const RobotTables& t = f.problem.robot(0);
  std::int64_t moves = 0;
  double sink = 0;
  for (auto _ : state) {
    for (const auto& tour : f.tours) {
      const int m = static_cast<int>(tour.size());
      for (int i = 0; i + 1 < m; ++i)
        for (int j = i + 1; j < m; ++j) sink += ga::two_opt_delta(t, tour, i, j);
      moves += static_cast<std::int64_t>(m) * (m - 1) / 2;
    }
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(moves);
}

void BM_OrOpt(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const RobotTables& t = f.problem.robot(0);
  std::int64_t moves = 0;
  double sink = 0;
  for (auto _ : state) {
    for (const auto& tour : f.tours) {
      const int m = static_cast<int>(tour.size());
      for (int len = 1; len <= 3; ++len)
        for (int i = 0; i + len <= m; ++i)
          for (int q = 0; q < m - len - 1; ++q) {
            sink += ga::or_opt_delta(t, tour, i, len, q, false);
            ++moves;
          }
    }
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(moves);
}

/// Relocate: removal from robot 0's tour plus insertion into robot 1's (a copy of another tour,
/// mapped to robot 1's first valid configurations), for every visit, place and configuration.
void BM_Relocate(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const RobotTables& ta = f.problem.robot(0);
  const RobotTables& tb = f.problem.robot(1);
  std::int64_t moves = 0;
  double sink = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k + 1 < f.tours.size(); k += 2) {
      const auto& a = f.tours[k];
      const std::vector<int>& b = f.tours[k + 1];  // node indices of robot 0; used as τ_1 lookups
      const int ma = static_cast<int>(a.size()) / 2, mb = static_cast<int>(b.size()) / 2;
      const std::span<const int> na(a.data(), static_cast<std::size_t>(ma));
      const std::span<const int> nb(b.data() + mb, static_cast<std::size_t>(mb));
      for (int i = 0; i < ma; ++i) {
        const int task = a[i] / kConfigs;
        const double da = ga::removal_delta(ta, na, i);
        for (int l = 0; l < kConfigs; ++l) {
          if (!tb.valid[tb.node(task, l)]) continue;
          for (int j = 0; j < mb; ++j) {
            sink += da + ga::insertion_delta(tb, nb, j, tb.node(task, l));
            ++moves;
          }
        }
      }
    }
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(moves);
}

/// Swap between the robots: both replacements, each in the best configuration.
void BM_Swap(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const RobotTables& ta = f.problem.robot(0);
  const RobotTables& tb = f.problem.robot(1);
  std::int64_t moves = 0;
  double sink = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k + 1 < f.tours.size(); k += 2) {
      const auto& a = f.tours[k];
      const int m = static_cast<int>(a.size()) / 2;
      const std::span<const int> na(a.data(), static_cast<std::size_t>(m));
      const std::span<const int> nb(a.data() + m, static_cast<std::size_t>(m));
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
          const int p = na[i] / kConfigs, q = nb[j] / kConfigs;
          double best0 = 1e300, best1 = 1e300;
          for (int l = 0; l < kConfigs; ++l) {
            if (ta.valid[ta.node(q, l)])
              best0 = std::min(best0, ga::replacement_delta(ta, na, i, ta.node(q, l)));
            if (tb.valid[tb.node(p, l)])
              best1 = std::min(best1, ga::replacement_delta(tb, nb, j, tb.node(p, l)));
          }
          sink += best0 + best1;
          ++moves;
        }
    }
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(moves);
}

/// Whole local searches from random chromosomes, with collisions (the cell's setting).
void BM_Improve(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Fixture& f = fixture(n);
  const BatchEvaluator evaluator(f.problem);
  ga::LocalSearch search(evaluator);
  ga::Rng rng(3);
  ga::LocalSearchStats stats;
  std::int64_t calls = 0;
  for (auto _ : state) {
    Chromosome c;
    ga::randomise(c, n, rng);
    benchmark::DoNotOptimize(search.improve(c, 20 + 4 * n, &stats));
    ++calls;
  }
  state.SetItemsProcessed(calls);
  state.counters["screened_per_call"] =
      static_cast<double>(stats.screened) / static_cast<double>(calls);
  state.counters["checks_per_call"] =
      static_cast<double>(stats.checked) / static_cast<double>(calls);
  state.counters["screened_per_s"] =
      benchmark::Counter(static_cast<double>(stats.screened), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_TwoOpt)->Arg(12)->Arg(18);
BENCHMARK(BM_OrOpt)->Arg(12)->Arg(18);
BENCHMARK(BM_Relocate)->Arg(12)->Arg(18);
BENCHMARK(BM_Swap)->Arg(12)->Arg(18);
BENCHMARK(BM_Improve)->Arg(12)->Arg(18)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cellsched

BENCHMARK_MAIN();
