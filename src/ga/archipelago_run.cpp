// Archipelago::run: the epoch loop of the island model (MODEL.md §6), one named step per function.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <tbb/task_arena.h>

#include "cellsched/clock.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/strategy.hpp"
#include "cellsched/parallel.hpp"
#include "digest.hpp"

namespace cellsched::ga {

namespace {

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// Best-ever of all islands as of generation g: least objective, lowest island index on ties.
int best_island_at(const std::vector<std::unique_ptr<Island>>& islands, int g) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(islands.size()); ++i)
    if (islands[i]->best_at(g).evaluation.objective <
        islands[best]->best_at(g).evaluation.objective)
      best = i;
  return best;
}

/// Best-ever of all islands over everything they evaluated.
int best_island_overall(const std::vector<std::unique_ptr<Island>>& islands) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(islands.size()); ++i)
    if (islands[i]->best().evaluation.objective < islands[best]->best().evaluation.objective)
      best = i;
  return best;
}

}  // namespace

/// One call of run(): the progress, the clock, the arena and the caller's hooks.
class Archipelago::Run {
 public:
  Run(Archipelago& archipelago, const RunControl& control);
  /// The epoch loop to the first stopping rule, and the result.
  SearchResult search();

 private:
  /// Initial populations of new islands, in parallel, and generation 0 merged.
  void start();
  /// The islands this rank runs, in index order.
  std::vector<int> owned() const;
  /// Every island evolved to epoch_end in parallel (or until the flag stops them).
  void evolve_epoch();
  /// The generations all islands completed merged and reported; the one a rule stopped at.
  std::optional<int> merge_epoch();
  /// At the epoch boundary: old improvements dropped, migration, the next epoch, a checkpoint.
  void between_epochs();
  /// Logs of generations first…last into the history; the generation a rule stopped at, if any.
  std::optional<int> merge(int first, int last);
  /// Each island's best distinct members to the islands that receive from it.
  void migrate();
  /// True once the interrupt or the time limit has stopped the run (then it stays true).
  bool should_stop();
  /// RunControl::on_epoch with the last history row.
  void report() const;
  /// RunControl::on_checkpoint with the whole state.
  void checkpoint();
  /// Over several ranks: every rank's islands' records to every rank, and (`with_migrants`, after
  /// an epoch with migration) their migrants to the ranks whose islands take them.
  void share_digests(bool with_migrants);
  /// The migrants of this rank's islands to the ranks that take them, theirs from the others; the
  /// bytes this rank sent.
  std::int64_t share_migrants();
  /// Over several ranks: every rank's islands' whole states to rank 0 (the search() thread), the
  /// one that writes checkpoints and the result; the others keep following the digests.
  void share_states();
  /// Whether any rank passes true (this one's alone in-process).
  bool any_rank(bool mine) const { return ranks_.any(mine); }
  /// RunControl::on_improvement, where the island's best beats every best offered before.
  void offer_improvement(const Island& island);
  /// The outcome: stopped by a rule at `stopped_at`, or by the flag (`by_flag`).
  SearchResult result(bool by_flag, int stopped_at);

  const SearchSettings& options_;
  const RunControl& control_;
  const Ranks local_ranks_;
  const Ranks& ranks_;
  const BatchEvaluator& evaluator_;
  const Chromosome* seed_;
  const bool resumed_;
  Progress progress_;
  const Clock::time_point t0_;  ///< a resumed run's clock starts where the interrupted one stopped
  const Clock::time_point deadline_;
  const int threads_;
  const bool parallel_;
  tbb::task_arena arena_;
  std::atomic<bool> stop_flag_{false};
  std::optional<Status> status_;
  std::mutex improvement_mutex_;
  std::vector<int> followed_;       ///< each island's generation at the last exchange
  std::vector<Migrants> migrants_;  ///< each island's migrants, from the last exchange
  std::int64_t shared_bytes_ = 0;
  int exchanges_ = 0;
  std::int64_t state_bytes_ = 0;
  int state_exchanges_ = 0;
  double share_s_ = 0.0;
  double offered_best_ = std::numeric_limits<double>::infinity();
};

