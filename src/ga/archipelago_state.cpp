// The archipelago's checkpoint state (MODEL.md §9): writing it and reading it back in restore().
#include <algorithm>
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

/// A history row of a generation in [lo, hi].
GenerationRecord history_row(const state::Reader& r, int lo, int hi, int islands) {
  constexpr std::int64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
  GenerationRecord g;
  g.generation = r.at("generation").int_in(lo, hi);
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

/// The saved history: the bounded rows with their flags and stride, or (a checkpoint written
/// before the history was bounded) every row 0…done, thinned here as the run would have.
BoundedHistory restore_history(const state::Reader& r, int done, int islands) {
  BoundedHistory h;
  const state::Reader rows = r.at("history");
  if (!r.has("history_stride")) {
    rows.expect_size(static_cast<std::size_t>(done) + 1);
    for (int g = 0; g <= done; ++g)
      h.push(history_row(rows.at(static_cast<std::size_t>(g)), g, g, islands));
    return h;
  }
  const std::size_t n = rows.json().is_array() ? rows.json().size() : 0;
  if (n == 0 || n > BoundedHistory::kMaxRows)
    rows.fail("expected 1 to " + std::to_string(BoundedHistory::kMaxRows) + " rows");
  std::vector<GenerationRecord> kept;
  std::vector<bool> improvement;
  for (std::size_t i = 0; i < n; ++i) {
    const state::Reader row = rows.at(i);
    const int lo = i == 0 ? 0 : kept.back().generation + 1;
    kept.push_back(history_row(row, lo, i + 1 == n ? done : done - 1, islands));
    improvement.push_back(row.at("improvement").boolean());
  }
  if (kept.back().generation != done || kept.front().generation != 0)
    rows.fail("expected rows from generation 0 to " + std::to_string(done));
  const int stride = r.at("history_stride").int_in(1, 1 << 30);
  if (!h.restore(std::move(kept), std::move(improvement), stride))
    r.at("history_stride").fail("the rows are not those the bounded history keeps at this stride");
  return h;
}

}  // namespace

state::Json Archipelago::save_progress(const Progress& p) {
  state::Json history = state::Json::array(), island_states = state::Json::array();
  for (std::size_t i = 0; i < p.history.rows().size(); ++i) {
    history.push_back(history_row_state(p.history.rows()[i]));
    history.back()["improvement"] = p.history.improvement(i);
  }
  for (const auto& island : p.islands) island_states.push_back(island->save_state());
  return {{"done", p.done},
          {"epoch_end", p.epoch_end},
          {"elapsed_s", state::real(p.elapsed_s)},
          {"stop", p.stop.save_state()},
          {"history", std::move(history)},
          {"history_stride", p.history.stride()},
          {"islands", std::move(island_states)}};
}

void Archipelago::restore(const state::Json& j) {
  const state::Reader r(j);
  const int k = options_.islands;
  const int budget = options_.stopping.generations;
  auto restored =
      std::make_unique<Progress>(Progress{{}, BoundedHistory(), GenerationStop(options_.stopping)});
  restored->done = r.at("done").int_in(0, budget);
  restored->epoch_end = r.at("epoch_end").int_in(restored->done, budget);
  // An epoch cut short by an earlier, smaller budget runs to its full length under a larger one.
  const int interval = options_.migration_interval;
  const std::int64_t full_end =
      (static_cast<std::int64_t>(restored->epoch_end) + interval - 1) / interval * interval;
  restored->epoch_end = static_cast<int>(std::min<std::int64_t>(full_end, budget));
  restored->elapsed_s = r.at("elapsed_s").real();
  if (!(restored->elapsed_s >= 0)) r.at("elapsed_s").fail("expected a time of 0 s or more");
  restored->stop.restore_state(r.at("stop"));

  restored->history = restore_history(r, restored->done, k);

  const state::Reader islands = r.at("islands");
  islands.expect_size(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i)
    restored->islands.push_back(restore_island(evaluator_, options_, i,
                                               islands.at(static_cast<std::size_t>(i)),
                                               restored->done, restored->epoch_end));
  restored_ = std::move(restored);
}

}  // namespace cellsched::ga
