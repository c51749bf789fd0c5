// The HTML report of a result (`cellsched report`, docs/model.md §8 "Report"): one self-contained
// page with a 3D replay, a Gantt chart, the convergence and a summary. The page's files
// (src/report/) and three.js are embedded in the binary at build time (cmake/report.cmake).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::cli {

/// Sampling step (s) of the contact search inside each colliding interval pair.
inline constexpr double kReportContactStep = 1e-3;
/// Times per robot at which the report embeds the library's link points, so that the page checks
/// its own forward kinematics against them when it opens.
inline constexpr int kReportFkSamples = 24;

/// The page's data: cell, robots (OPW parameters, base, tool, radii, colour), timeline intervals
/// with joint vectors, tours, contacts from the collision checker, FK samples, history, summary.
/// `result` is the result JSON the schedule was read from (status, search, history).
nlohmann::json report_data(const Problem& problem, const Schedule& schedule,
                           const nlohmann::json& result);

/// The self-contained HTML page of a result JSON (its schedule read with io::read_schedule;
/// errors are io::InputError naming `source` and the JSON pointer).
std::string report_html(const Problem& problem, const nlohmann::json& result,
                        const std::string& source = "result");

/// Writes the report of `result` (a result JSON in memory) for the cell `problem` to `out_path`
/// atomically (io::write_text_atomically); what `solve --report FILE` calls at the end.
void write_report(const Problem& problem, const nlohmann::json& result,
                  const std::string& out_path);

/// The same with the cell loaded from `config_path` (io::load_cell).
void write_report(const std::string& config_path, const nlohmann::json& result,
                  const std::string& out_path);

}  // namespace cellsched::cli