Archipelago::Run::Run(Archipelago& archipelago, const RunControl& control)
    : options_(archipelago.options_),
      control_(control),
      ranks_(control.ranks ? *control.ranks : local_ranks_),
      evaluator_(archipelago.evaluator_),
      seed_(archipelago.seed_ ? &*archipelago.seed_ : nullptr),
      resumed_(archipelago.restored_ != nullptr),
      progress_(resumed_ ? std::move(*archipelago.restored_)
                         : Progress{{}, BoundedHistory(), GenerationStop(options_.stopping)}),
      t0_(Clock::now() - seconds(progress_.elapsed_s + control.elapsed_before_s)),
      deadline_(t0_ + seconds(options_.stopping.time_limit_s)),
      // More threads than cores cannot run at once (TBB would only warn): the arena gets the cores.
      threads_(std::min(resolve_threads(options_.threads), resolve_threads(0))),
      // Breeding and evaluation are spread over the arena whenever it has several threads: a lone
      // island (or fewer islands than threads) needs it; with more, idle threads help the slowest.
      parallel_(threads_ > 1),
      arena_(threads_),
      followed_(static_cast<std::size_t>(options_.islands), -1),
      migrants_(static_cast<std::size_t>(options_.islands)) {
  archipelago.restored_.reset();
  if (resumed_)  // every rank restored every island: all it recorded is known
    for (int i = 0; i < options_.islands; ++i) followed_[i] = progress_.islands[i]->generation();
}

bool Archipelago::Run::should_stop() {
  if (stop_flag_.load(std::memory_order_relaxed)) return true;
  const bool interrupted =
      control_.interrupt && control_.interrupt->load(std::memory_order_relaxed);
  // Over several ranks the time limit is rank 0's clock, and a rank that stops asks the others
  // to, whose islands then stop at their next generation too.
  const bool out_of_time = ranks_.rank() == 0 && options_.stopping.time_limit_s > 0 &&
                           Clock::now() >= deadline_;
  if (interrupted || out_of_time || ranks_.stop_asked()) {
    stop_flag_.store(true, std::memory_order_relaxed);
    if (interrupted || out_of_time) ranks_.ask_stop();
    return true;
  }
  return false;
}

void Archipelago::Run::start() {
  const int k = options_.islands;
  std::vector<std::unique_ptr<Island>>& islands = progress_.islands;
  islands.reserve(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i)
    islands.push_back(std::make_unique<Island>(
        evaluator_, options_.ga, Rng::stream(options_.seed, static_cast<std::uint64_t>(i)),
        island_preset(options_, i)));
  const std::vector<int> own = owned();
  arena_.execute([&] {
    parallel_for_index(std::size_t{0}, own.size(),
                       [&](std::size_t o) { islands[own[o]]->initialise(seed_, parallel_); });
  });
  share_digests(false);
}

std::vector<int> Archipelago::Run::owned() const {
  std::vector<int> own;
  for (int i = 0; i < options_.islands; ++i)
    if (ranks_.owns(i)) own.push_back(i);
  return own;
}

void Archipelago::Run::share_digests(bool with_migrants) {
  if (ranks_.size() == 1) return;
  const Clock::time_point t = Clock::now();
  std::vector<std::unique_ptr<Island>>& islands = progress_.islands;
  const bool migrating =
      with_migrants && options_.topology != Topology::none && options_.migrants > 0;
  // The migrants first: each rank learns from the records how many bytes of them all ranks sent.
  std::int64_t migrant_bytes = 0;
  if (migrating)
    migrant_bytes = share_migrants();
  else
    std::fill(migrants_.begin(), migrants_.end(), Migrants{});
  std::string mine;
  for (const int i : owned()) write_digest(*islands[i], followed_[i], mine);
  mine.append(reinterpret_cast<const char*>(&migrant_bytes), sizeof migrant_bytes);
  const std::vector<std::string> all = ranks_.all_gather(mine);
  ++exchanges_;
  for (int r = 0; r < ranks_.size(); ++r) {
    const std::string& blob = all[static_cast<std::size_t>(r)];
    if (blob.size() < sizeof migrant_bytes) throw std::logic_error("a rank's digests are cut short");
    std::int64_t sent = 0;
    std::memcpy(&sent, blob.data() + blob.size() - sizeof sent, sizeof sent);
    shared_bytes_ += static_cast<std::int64_t>(blob.size() - sizeof sent) + sent;
    if (r == ranks_.rank()) continue;
    const std::string_view records(blob.data(), blob.size() - sizeof sent);
    std::size_t at = 0;
    for (int i = r; i < options_.islands; i += ranks_.size()) {
      read_digest(records, at, *islands[i]);
      if (ranks_.rank() == 0) offer_improvement(*islands[i]);
    }
    if (at != records.size())
      throw std::logic_error("a rank's island digests do not match its islands");
  }
  for (int i = 0; i < options_.islands; ++i) followed_[i] = islands[i]->generation();
  share_s_ += seconds_since(t);
}

