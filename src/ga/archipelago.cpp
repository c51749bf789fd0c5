#include "cellsched/ga/archipelago.hpp"
#include "cellsched/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace cellsched::ga {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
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

int resolve_threads(int requested) noexcept {
  return requested > 0 ? requested : std::max(1, tbb::info::default_concurrency());
}

Archipelago::Archipelago(const BatchEvaluator& evaluator, const SearchSettings& options,
                         std::optional<Chromosome> seed)
    : evaluator_(evaluator), options_(options), seed_(std::move(seed)) {
  const Problem& problem = evaluator.problem();
  if (const auto bad = validate(options_, problem.n_tasks()))
    throw std::invalid_argument("search." + bad->field + ": " + bad->message);
  require(problem.n_robots() == 2, "the paper's chromosome needs exactly two robots");
  require(problem.n_tasks() >= 2, "the paper's chromosome needs at least two tasks");
  if (seed_ && !is_valid(*seed_, problem.n_tasks()))
    throw std::invalid_argument("the seed schedule does not fit this cell's " +
                                std::to_string(problem.n_tasks()) + " tasks");
}

namespace {

state::Json history_row_state(const GenerationRecord& g) {
  state::Json island_best = state::Json::array(), island_mean = state::Json::array();
  for (double v : g.island_best) island_best.push_back(state::real(v));
  for (double v : g.island_mean) island_mean.push_back(state::real(v));
  return {{"generation", g.generation},   {"evaluations", g.evaluations},
          {"cache_hits", g.cache_hits},   {"best", state::real(g.best)},
          {"mean", state::real(g.mean)},  {"island_best", std::move(island_best)},
          {"island_mean", std::move(island_mean)}};
}

GenerationRecord history_row(const state::Reader& r, int generation, int islands) {
  constexpr std::int64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
  GenerationRecord g;
  g.generation = r.at("generation").int_in(generation, generation);
  g.evaluations = r.at("evaluations").integer(0, kMaxCount);
  g.cache_hits = r.at("cache_hits").integer(0, kMaxCount);
  g.best = r.at("best").real();
  g.mean = r.at("mean").real();
  const state::Reader best = r.at("island_best"), mean = r.at("island_mean");
  best.expect_size(static_cast<std::size_t>(islands));
  mean.expect_size(static_cast<std::size_t>(islands));
  for (std::size_t i = 0; i < static_cast<std::size_t>(islands); ++i) {
    g.island_best.push_back(best.at(i).real());
    g.island_mean.push_back(mean.at(i).real());
  }
  return g;
}

}  // namespace

state::Json Archipelago::settings() const {
  state::Json j = settings_state(options_);
  j["seed_chromosome"] = seed_ ? state::chromosome(*seed_) : state::Json(nullptr);
  return j;
}

void Archipelago::restore(const state::Json& j) {
  const state::Reader r(j);
  const int k = options_.islands;
  const int budget = options_.stopping.generations;
  auto restored = std::make_unique<Restored>(Restored{{}, {}, GenerationStop(options_.stopping)});
  restored->done = r.at("done").int_in(0, budget);
  restored->epoch_end = r.at("epoch_end").int_in(restored->done, budget);
  restored->elapsed_s = r.at("elapsed_s").real();
  if (!(restored->elapsed_s >= 0)) r.at("elapsed_s").fail("expected a time of 0 s or more");
  restored->stop.restore_state(r.at("stop"));

  const state::Reader history = r.at("history");
  history.expect_size(static_cast<std::size_t>(restored->done) + 1);
  for (int g = 0; g <= restored->done; ++g)
    restored->history.push_back(history_row(history.at(static_cast<std::size_t>(g)), g, k));

  const state::Reader islands = r.at("islands");
  islands.expect_size(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) {
    const state::Reader ri = islands.at(static_cast<std::size_t>(i));
    auto island = std::make_unique<Island>(evaluator_, options_.ga, Rng(0), island_preset(options_, i));
    island->restore_state(ri);
    if (island->generation() < restored->done || island->generation() > restored->epoch_end)
      ri.at("generation").fail("expected a generation in [" + std::to_string(restored->done) +
                               ", " + std::to_string(restored->epoch_end) + "] (the epoch)");
    // Its log holds exactly the generations not yet merged into the history.
    const std::vector<IslandGeneration> pending = island->take_log(island->generation());
    if (static_cast<int>(pending.size()) != island->generation() - restored->done)
      ri.at("log").fail("expected the " + std::to_string(island->generation() - restored->done) +
                        " generations after " + std::to_string(restored->done));
    island->restore_state(ri);  // puts the log back
    if (island->oldest_improvement() > restored->done)
      ri.at("improvements").fail("expected the best as of generation " +
                                 std::to_string(restored->done) + " first");
    restored->islands.push_back(std::move(island));
  }
  restored_ = std::move(restored);
}

