#include "solve_output.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <vector>

#include "cli_util.hpp"

namespace cellsched::cli {

namespace {

/// Least time between two progress lines at the info level (every epoch shows at debug level).
constexpr double kProgressInterval_s = 0.5;

bool any_memetic(const ga::SearchSettings& s) {
  for (int i = 0; i < s.islands; ++i)
    if (ga::island_preset(s, i) == ga::Preset::memetic) return true;
  return false;
}

nlohmann::json settings_block(const ga::SearchSettings& s, const std::string& seeded_from) {
  nlohmann::json j = ga::settings_json(s, ga::SettingsView::result);
  j["solver"] = "ga";
  j["seeded_from"] = seeded_from.empty() ? nlohmann::json(nullptr) : nlohmann::json(seeded_from);
  return j;
}

/// "5 lun → 6 run → 8 rdn → 5" with task ids.
std::string tour_text(const Problem& problem, int robot, const RobotTour& tour) {
  const Cell& cell = problem.cell();
  const RobotModel& m = cell.robots[robot].model;
  std::string text;
  for (const Visit& v : tour.visits) {
    if (!text.empty()) text += " → ";
    text += std::to_string(cell.tasks[v.task].id);
    const std::string label = config_label(m, v.config);
    text += " " + (label.empty() ? "k" + std::to_string(v.config) : label);
  }
  if (!tour.visits.empty()) text += " → " + std::to_string(cell.tasks[tour.visits.front().task].id);
  if (text.empty()) text = "(rests at home)";
  for (int t : tour.unreachable_tasks)
    text += "  [unreachable: " + std::to_string(cell.tasks[t].id) + "]";
  return text;
}

double cache_share(std::int64_t evaluations, std::int64_t hits) {
  const double total = static_cast<double>(evaluations + hits);
  return total > 0 ? 100.0 * static_cast<double>(hits) / total : 0.0;
}

}  // namespace

std::string duration_text(double s) {
  if (!(s >= 0) || s > 1e9) return "?";
  char buf[64];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s) / 60,
                  static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s) / 3600,
                  (static_cast<int>(s) % 3600) / 60);
  }
  return buf;
}

double remaining_s(const ga::EpochReport& e, double time_limit_s) {
  double remaining = -1;
  if (e.generation > 0) remaining = (e.generations - e.generation) * (e.elapsed_s / e.generation);
  if (time_limit_s > 0) {
    const double by_clock = std::max(0.0, time_limit_s - e.elapsed_s);
    remaining = remaining < 0 ? by_clock : std::min(remaining, by_clock);
  }
  return remaining;
}

nlohmann::json search_json(const ga::SearchSettings& s, const ga::SearchResult& r,
                           const std::string& seeded_from) {
  nlohmann::json j = settings_block(s, seeded_from);
  const double total = static_cast<double>(r.evaluations + r.cache_hits);
  j["threads"] = r.threads;
  j["status"] = std::string(ga::to_string(r.status));
  j["generations"] = r.generations;
  j["evaluations"] = r.evaluations;
  j["cache_hits"] = r.cache_hits;
  j["best_generation"] = r.best_generation;
  j["best_island"] = r.best_island;
  j["wall_time_s"] = r.wall_time_s;
  j["members_per_s"] = r.wall_time_s > 0 ? total / r.wall_time_s : 0.0;
  if (r.ranks > 1) {  // cellsched-mpi: island i ran on rank i mod ranks
    j["ranks"] = r.ranks;
    nlohmann::json rank_islands = nlohmann::json::array();
    for (int rank = 0; rank < r.ranks; ++rank) {
      nlohmann::json own = nlohmann::json::array();
      for (int i = rank; i < s.islands; i += r.ranks) own.push_back(i);
      rank_islands.push_back(std::move(own));
    }
    j["rank_islands"] = std::move(rank_islands);
    j["exchanges"] = r.exchanges;
    j["shared_bytes"] = r.shared_bytes;
    j["state_exchanges"] = r.state_exchanges;
    j["state_bytes"] = r.state_bytes;
    j["share_s"] = r.share_s;
  }
  if (!any_memetic(s)) return j;  // a paper-only run's result stays as it was
  nlohmann::json presets = nlohmann::json::array();
  for (int i = 0; i < s.islands; ++i)
    presets.push_back(std::string(ga::to_string(ga::island_preset(s, i))));
  j["island_presets"] = std::move(presets);
  j["local_search"] = {{"screened", r.local_search.screened},
                       {"checked", r.local_search.checked},
                       {"accepted", r.local_search.accepted},
                       {"rejected", r.local_search.rejected},
                       {"restarts", r.restarts}};
  return j;
}

