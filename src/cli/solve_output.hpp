// What `solve` prints and writes besides the schedule: the result's `search` block and history,
// the history CSV, and the progress and summary lines.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/problem.hpp"

namespace cellsched::cli {

/// "1.2 s", "3 min 05 s", "2 h 01 min"; "?" for an unknown duration.
std::string duration_text(double s);
/// Remaining time of a run: by the generation budget at the rate so far, or the time limit.
double remaining_s(const ga::EpochReport& e, double time_limit_s);

/// The result's `search` block (docs/model.md §8): the settings, then the run's counters.
nlohmann::json search_json(const ga::SearchSettings& s, const ga::SearchResult& r,
                           const std::string& seeded_from);
/// The `search` block of a best-so-far file: settings, status "running", best generation.
nlohmann::json running_search_json(const ga::SearchSettings& s, int best_generation,
                                   const std::string& seeded_from);
/// The result's `history`: the bounded rows (ga::BoundedHistory).
nlohmann::json history_json(const ga::SearchResult& r);
/// The per-generation history as CSV, one best and mean column pair per island, row by row.
class HistoryCsv {
 public:
  /// Appends the row of one generation (the header comes with the first).
  void add(const ga::GenerationRecord& g);
  const std::string& text() const noexcept { return text_; }

 private:
  std::string text_;
  std::size_t islands_ = 0;
};

/// One progress line per epoch (info level: the first, the last and one per interval).
class ProgressLog {
 public:
  ProgressLog(std::shared_ptr<spdlog::logger> log, double time_limit_s)
      : log_(std::move(log)), time_limit_s_(time_limit_s) {}
  void operator()(const ga::EpochReport& e);

 private:
  std::shared_ptr<spdlog::logger> log_;
  double time_limit_s_;
  double last_line_s_ = -1e300;
};

/// The closing lines: status, objective and each robot's tour, counters and speed.
void log_summary(spdlog::logger& log, const Problem& problem, const ga::SearchResult& r,
                 const Evaluation& e, const Schedule& schedule, const std::string& out);

}  // namespace cellsched::cli
