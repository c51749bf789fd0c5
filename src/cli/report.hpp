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
/// Times per robot at which the report embeds the library's link points (the page's FK check).
inline constexpr int kReportFkSamples = 24;

/// The page's data (docs/model.md §8 "Report") of a schedule and the result JSON it came from.
nlohmann::json report_data(const Problem& problem, const Schedule& schedule,
                           const nlohmann::json& result);

/// The self-contained HTML page of a result JSON; InputError names `source` and the pointer.
std::string report_html(const Problem& problem, const nlohmann::json& result,
                        const std::string& source = "result");

/// Writes the report of a result JSON to `out_path` atomically (what `solve --report` calls).
void write_report(const Problem& problem, const nlohmann::json& result,
                  const std::string& out_path);

/// The same with the cell loaded from `config_path` (io::load_cell).
void write_report(const std::string& config_path, const nlohmann::json& result,
                  const std::string& out_path);

}  // namespace cellsched::cli
