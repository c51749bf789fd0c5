// One population of the paper's GA (MODEL.md §6) with its own random stream, its evaluation cache
// and its best-ever chromosome. An island is used by one thread at a time; its batch evaluation may
// fan out over the calling task arena and stays deterministic.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/local_search.hpp"
#include "cellsched/ga/operators.hpp"
#include "cellsched/ga/random.hpp"
#include "cellsched/ga/settings.hpp"
#include "cellsched/ga/state.hpp"

namespace cellsched::ga {

/// The preset an island runs (ga/settings.hpp).
using IslandPreset = Preset;

/// Fixed settings of the memetic preset (population, rates and budget come from GaParameters).
struct MemeticSettings {
  int tournament = 2;            ///< parents picked by binary tournament on (E, t_1 + t_2)
  int elite = 4;                 ///< best members the survivor selection and restarts keep
  int close = 5;                 ///< nearest members in a member's diversity contribution
  int restart_after = 30;        ///< generations without a best-ever improvement before a restart
  int checks_per_task = 4;       ///< full evaluations one local search may spend, per task …
  int checks_base = 20;          ///< … plus this many
};

/// The memetic preset's mutable state besides the population (kept for checkpoints).
struct MemeticState {
  int last_improvement = 0;      ///< generation of the last best-ever improvement (or restart)
  int restarts = 0;              ///< restarts on stagnation so far
  LocalSearchStats local_search; ///< counters over every local search of this island
};

/// Statistics of one island's population after one generation.
struct IslandGeneration {
  int generation = 0;            ///< 0 = initial population
  double best = 0.0;             ///< least E in the population
  double mean = 0.0;             ///< mean E of the population
  std::int64_t evaluations = 0;  ///< evaluator calls so far (cache misses)
  std::int64_t cache_hits = 0;   ///< members taken from the cache so far
};

/// A strict improvement of an island's best-ever chromosome.
struct Improvement {
  int generation = 0;
  Chromosome chromosome;
  Evaluation evaluation;
};

/// Broken-pairs distance of two chromosomes (memetic diversity): the share of tasks whose robot
/// differs or whose successor in a's tour is neither neighbour in b's (0: same tours, up to
/// direction and start).
double broken_pairs_distance(const Chromosome& a, const Chromosome& b);

/// One population evolving by the paper's operators.
class Island {
 public:
  /// Validates the parameters (std::invalid_argument naming the field). The problem must have two
  /// robots and N ≥ 2 tasks.
  Island(const BatchEvaluator& evaluator, const GaParameters& parameters, Rng rng,
         IslandPreset preset = IslandPreset::paper);

  /// Generation 0: round(seeding_fraction · P) copies of `seed` (when given), the rest random;
  /// evaluates it. `parallel` fans the batch out over the current task arena.
  void initialise(const Chromosome* seed, bool parallel);
  /// One generation: for each pair j of children, two roulette spins, crossover with the
  /// crossover rate and mutation, drawn from Rng::keyed(generation draw, j) so that pairs can be
  /// bred on any thread; an odd last child is a mutated copy of one spin. Then evaluation; the
  /// children replace the population. `parallel` spreads breeding and evaluation over the arena.
  void evolve(bool parallel);

  /// Generations evolved since the initial population.
  int generation() const noexcept { return generation_; }
  /// Current members and their evaluations.
  std::span<const Chromosome> members() const noexcept { return population_; }
  std::span<const Evaluation> evaluations() const noexcept { return evaluations_; }
  /// Best chromosome this island has evaluated (the first of equal objectives).
  const Improvement& best() const noexcept { return improvements_.back(); }
  /// Best-ever as of generation g (g ≥ the oldest kept improvement).
  const Improvement& best_at(int g) const noexcept;
  /// Drops improvements older than the best-ever as of generation g.
  void forget_improvements_before(int g);
  /// Per-generation statistics of generations up to `through` not yet taken; later ones stay.
  std::vector<IslandGeneration> take_log(int through);
  /// Generation of the oldest improvement kept (see forget_improvements_before).
  int oldest_improvement() const noexcept { return improvements_.front().generation; }

  std::int64_t evaluation_count() const noexcept { return evaluations_done_; }
  std::int64_t cache_hits() const noexcept { return cache_hits_; }

