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
};

/// True for the statuses MODEL.md §8 allows.
bool is_result_status(const std::string& status) noexcept;

/// The result JSON: format, status, objective, cycle_time_s, collisions, unreachable, robots in
/// config order (name, cycle_time_s, tour of {task id, config, label, joints_deg, arrive_s},
/// unreachable_tasks ids), search and, when given, history. Times are the schedule's own.
/// Throws std::invalid_argument for a status MODEL.md §8 does not list or a schedule whose robot
/// count differs from the problem's.
nlohmann::json result_to_json(const Problem& problem, const Schedule& schedule,
                              const Evaluation& evaluation, const ResultInfo& info);

/// The schedule of a result JSON (tours of `task` and `config` suffice; other derived fields are
/// ignored but, where given, checked: robot names, labels, joints_deg). Robots are matched by
/// order. Every task must appear exactly once, either visited in a valid configuration or listed in
/// `unreachable_tasks` of a robot that cannot reach it. Arrival and cycle times are recomputed.
/// Throws InputError "SOURCE: /robots/1/tour/3: robot 'right', visit 3: what".
Schedule read_schedule(const Problem& problem, const nlohmann::json& j, const std::string& source);
/// read_schedule of a file (read_json_file, so syntax errors name line and column).
Schedule load_schedule(const Problem& problem, const std::string& path);

}  // namespace cellsched::io