std::int64_t Archipelago::Run::share_migrants() {
  const int k = options_.islands, n_ranks = ranks_.size();
  const std::vector<std::unique_ptr<Island>>& islands = progress_.islands;
  // taken[r][i]: an island of rank r receives island i's migrants (the topology's sources).
  std::vector<std::vector<char>> taken(static_cast<std::size_t>(n_ranks), std::vector<char>(k, 0));
  const std::vector<std::vector<int>> sources = migration_sources(options_.topology, k);
  for (int j = 0; j < k; ++j)
    for (const int i : sources[j]) taken[ranks_.owner(j)][i] = 1;
  std::vector<std::string> to_each(static_cast<std::size_t>(n_ranks));
  std::vector<char> from(static_cast<std::size_t>(n_ranks), 0);
  std::int64_t sent = 0;
  for (int i = 0; i < k; ++i) {
    const int owner = ranks_.owner(i);
    if (owner != ranks_.rank()) {
      if (taken[ranks_.rank()][i] != 0) from[owner] = 1;
      continue;
    }
    migrants_[i] = migrants_of(*islands[i], options_.migrants);
    for (int r = 0; r < n_ranks; ++r)
      if (r != ranks_.rank() && taken[r][i] != 0)
        write_migrants(migrants_[i], islands[i]->n_robots(), to_each[r]);
  }
  for (const std::string& blob : to_each) sent += static_cast<std::int64_t>(blob.size());
  const std::vector<std::string> got = ranks_.send_receive(to_each, from);
  for (int r = 0; r < n_ranks; ++r) {
    if (r == ranks_.rank()) continue;
    std::size_t at = 0;
    const std::string& blob = got[static_cast<std::size_t>(r)];
    for (int i = r; i < k; i += n_ranks)
      migrants_[i] = taken[ranks_.rank()][i] != 0
                         ? read_migrants(blob, at, islands[i]->n_robots())
                         : Migrants{};
    if (at != blob.size()) throw std::logic_error("a rank's migrants do not match its islands");
  }
  return sent;
}

void Archipelago::Run::share_states() {
  if (ranks_.size() == 1) return;
  const Clock::time_point t = Clock::now();
  std::vector<std::unique_ptr<Island>>& islands = progress_.islands;
  state::Json mine = state::Json::array();
  for (const int i : owned()) mine.push_back(islands[i]->save_state());
  const std::vector<std::uint8_t> bytes = state::Json::to_cbor(mine);
  const std::vector<std::string> all =
      ranks_.gather_to_first(std::string(bytes.begin(), bytes.end()));
  ++state_exchanges_;
  for (const std::string& blob : all) state_bytes_ += static_cast<std::int64_t>(blob.size());
  for (int r = 0; r < static_cast<int>(all.size()); ++r) {
    if (r == ranks_.rank()) continue;
    const state::Json theirs = state::Json::from_cbor(all[static_cast<std::size_t>(r)]);
    const state::Reader reader(theirs);
    std::size_t next = 0;
    for (int i = r; i < options_.islands; i += ranks_.size())
      islands[i]->restore_state(reader.at(next++));
  }
  share_s_ += seconds_since(t);
}

void Archipelago::Run::evolve_epoch() {
  const int epoch_end = progress_.epoch_end;
  const std::vector<int> own = owned();
  arena_.execute([&] {
    parallel_for_index(std::size_t{0}, own.size(), [&](std::size_t o) {
      Island& island = *progress_.islands[own[o]];
      while (island.generation() < epoch_end && !should_stop()) {
        island.evolve(parallel_);
        offer_improvement(island);
      }
    });
  });
  share_digests(true);
}

