// The archipelago's checkpoint state (MODEL.md §9): writing it and reading it back in restore().
#include <limits>
#include <memory>
#include <string>

#include "cellsched/ga/archipelago.hpp"

namespace cellsched::ga {

namespace {

state::Json history_row_state(const GenerationRecord& g) {
  state::Json island_best = state::Json::array(), island_mean = state::Json::array();
  for (double v : g.island_best) island_best.push_back(state::real(v));
  for (double v : g.island_mean) island_mean.push_back(state::real(v));
  return {{"generation", g.generation},           {"evaluations", g.evaluations},
          {"cache_hits", g.cache_hits},           {"best", state::real(g.best)},
          {"mean", state::real(g.mean)},          {"island_best", std::move(island_best)},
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

/// Island i of a saved state whose history holds generations 0…done and whose epoch ends at
/// epoch_end.
std::unique_ptr<Island> restore_island(const BatchEvaluator& evaluator,
                                       const SearchSettings& options, int i,
                                       const state::Reader& ri, int done, int epoch_end) {
  auto island = std::make_unique<Island>(evaluator, options.ga, Rng(0), island_preset(options, i));
  island->restore_state(ri);
  if (island->generation() < done || island->generation() > epoch_end)
    ri.at("generation")
        .fail("expected a generation in [" + std::to_string(done) + ", " +
              std::to_string(epoch_end) + "] (the epoch)");
  // Its log holds exactly the generations not yet merged into the history.
  const std::vector<IslandGeneration> pending = island->take_log(island->generation());
  if (static_cast<int>(pending.size()) != island->generation() - done)
    ri.at("log").fail("expected the " + std::to_string(island->generation() - done) +
                      " generations after " + std::to_string(done));
  island->restore_state(ri);  // puts the log back
  if (island->oldest_improvement() > done)
    ri.at("improvements")
        .fail("expected the best as of generation " + std::to_string(done) + " first");
  return island;
}

}  // namespace

state::Json Archipelago::save_progress(const Progress& p) {
  state::Json history = state::Json::array(), island_states = state::Json::array();
  for (const GenerationRecord& g : p.history) history.push_back(history_row_state(g));
  for (const auto& island : p.islands) island_states.push_back(island->save_state());
  return {{"done", p.done},
          {"epoch_end", p.epoch_end},
          {"elapsed_s", state::real(p.elapsed_s)},
          {"stop", p.stop.save_state()},
          {"history", std::move(history)},
          {"islands", std::move(island_states)}};
}

void Archipelago::restore(const state::Json& j) {
  const state::Reader r(j);
  const int k = options_.islands;
  const int budget = options_.stopping.generations;
  auto restored = std::make_unique<Progress>(Progress{{}, {}, GenerationStop(options_.stopping)});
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
  for (int i = 0; i < k; ++i)
    restored->islands.push_back(restore_island(evaluator_, options_, i,
                                               islands.at(static_cast<std::size_t>(i)),
                                               restored->done, restored->epoch_end));
  restored_ = std::move(restored);
}

}  // namespace cellsched::ga
