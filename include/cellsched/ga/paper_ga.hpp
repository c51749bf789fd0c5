// The paper's GA (MODEL.md §6) as an island's breeding strategy: roulette selection, crossover and
// mutation of §6, the children replacing the population, evaluated through the island's cache.
#pragma once

#include <cstdint>
#include <vector>

#include "cellsched/ga/operators.hpp"
#include "cellsched/ga/strategy.hpp"

namespace cellsched::ga {

/// The paper preset's breeding.
class PaperGa final : public BreedingStrategy {
 public:
  /// For islands of these parameters over N tasks.
  PaperGa(const GaParameters& parameters, int n_tasks);

  /// Evaluates the drawn members through the cache.
  void initialise(Island& island, bool parallel) override;
  /// Per pair j of children: two roulette spins, crossover and mutation from Rng::keyed.
  void evolve(Island& island, bool parallel) override;

  /// All zero: the paper GA has no local search.
  StrategyStats stats() const noexcept override { return {}; }
  /// The all-zero block of format 1.
  state::Json save_state() const override;
  /// Accepts only that all-zero block.
  void restore_state(const state::Reader& r, int generation) override;

 private:
  GaParameters parameters_;
  double inversion_p_ = 0.0;
  std::vector<Chromosome> children_;
  std::vector<Evaluation> child_evaluations_;
  std::vector<Island::CacheKey> keys_;  ///< of the children, made where they are bred
  std::vector<double> objectives_;
  RouletteWheel wheel_;
};

}  // namespace cellsched::ga