std::optional<int> Archipelago::Run::merge(int first, int last) {
  // Every island has reached `last`; the deterministic stopping rules see each generation. Logs
  // past a generation a rule stops at stay with the islands, for the final checkpoint.
  const int k = options_.islands;
  const std::vector<std::unique_ptr<Island>>& islands = progress_.islands;
  int g = first;
  for (; g <= last && !status_; ++g) {
    GenerationRecord row;
    row.generation = g;
    double sum = 0.0;
    for (int i = 0; i < k; ++i) {
      const IslandGeneration& s = islands[i]->log()[static_cast<std::size_t>(g - first)];
      row.evaluations += s.evaluations;
      row.cache_hits += s.cache_hits;
      row.island_best.push_back(s.best);
      row.island_mean.push_back(s.mean);
      sum += s.mean;
    }
    row.mean = sum / k;
    row.best = islands[best_island_at(islands, g)]->best_at(g).evaluation.objective;
    status_ = progress_.stop.after_generation(g, row.best);
    if (control_.on_generation) control_.on_generation(row);
    progress_.history.push(std::move(row));
  }
  for (int i = 0; i < k; ++i) islands[i]->take_log(g - 1);
  if (status_) return g - 1;
  return std::nullopt;
}

void Archipelago::Run::migrate() {
  if (options_.migrants == 0) return;
  const int k = options_.islands;
  const std::vector<std::unique_ptr<Island>>& islands = progress_.islands;
  // Over several ranks every island's migrants came with the last exchange, and each rank puts
  // immigrants only into its own islands (the others' populations are not kept between epochs).
  std::vector<Migrants> sent(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i)
    sent[i] = ranks_.size() > 1 ? std::move(migrants_[i])
                                : migrants_of(*islands[i], options_.migrants);
  const std::vector<std::vector<int>> sources = migration_sources(options_.topology, k);
  for (int r = 0; r < k; ++r) {
    if (sources[r].empty() || !ranks_.owns(r)) continue;
    std::vector<Chromosome> pool;
    std::vector<Evaluation> pool_evaluations;
    for (int s : sources[r]) {
      pool.insert(pool.end(), sent[s].members.begin(), sent[s].members.end());
      pool_evaluations.insert(pool_evaluations.end(), sent[s].evaluations.begin(),
                              sent[s].evaluations.end());
    }
    islands[r]->receive(pool, pool_evaluations, options_.migrants);
  }
}

void Archipelago::Run::report() const {
  if (!control_.on_epoch) return;
  const GenerationRecord& last = progress_.history.back();
  const std::vector<std::unique_ptr<Island>>& islands = progress_.islands;
  EpochReport r;
  r.generation = last.generation;
  r.generations = options_.stopping.generations;
  const Improvement& best =
      islands[best_island_at(islands, last.generation)]->best_at(last.generation);
  r.best = &best.evaluation;
  r.best_chromosome = &best.chromosome;
  r.evaluations = last.evaluations;
  r.cache_hits = last.cache_hits;
  r.elapsed_s = seconds_since(t0_);
  control_.on_epoch(r);
}

void Archipelago::Run::checkpoint() {
  if (!control_.on_checkpoint) return;
  progress_.elapsed_s = seconds_since(t0_);
  control_.on_checkpoint(save_progress(progress_));
}

void Archipelago::Run::offer_improvement(const Island& island) {
  // Called on the islands' threads (for best-so-far files): which intermediate bests are passed
  // depends on timing; the search itself does not.
  if (!control_.on_improvement) return;
  const std::lock_guard<std::mutex> lock(improvement_mutex_);
  const Improvement& best = island.best();
  if (!(best.evaluation.objective < offered_best_)) return;
  offered_best_ = best.evaluation.objective;
  control_.on_improvement(best);
}

std::optional<int> Archipelago::Run::merge_epoch() {
  int completed = progress_.islands[0]->generation();
  for (const auto& island : progress_.islands)
    completed = std::min(completed, island->generation());
  if (completed > progress_.done) {
    const std::optional<int> stopped = merge(progress_.done + 1, completed);
    report();
    if (stopped) return stopped;
  }
  progress_.done = completed;
  return std::nullopt;
}