  /// Indices of the best `count` members with distinct schedules, best first (ties: lower index).
  std::vector<int> best_distinct(int count) const;
  /// Fair replacement: the best `limit` distinct immigrants whose schedules this population lacks
  /// replace the worst members, each only where it is strictly better. Returns the number taken.
  int receive(std::span<const Chromosome> immigrants, std::span<const Evaluation> evaluations,
              int limit);

  /// Memetic preset: λ = population children per generation, each from two binary-tournament
  /// parents by the paper's crossover and mutation (drawn from Rng::keyed(generation draw, j)),
  /// then local search (local_search.hpp); survivors from parents ∪ children by duplicate removal
  /// and biased fitness (rank of E, then rank of diversity: mean broken-pairs distance to the
  /// `close` nearest), the `elite` best always kept; after `restart_after` generations without a
  /// best-ever improvement all but the elite are replaced by new random, locally searched members.
  IslandPreset preset() const noexcept { return preset_; }
  const MemeticState& memetic_state() const noexcept { return memetic_; }
  const MemeticSettings& memetic_settings() const noexcept { return memetic_settings_; }

  Rng& rng() noexcept { return rng_; }
  const GaParameters& parameters() const noexcept { return parameters_; }

  /// Every mutable member that a later generation depends on (random stream, generation,
  /// population and evaluations, counters, improvements, the log not yet taken), exactly (MODEL.md
  /// §9). The evaluation cache is left out: it only saves evaluator calls.
  state::Json save_state() const;
  /// Replaces this island's state by one save_state wrote for the same parameters and problem;
  /// the cache starts empty. Throws InputError naming the JSON pointer of a bad value and
  /// leaves the island unchanged then.
  void restore_state(const state::Reader& r);

 private:
  /// Cache key: N1 and the decoded (task, configuration) visits, so chromosomes that decode to the
  /// same schedule share one entry; with its hash, computed where the key is made.
  struct CacheKey {
    std::string bytes;
    std::size_t hash = 0;
    bool operator==(const CacheKey& o) const noexcept { return hash == o.hash && bytes == o.bytes; }
  };
  struct CacheKeyHash {
    std::size_t operator()(const CacheKey& k) const noexcept { return k.hash; }
  };

  void make_key(const Chromosome& c, std::string& key) const;
  void make_key(const Chromosome& c, CacheKey& key) const;
  /// Runs body(lo, hi) over [0, n) in chunks of `grain`, on the arena when `parallel`.
  template <class Body>
  void for_chunks(std::size_t n, std::size_t grain, bool parallel, const Body& body) const;
  void evaluate_children(bool parallel);
  void record();
  void evolve_memetic(bool parallel);
  /// Local search on children_[lo…hi) into child_evaluations_ (memetic), in parallel.
  void improve_children(std::size_t lo, std::size_t hi, bool parallel);
  /// Survivors of population_ ∪ children_ into population_ (memetic).
  void select_survivors();
  int tournament(Rng& rng) const;

  // State (save_state/restore_state cover each of these): rng_, generation_, population_,
  // evaluations_, evaluations_done_, cache_hits_, improvements_, log_, memetic_ (the memetic
  // preset's counters; zero on paper islands). A member added here must be
  // added there too. Everything else is fixed by the constructor, scratch or the cache.
  const BatchEvaluator& evaluator_;
  GaParameters parameters_;
  Rng rng_;
  int n_tasks_ = 0;
  double inversion_p_ = 0.0;
  int generation_ = 0;

  std::vector<Chromosome> population_, children_;
  std::vector<Evaluation> evaluations_, child_evaluations_;
  std::vector<double> objectives_;
  RouletteWheel wheel_;

  std::unordered_map<CacheKey, Evaluation, CacheKeyHash> cache_;
  std::size_t cache_capacity_ = 0;
  std::vector<CacheKey> keys_;  ///< of the children
  std::vector<Evaluation*> slots_;
  std::vector<int> pending_;
  std::vector<Chromosome> batch_;
  std::vector<Evaluation> batch_results_;
  std::int64_t evaluations_done_ = 0;
  std::int64_t cache_hits_ = 0;

  std::vector<Improvement> improvements_;
  std::vector<IslandGeneration> log_;

  IslandPreset preset_ = IslandPreset::paper;
  MemeticSettings memetic_settings_;
  MemeticState memetic_;
  std::vector<LocalSearchStats> child_stats_;
};

}  // namespace cellsched::ga