SearchResult Archipelago::run(const RunControl& control) {
  // A resumed run's clock starts where the interrupted one stopped.
  const double elapsed_before = restored_ ? restored_->elapsed_s : 0.0;
  const Clock::time_point t0 =
      Clock::now() - std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(elapsed_before));
  const int k = options_.islands;
  // More threads than cores cannot run at once (TBB would only warn); the arena gets the cores.
  const int threads = std::min(resolve_threads(options_.threads), resolve_threads(0));
  const StoppingRules& rules = options_.stopping;
  // Breeding and evaluation are spread over the arena whenever it has several threads: a lone
  // island (or fewer islands than threads) needs it; with more, idle threads help the slowest.
  const bool parallel = threads > 1;

  std::atomic<bool> stop_flag{false};
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(rules.time_limit_s));
  const auto should_stop = [&]() {
    if (stop_flag.load(std::memory_order_relaxed)) return true;
    const bool interrupted =
        control.interrupt && control.interrupt->load(std::memory_order_relaxed);
    if (interrupted || (rules.time_limit_s > 0 && Clock::now() >= deadline)) {
      stop_flag.store(true, std::memory_order_relaxed);
      return true;
    }
    return false;
  };
  const auto interrupted = [&]() { return control.interrupt && control.interrupt->load(); };

  tbb::task_arena arena(threads);
  SearchResult result;
  result.threads = threads;
  GenerationStop generation_stop(rules);
  std::optional<Status> status;
  int done = 0;       // generations completed by every island and merged into the history
  int epoch_end = 0;  // generation every island reaches before the next migration
  std::vector<std::unique_ptr<Island>> islands;
  const bool resumed = restored_ != nullptr;
  if (resumed) {
    islands = std::move(restored_->islands);
    result.history = std::move(restored_->history);
    generation_stop = restored_->stop;
    done = restored_->done;
    epoch_end = restored_->epoch_end;
    restored_.reset();
  } else {
    islands.reserve(static_cast<std::size_t>(k));
    for (int i = 0; i < k; ++i)
      islands.push_back(std::make_unique<Island>(
          evaluator_, options_.ga, Rng::stream(options_.seed, static_cast<std::uint64_t>(i)),
          island_preset(options_, i)));
    const Chromosome* seed = seed_ ? &*seed_ : nullptr;
    arena.execute(
        [&] { parallel_for_index(0, k, [&](int i) { islands[i]->initialise(seed, parallel); }); });
  }

  // Merges the islands' logs of generations first…last (all islands reached `last`) into the
  // history, applying the deterministic stopping rules after each; returns the generation a rule
  // stopped at, if any.
  const auto merge = [&](int first, int last) -> std::optional<int> {
    std::vector<std::vector<IslandGeneration>> logs(static_cast<std::size_t>(k));
    for (int i = 0; i < k; ++i) logs[i] = islands[i]->take_log(last);
    for (int g = first; g <= last; ++g) {
      GenerationRecord row;
      row.generation = g;
      double sum = 0.0;
      for (int i = 0; i < k; ++i) {
        const IslandGeneration& s = logs[i][static_cast<std::size_t>(g - first)];
        row.evaluations += s.evaluations;
        row.cache_hits += s.cache_hits;
        row.island_best.push_back(s.best);
        row.island_mean.push_back(s.mean);
        sum += s.mean;
      }
      row.mean = sum / k;
      row.best = islands[best_island_at(islands, g)]->best_at(g).evaluation.objective;
      result.history.push_back(std::move(row));
      status = generation_stop.after_generation(g, result.history.back().best);
      if (status) return g;
    }
    return std::nullopt;
  };

  const auto report = [&]() {
    if (!control.on_epoch) return;
    const GenerationRecord& last = result.history.back();
    EpochReport r;
    r.generation = last.generation;
    r.generations = rules.generations;
    const Improvement& best = islands[best_island_at(islands, last.generation)]->best_at(last.generation);
    r.best = &best.evaluation;
    r.best_chromosome = &best.chromosome;
    r.evaluations = last.evaluations;
    r.cache_hits = last.cache_hits;
    r.elapsed_s = seconds_since(t0);
    control.on_epoch(r);
  };

  // The whole state between two steps of the loop below (see restore).
  const auto checkpoint = [&]() {
    if (!control.on_checkpoint) return;
    state::Json history = state::Json::array(), island_states = state::Json::array();
    for (const GenerationRecord& g : result.history) history.push_back(history_row_state(g));
    for (const auto& island : islands) island_states.push_back(island->save_state());
    control.on_checkpoint({{"done", done},
                           {"epoch_end", epoch_end},
                           {"elapsed_s", state::real(seconds_since(t0))},
                           {"stop", generation_stop.save_state()},
                           {"history", std::move(history)},
                           {"islands", std::move(island_states)}});
  };

  const auto migration_sources_of = migration_sources(options_.topology, k);
  const auto migrate = [&]() {
    if (options_.migrants == 0) return;
    std::vector<std::vector<Chromosome>> sent(static_cast<std::size_t>(k));
    std::vector<std::vector<Evaluation>> sent_evaluations(static_cast<std::size_t>(k));
    for (int i = 0; i < k; ++i) {
      for (int m : islands[i]->best_distinct(options_.migrants)) {
        sent[i].push_back(islands[i]->members()[m]);
        sent_evaluations[i].push_back(islands[i]->evaluations()[m]);
      }
    }
    for (int r = 0; r < k; ++r) {
      if (migration_sources_of[r].empty()) continue;
      std::vector<Chromosome> pool;
      std::vector<Evaluation> pool_evaluations;
      for (int s : migration_sources_of[r]) {
        pool.insert(pool.end(), sent[s].begin(), sent[s].end());
        pool_evaluations.insert(pool_evaluations.end(), sent_evaluations[s].begin(),
                                sent_evaluations[s].end());
      }
      islands[r]->receive(pool, pool_evaluations, options_.migrants);
    }
  };

  // Bests for RunControl::on_improvement, from the islands' threads.
  std::mutex improvement_mutex;
  double offered_best = std::numeric_limits<double>::infinity();
  const auto offer_improvement = [&](const Island& island) {
    if (!control.on_improvement) return;
    const std::lock_guard<std::mutex> lock(improvement_mutex);
    const Improvement& best = island.best();
    if (!(best.evaluation.objective < offered_best)) return;
    offered_best = best.evaluation.objective;
    control.on_improvement(best);
  };

  int stopped_at = 0;
  if (!resumed) {
    if (auto g = merge(0, 0)) stopped_at = *g;
    epoch_end = std::min(options_.migration_interval, rules.generations);
  }
  report();
  bool by_flag = false;
  // Each pass: evolve every island to epoch_end, merge, migrate, take a checkpoint if due. A state
  // saved at the top of the loop, or after the merge when the flag stopped it (islands may then
  // stand anywhere in the epoch, migration still to come), resumes at the top.
  while (!status) {
    if (should_stop()) {
      by_flag = true;
      break;
    }
    arena.execute([&] {
      parallel_for_index(0, k, [&](int i) {
        while (islands[i]->generation() < epoch_end && !should_stop()) {
          islands[i]->evolve(parallel);
          offer_improvement(*islands[i]);
        }
      });
    });
    int completed = islands[0]->generation();
    for (int i = 1; i < k; ++i) completed = std::min(completed, islands[i]->generation());
    if (completed > done) {
      if (auto g = merge(done + 1, completed)) {
        stopped_at = *g;
        report();
        break;
      }
      report();
    }
    done = completed;
    if (stop_flag.load()) {
      by_flag = true;
      break;
    }
    for (auto& island : islands) island->forget_improvements_before(done);
    if (options_.topology != Topology::none) migrate();
    epoch_end = std::min(done + options_.migration_interval, rules.generations);
    if (control.checkpoint_due && control.checkpoint_due(seconds_since(t0))) checkpoint();
  }

  int best_i = 0;
  if (by_flag) {
    status = interrupted() ? Status::interrupted : Status::time_limit;
    if (*status == Status::interrupted) checkpoint();
    // Best-so-far over everything evaluated, also past the last generation all islands completed.
    stopped_at = done;
    best_i = best_island_overall(islands);
    const Improvement& b = islands[best_i]->best();
    result.best = b.chromosome;
    result.best_evaluation = b.evaluation;
    result.best_generation = b.generation;
    result.evaluations = 0;
    result.cache_hits = 0;
    for (const auto& island : islands) {
      result.evaluations += island->evaluation_count();
      result.cache_hits += island->cache_hits();
    }
  } else {
    best_i = best_island_at(islands, stopped_at);
    const Improvement& b = islands[best_i]->best_at(stopped_at);
    result.best = b.chromosome;
    result.best_evaluation = b.evaluation;
    result.best_generation = b.generation;
    result.evaluations = result.history.back().evaluations;
    result.cache_hits = result.history.back().cache_hits;
  }
  for (const auto& island : islands) {
    result.local_search += island->memetic_state().local_search;
    result.restarts += island->memetic_state().restarts;
  }
  result.best_island = best_i;
  result.status = *status;
  result.generations = stopped_at;
  result.wall_time_s = seconds_since(t0);
  return result;
}

}  // namespace cellsched::ga