void Archipelago::Run::between_epochs() {
  for (auto& island : progress_.islands) island->forget_improvements_before(progress_.done);
  if (options_.topology != Topology::none) migrate();
  progress_.epoch_end =
      std::min(progress_.done + options_.migration_interval, options_.stopping.generations);
  // Rank 0 alone asks (its clock); the others join the exchange of the whole states it needs.
  if (any_rank(control_.checkpoint_due && control_.checkpoint_due(seconds_since(t0_)))) {
    share_states();
    checkpoint();
  }
}

SearchResult Archipelago::Run::search() {
  int stopped_at = 0;
  if (!resumed_) {
    start();
    if (auto g = merge(0, 0)) stopped_at = *g;
    progress_.epoch_end = std::min(options_.migration_interval, options_.stopping.generations);
  } else {
    if (control_.on_generation)
      for (const GenerationRecord& row : progress_.history.rows()) control_.on_generation(row);
    // A final state (a rule stopped it at `done`) ends again at once, unless a larger budget
    // extends it; the rules' progress is unchanged by asking again.
    status_ = progress_.stop.after_generation(progress_.done, progress_.history.back().best);
    if (status_) stopped_at = progress_.done;
  }
  report();
  bool by_flag = false;
  // Each pass: evolve every island to epoch_end, merge, migrate, take a checkpoint if due. A state
  // saved at the top of the loop, or after the merge when the flag stopped it (islands may then
  // stand anywhere in the epoch, migration still to come), resumes at the top.
  while (!status_) {
    if (any_rank(should_stop())) {
      by_flag = true;
      break;
    }
    evolve_epoch();
    if (const std::optional<int> g = merge_epoch()) {
      stopped_at = *g;
      break;
    }
    if (any_rank(stop_flag_.load())) {
      by_flag = true;
      break;
    }
    between_epochs();
  }
  return result(by_flag, stopped_at);
}

SearchResult Archipelago::Run::result(bool by_flag, int stopped_at) {
  ranks_.settle_stops();
  share_states();  // every island as it ended, for the result and the final checkpoint
  const std::vector<std::unique_ptr<Island>>& islands = progress_.islands;
  SearchResult r;
  int best_i = 0;
  if (by_flag) {
    const bool interrupted = any_rank(control_.interrupt && control_.interrupt->load());
    status_ = interrupted ? Status::interrupted : Status::time_limit;
    // Best-so-far over everything evaluated, also past the last generation all islands completed.
    stopped_at = progress_.done;
    best_i = best_island_overall(islands);
    const Improvement& b = islands[best_i]->best();
    r.best = b.chromosome;
    r.best_evaluation = b.evaluation;
    r.best_generation = b.generation;
    for (const auto& island : islands) {
      r.evaluations += island->evaluation_count();
      r.cache_hits += island->cache_hits();
    }
  } else {
    best_i = best_island_at(islands, stopped_at);
    const Improvement& b = islands[best_i]->best_at(stopped_at);
    r.best = b.chromosome;
    r.best_evaluation = b.evaluation;
    r.best_generation = b.generation;
    r.evaluations = progress_.history.back().evaluations;
    r.cache_hits = progress_.history.back().cache_hits;
    progress_.done = stopped_at;
  }
  checkpoint();  // the final state: extended by a larger budget, resumed after a time limit
  for (const auto& island : islands) {
    const StrategyStats stats = island->strategy().stats();
    r.local_search += stats.local_search;
    r.restarts += stats.restarts;
  }
  r.best_island = best_i;
  r.status = *status_;
  r.generations = stopped_at;
  r.threads = threads_;
  r.ranks = ranks_.size();
  r.shared_bytes = shared_bytes_;
  r.exchanges = exchanges_;
  r.state_bytes = state_bytes_;
  r.state_exchanges = state_exchanges_;
  r.share_s = share_s_;
  r.history = progress_.history.take_rows();
  r.wall_time_s = seconds_since(t0_);
  return r;
}

SearchResult Archipelago::run(const RunControl& control) { return Run(*this, control).search(); }

}  // namespace cellsched::ga
