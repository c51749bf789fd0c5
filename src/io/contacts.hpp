// The `contacts` list of a result (MODEL.md §3a, §8): every counted collision, robot or obstacle,
// with an instant of contact. Private to the result writer.
#pragma once

#include <nlohmann/json.hpp>

#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::io {

/// [{robots, obstacle, intervals, t_s}] of every collision the checkers count in `schedule`.
nlohmann::json contacts_json(const Problem& problem, const Schedule& schedule);

}  // namespace cellsched::io
