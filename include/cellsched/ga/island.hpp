// One population of the island model (MODEL.md §6) with its own random stream, evaluation cache,
// records (best-ever improvements, per-generation log) and migration; the breeding itself is a
// BreedingStrategy (strategy.hpp). An island is used by one thread at a time; its batch evaluation
// may fan out over the calling task arena and stays deterministic.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/island_records.hpp"
#include "cellsched/ga/random.hpp"
#include "cellsched/ga/settings.hpp"
#include "cellsched/ga/state.hpp"

namespace cellsched::ga {

class BreedingStrategy;

/// One population evolving by its preset's strategy.
class Island {
 public:
  /// Parameters must be valid (ga::validate); two robots and N ≥ 2 tasks.
  Island(const BatchEvaluator& evaluator, const GaParameters& parameters, Rng rng,
         Preset preset = Preset::paper);
  ~Island();
  Island(const Island&) = delete;
  Island& operator=(const Island&) = delete;

  /// Generation 0: round(seeding_fraction · P) copies of `seed` (when given), the rest random.
  void initialise(const Chromosome* seed, bool parallel);
  /// One generation by the strategy; `parallel` spreads its work over the current task arena.
  void evolve(bool parallel);

  /// Generations evolved since the initial population.
  int generation() const noexcept { return generation_; }
  /// Current members.
  std::span<const Chromosome> members() const noexcept { return population_; }
  /// Their evaluations.
  std::span<const Evaluation> evaluations() const noexcept { return evaluations_; }
  /// Best chromosome this island has evaluated (the first of equal objectives).
  const Improvement& best() const noexcept { return improvements_.back(); }
  /// Best-ever as of generation g (g ≥ the oldest kept improvement).
  const Improvement& best_at(int g) const noexcept;
  /// Drops improvements older than the best-ever as of generation g.
  void forget_improvements_before(int g);
  /// Per-generation statistics of generations up to `through` not yet taken; later ones stay.
  std::vector<IslandGeneration> take_log(int through);
  /// Per-generation statistics not yet taken, oldest first.
  const std::vector<IslandGeneration>& log() const noexcept { return log_; }
  /// Generation of the oldest improvement kept (see forget_improvements_before).
  int oldest_improvement() const noexcept { return improvements_.front().generation; }
  /// The improvements kept, oldest first.
  std::span<const Improvement> improvements() const noexcept { return improvements_; }
  /// Follows this island as it runs on another rank (docs/model.md §6b): its generation, and the
  /// log rows and improvements recorded there after this copy's generation, appended in order.
  void follow(int generation, std::span<const IslandGeneration> log,
              std::span<const Improvement> improvements);

  /// Evaluator calls so far (cache misses and local search checks).
  std::int64_t evaluation_count() const noexcept { return evaluations_done_; }
  /// Members taken from the cache so far.
  std::int64_t cache_hits() const noexcept { return cache_hits_; }

  /// Indices of the best `count` members with distinct schedules, best first (ties: lower index).
  std::vector<int> best_distinct(int count) const;
  /// Fair replacement: the best `limit` new distinct immigrants replace the worst, where better.
  int receive(std::span<const Chromosome> immigrants, std::span<const Evaluation> evaluations,
              int limit);

  /// The breeding strategy of this island's preset.
  const BreedingStrategy& strategy() const noexcept { return *strategy_; }
  /// The island's random stream (generation draws of the strategy).
  Rng& rng() noexcept { return rng_; }
  /// The parameters it was built with.
  const GaParameters& parameters() const noexcept { return parameters_; }
  /// The evaluator it was built with.
  const BatchEvaluator& evaluator() const noexcept { return evaluator_; }

  /// Every mutable member a later generation depends on, exactly (MODEL.md §9); not the cache.
  state::Json save_state() const;
  /// Replaces the state by one save_state wrote for these parameters; InputError changes nothing.
  void restore_state(const state::Reader& r);

  // For breeding strategies (strategy.hpp).

  /// Cache key of a chromosome (its decoded schedule) with its hash.
  struct CacheKey {
    std::string bytes;     ///< N1 and the decoded (task, configuration) visits
    std::size_t hash = 0;  ///< hash of `bytes`, computed where the key is made
    bool operator==(const CacheKey& o) const noexcept { return hash == o.hash && bytes == o.bytes; }
  };
  /// The schedule key bytes of c: equal exactly when two chromosomes decode to the same schedule.
  void make_key(const Chromosome& c, std::string& key) const;
  /// The cache key of c (any thread).
  void make_key(const Chromosome& c, CacheKey& key) const;
  /// Values of one split gene (split_shape: 2 for two robots, else M), for mutation.
  int split_values() const noexcept { return split_shape(n_robots_, n_tasks_).values; }
  int n_robots() const noexcept { return n_robots_; }
  /// Evaluates members (keys[i] of members[i]) through the cache into out, in index order.
  void evaluate(std::span<const Chromosome> members, std::span<const CacheKey> keys,
                std::span<Evaluation> out, bool parallel);
  /// Counts evaluator calls a strategy made itself (local search).
  void count_evaluations(std::int64_t n) noexcept { evaluations_done_ += n; }
  /// The members, to replace in place (size P).
  std::vector<Chromosome>& mutable_members() noexcept { return population_; }
  /// Their evaluations, to replace with them.
  std::vector<Evaluation>& mutable_evaluations() noexcept { return evaluations_; }

 private:
  void make_robot_key(const Chromosome& c, std::string& key) const;  ///< the M > 2 key
  void make_pair_key(const Chromosome& c, std::string& key) const;   ///< the two-robot key

  struct CacheKeyHash {
    std::size_t operator()(const CacheKey& k) const noexcept { return k.hash; }
  };

  void record();

  // State (save_state/restore_state cover each of these): rng_, generation_, population_,
  // evaluations_, evaluations_done_, cache_hits_, improvements_, log_ and the strategy's own.
  // A member added here must be added there too. Everything else is fixed by the constructor,
  // scratch or the cache.
  const BatchEvaluator& evaluator_;
  GaParameters parameters_;
  Rng rng_;
  int n_tasks_ = 0;
  int n_robots_ = 2;
  int generation_ = 0;
  std::unique_ptr<BreedingStrategy> strategy_;

  std::vector<Chromosome> population_;
  std::vector<Evaluation> evaluations_;

  std::unordered_map<CacheKey, Evaluation, CacheKeyHash> cache_;
  std::size_t cache_capacity_ = 0;
  std::vector<Evaluation*> slots_;
  std::vector<int> pending_;
  std::vector<Chromosome> batch_;
  std::vector<Evaluation> batch_results_;
  std::int64_t evaluations_done_ = 0;
  std::int64_t cache_hits_ = 0;

  std::vector<Improvement> improvements_;
  std::vector<IslandGeneration> log_;
};

}  // namespace cellsched::ga
