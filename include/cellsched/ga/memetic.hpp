// The memetic preset (MODEL.md §6a) as an island's breeding strategy: tournament parents, the
// paper's crossover and mutation, local search on every child (local_search.hpp), survivors from
// parents ∪ children by duplicate removal and biased fitness (E and diversity), restarts on
// stagnation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cellsched/ga/local_search.hpp"
#include "cellsched/ga/strategy.hpp"

namespace cellsched::ga {

/// Fixed settings of the memetic preset (population, rates and budget come from GaParameters).
struct MemeticSettings {
  int tournament = 2;       ///< parents picked by binary tournament on (E, t_1 + t_2)
  int elite = 4;            ///< best members the survivor selection and restarts keep
  int close = 5;            ///< nearest members in a member's diversity contribution
  int restart_after = 30;   ///< generations without a best-ever improvement before a restart
  int ruin_after = 10;      ///< large cells: … before the last quarter of children are ruined elites
  int checks_per_task = 4;  ///< full evaluations one local search may spend, per task …
  int checks_base = 20;     ///< … plus this many
};

/// The memetic preset's mutable state besides the population (kept for checkpoints).
struct MemeticState {
  int last_improvement = 0;       ///< generation of the last best-ever improvement (or restart)
  int restarts = 0;               ///< restarts on stagnation so far
  LocalSearchStats local_search;  ///< counters over every local search of this island
};

/// Broken-pairs distance (diversity): share of tasks whose robot or tour neighbours differ.
double broken_pairs_distance(const Chromosome& a, const Chromosome& b);

/// The memetic preset's breeding.
class Memetic final : public BreedingStrategy {
 public:
  /// For islands of these parameters over N tasks.
  Memetic(const GaParameters& parameters, int n_tasks, const MemeticSettings& settings = {});

  /// Local search on every drawn member; the counters start at zero.
  void initialise(Island& island, bool parallel) override;
  /// P children from tournament parents by Rng::keyed, local search, survivors, maybe a restart.
  void evolve(Island& island, bool parallel) override;

  /// The local search counters and restarts so far.
  StrategyStats stats() const noexcept override;
  /// MemeticState as {"last_improvement", "restarts", "screened", "checked", …}.
  state::Json save_state() const override;
  /// Reads that block; last_improvement at most `generation`.
  void restore_state(const state::Reader& r, int generation) override;

  /// The fixed settings.
  const MemeticSettings& settings() const noexcept { return settings_; }
  /// The mutable state.
  const MemeticState& memetic_state() const noexcept { return state_; }

 private:
  /// Local search on members[lo…hi) into out and child_stats_, counting its checks on the island.
  void improve(Island& island, std::span<Chromosome> members, std::span<Evaluation> out,
               std::size_t lo, std::size_t hi, bool parallel);
  /// Large cells: the children whose E beats the elite-th best member's searched again, deep
  /// (LocalSearch::improve's `deep`), with a budget of their own.
  void deepen_promising(Island& island, bool parallel);
  /// Generations the island (about to breed generation()+1) has gone without a best-ever
  /// improvement, counted from the later of it and the last restart.
  int stagnation(const Island& island) const;
  /// Children by tournament, crossover and mutation; the last quarter ruined and recreated elites
  /// (small cells always, large cells after ruin_after generations of stagnation).
  void breed(Island& island, bool parallel);
  /// Survivors of the island's members ∪ children_ into the island.
  void select_survivors(Island& island);
  /// All but the elite drawn anew and locally searched, as of generation `generation`.
  void restart(Island& island, int generation, bool parallel);
  /// `elite` decoded, 2 … max(2, N/4) tasks (drawn) ruined and recreated, encoded.
  Chromosome ruined(const BatchEvaluator& evaluator, const Chromosome& elite, Rng& rng) const;
  /// A binary-tournament winner's index.
  int tournament(std::span<const Evaluation> evaluations, Rng& rng) const;

  GaParameters parameters_;
  MemeticSettings settings_;
  int n_tasks_ = 0;
  double inversion_p_ = 0.0;
  int max_checks_ = 0;  ///< full evaluations per local search
  MemeticState state_;
  std::vector<Chromosome> children_;
  std::vector<Evaluation> child_evaluations_;
  std::vector<LocalSearchStats> child_stats_;
};

}  // namespace cellsched::ga
