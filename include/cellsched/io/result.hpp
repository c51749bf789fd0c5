// The result / schedule file (MODEL.md §8): writing a solver's schedule with every derived field,
// and reading a schedule back with every visit checked against the cell.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::io {

/// Value of the "format" key of a result file.
inline constexpr const char* kResultFormat = "cellsched.result/1";
/// How far given joints_deg may be from the IK solution of the visit's configuration (degrees).
inline constexpr double kJointsMatchToleranceDeg = 1e-4;

/// What the solver adds to a result besides the schedule and its evaluation.
struct ResultInfo {
  std::string status =
      "completed";  ///< completed | time_limit | target_reached | stalled | interrupted | running
  nlohmann::json search = nlohmann::json::object();  ///< {"solver": …, statistics}
  nlohmann::json history = nullptr;  ///< array of per-generation records, or null (left out)
  /// An evaluator of the same problem whose checkers (the obstacle one memoised) compute
  /// `contacts`; null: fresh ones per call.
  const BatchEvaluator* evaluator = nullptr;
};

/// True for the statuses MODEL.md §8 allows.
bool is_result_status(const std::string& status) noexcept;

/// The result JSON of a schedule and its evaluation (docs/model.md §8), times the schedule's own.
nlohmann::json result_to_json(const Problem& problem, const Schedule& schedule,
                              const Evaluation& evaluation, const ResultInfo& info);

/// The schedule of a result JSON, checked against the cell (docs/model.md §8); else InputError.
Schedule read_schedule(const Problem& problem, const nlohmann::json& j, const std::string& source);
/// read_schedule of a file (read_json_file, so syntax errors name line and column).
Schedule load_schedule(const Problem& problem, const std::string& path);

}  // namespace cellsched::io