nlohmann::json running_search_json(const ga::SearchSettings& s, int best_generation,
                                   const std::string& seeded_from) {
  nlohmann::json j = settings_block(s, seeded_from);
  j["status"] = "running";
  j["best_generation"] = best_generation;
  return j;
}

nlohmann::json history_json(const ga::SearchResult& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ga::GenerationRecord& g : r.history) {
    rows.push_back({{"generation", g.generation},
                    {"evaluations", g.evaluations},
                    {"cache_hits", g.cache_hits},
                    {"best", g.best},
                    {"mean", g.mean},
                    {"island_best", g.island_best},
                    {"island_mean", g.island_mean}});
  }
  return rows;
}

void HistoryCsv::add(const ga::GenerationRecord& g) {
  std::ostringstream csv;
  csv.precision(17);
  if (text_.empty()) {
    islands_ = g.island_best.size();
    csv << "generation,evaluations,cache_hits,best,mean";
    for (std::size_t i = 0; i < islands_; ++i)
      csv << ",island_" << i << "_best,island_" << i << "_mean";
    csv << '\n';
  }
  csv << g.generation << ',' << g.evaluations << ',' << g.cache_hits << ',' << g.best << ','
      << g.mean;
  for (std::size_t i = 0; i < islands_; ++i)
    csv << ',' << g.island_best[i] << ',' << g.island_mean[i];
  csv << '\n';
  text_ += csv.str();
}

void ProgressLog::operator()(const ga::EpochReport& e) {
  const double rate = e.elapsed_s > 0 ? e.evaluations / e.elapsed_s : 0.0;
  const bool shown = e.generation == 0 || e.generation >= e.generations ||
                     e.elapsed_s - last_line_s_ >= kProgressInterval_s;
  if (shown) last_line_s_ = e.elapsed_s;
  log_->log(
      shown ? spdlog::level::info : spdlog::level::debug,
      "gen {:>6}/{}  best E {:.4f}  T {:.3f} s  collisions {}  {:.0f} eval/s (cache {:.0f} %)  "
      "elapsed {}  remaining {}",
      e.generation, e.generations, e.best->objective, e.best->cycle_time, e.best->collisions, rate,
      cache_share(e.evaluations, e.cache_hits), duration_text(e.elapsed_s),
      duration_text(remaining_s(e, time_limit_s_)));
}

void log_summary(spdlog::logger& log, const Problem& problem, const ga::SearchResult& r,
                 const Evaluation& e, const Schedule& schedule, const std::string& out) {
  const double total = static_cast<double>(r.evaluations + r.cache_hits);
  log.info("{} after {} generations in {}: E {:.4f}, T {:.3f} s, {} collisions, {} unreachable",
           ga::to_string(r.status), r.generations, duration_text(r.wall_time_s), e.objective,
           e.cycle_time, e.collisions, e.unreachable);
  for (int b = 0; b < static_cast<int>(schedule.tours.size()); ++b)
    log.info("  {:<8} t {:.3f} s: {}", problem.cell().robots[b].name, schedule.tours[b].cycle_time,
             tour_text(problem, b, schedule.tours[b]));
  log.info("  {} evaluations, {} cache hits ({:.0f} %), {:.0f} members/s on {} thread(s){}",
           r.evaluations, r.cache_hits, cache_share(r.evaluations, r.cache_hits),
           r.wall_time_s > 0 ? total / r.wall_time_s : 0.0, r.threads,
           out.empty() ? std::string() : "; result in " + out);
}

}  // namespace cellsched::cli
