// The island model on oneTBB: K islands evolve `migration_interval` generations in parallel on a
// task arena, meet at a barrier, then exchange migrants in a fixed order. Every island draws from
// its own stream of (seed, island index) and all merging happens in index order, so a seed gives
// the same result for every thread count (runs stopped by the clock or a signal excepted).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/history.hpp"
#include "cellsched/ga/island.hpp"
#include "cellsched/ga/local_search.hpp"
#include "cellsched/ga/ranks.hpp"
#include "cellsched/ga/settings.hpp"
#include "cellsched/ga/state.hpp"
#include "cellsched/ga/stopping.hpp"
#include "cellsched/ga/topology.hpp"

namespace cellsched::ga {

/// Threads a request stands for: itself, or all cores for 0.
int resolve_threads(int requested) noexcept;

/// What the progress callback sees after each epoch.
struct EpochReport {
  int generation = 0;                           ///< generations completed
  int generations = 0;                          ///< the generation budget
  const Evaluation* best = nullptr;             ///< best-ever evaluation
  const Chromosome* best_chromosome = nullptr;  ///< its chromosome
  std::int64_t evaluations = 0;
  std::int64_t cache_hits = 0;
  double elapsed_s = 0.0;
};

/// How a caller steers a run.
struct RunControl {
  /// When set, e.g. by a signal handler, the islands stop at their next generation boundary.
  const std::atomic<bool>* interrupt = nullptr;
  /// Called on the calling thread after the initial populations and after each epoch.
  std::function<void(const EpochReport&)> on_epoch;
  /// An island's best-ever that beats all passed before, on its thread, one call at a time.
  std::function<void(const Improvement&)> on_improvement;
  /// Asked after each migration with the run's elapsed seconds (resumed parts included).
  std::function<bool(double elapsed_s)> checkpoint_due;
  /// The whole state (restore() reads it) where checkpoint_due said so, and on `interrupt`.
  std::function<void(const state::Json& state)> on_checkpoint;
  /// Every generation's row as merged (a resumed run first passes its checkpoint's kept rows).
  std::function<void(const GenerationRecord&)> on_generation;
  /// The ranks the islands are spread over (null: this process runs them all). Every rank calls
  /// run() with the same settings and state and gets the same result; the callbacks above are
  /// called on every rank (the caller keeps files to rank 0).
  const Ranks* ranks = nullptr;
  /// Seconds a fresh run spent before this call (`solve`'s certification): counted in the
  /// elapsed time and against the time limit.
  double elapsed_before_s = 0.0;
};

/// The outcome of a run.
struct SearchResult {
  Chromosome best;  ///< best-ever chromosome
  Evaluation best_evaluation;
  int best_island = 0;      ///< island that found it
  int best_generation = 0;  ///< generation it was found in
  Status status = Status::completed;
  int generations = 0;           ///< generations completed by every island
  std::int64_t evaluations = 0;  ///< evaluator calls (cache misses)
  std::int64_t cache_hits = 0;
  int threads = 1;  ///< arena size used: the request, capped at the cores
  double wall_time_s = 0.0;
  std::vector<GenerationRecord> history;  ///< bounded (BoundedHistory)
  LocalSearchStats local_search;          ///< summed over the memetic islands (zero without any)
  int restarts = 0;                       ///< restarts on stagnation, all memetic islands
  int ranks = 1;                          ///< processes the islands ran on (RunControl::ranks)
  std::int64_t shared_bytes = 0;          ///< island digests all ranks sent after the epochs
  int exchanges = 0;                      ///< exchanges of island digests between the ranks
  std::int64_t state_bytes = 0;           ///< whole island states all ranks sent (checkpoints, end)
  int state_exchanges = 0;                ///< exchanges of whole island states
  double share_s = 0.0;                   ///< wall time this rank spent in both kinds
};

/// K islands of the paper's GA with migration.
class Archipelago {
 public:
  /// `options` must pass ga::validate; a given `seed` seeds every island's initial population.
  Archipelago(const BatchEvaluator& evaluator, const SearchSettings& options,
              std::optional<Chromosome> seed = std::nullopt);

  /// Continues a run's checkpoint state; problem and options must match (docs/model.md §9).
  void restore(const state::Json& j);

  /// Runs the search to its first stopping rule (from the restored state, if any).
  SearchResult run(const RunControl& control = {});

  const SearchSettings& options() const noexcept { return options_; }
  /// Everything that decides the result, exactly: the options but `threads`, the seed chromosome.
  state::Json settings() const;

 private:
  /// The search between two steps of run(): what a checkpoint holds and restore() reads back.
  struct Progress {
    std::vector<std::unique_ptr<Island>> islands;  ///< the islands, each at its own generation
    BoundedHistory history;                        ///< kept rows of 0…done
    GenerationStop stop;                           ///< the deterministic rules' progress
    int done = 0;                                  ///< generations merged into the history
    int epoch_end = 0;       ///< generation the islands evolve to before the next migration
    double elapsed_s = 0.0;  ///< wall time of the run so far (resumed parts included)
  };
  /// One call of run() (archipelago_run.cpp).
  class Run;

  /// Progress as the state RunControl::on_checkpoint receives.
  static state::Json save_progress(const Progress& p);

  const BatchEvaluator& evaluator_;
  SearchSettings options_;
  std::optional<Chromosome> seed_;
  std::unique_ptr<Progress> restored_;  ///< given to restore(), for the next run()
};

}  // namespace cellsched::ga
