// How an island breeds (MODEL.md §6, §6a): the interface behind which the paper GA and the memetic
// preset sit. The island keeps population, cache, records and migration; a strategy keeps only
// its own buffers and counters. A new search is one more BreedingStrategy and one more preset.
#pragma once

#include <memory>

#include "cellsched/ga/island.hpp"
#include "cellsched/ga/local_search.hpp"
#include "cellsched/ga/state.hpp"

namespace cellsched::ga {

/// What a strategy adds to a run's result (zero where it has no local search).
struct StrategyStats {
  LocalSearchStats local_search;  ///< counters over every local search
  int restarts = 0;               ///< restarts on stagnation
};

/// The breeding of one island, called by it once per generation, one thread at a time.
class BreedingStrategy {
 public:
  virtual ~BreedingStrategy() = default;

  /// Evaluates the island's new generation 0 in place (its members are drawn, not evaluated).
  virtual void initialise(Island& island, bool parallel) = 0;
  /// Replaces the island's members and evaluations by generation island.generation() + 1.
  virtual void evolve(Island& island, bool parallel) = 0;

  /// Counters so far (for SearchResult).
  virtual StrategyStats stats() const noexcept = 0;
  /// The strategy's own mutable state, exactly (the island's "memetic" block, MODEL.md §9).
  virtual state::Json save_state() const = 0;
  /// Reads what save_state wrote on an island at `generation`; InputError changes nothing.
  virtual void restore_state(const state::Reader& r, int generation) = 0;
};

/// The strategy of a preset, for islands with these parameters on this evaluator's problem.
std::unique_ptr<BreedingStrategy> make_strategy(Preset preset, const BatchEvaluator& evaluator,
                                                const GaParameters& parameters);

}  // namespace cellsched::ga
