// The `contacts` list of a result (MODEL.md §3a, §8): every counted collision, robot or obstacle,
// with an instant of contact. Private to the result writer.
#pragma once

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::io {

/// [{robots, obstacle, intervals, t_s}] of every collision the checkers count in `schedule`.
/// `evaluator` (of `problem`; may be null): its checkers are used instead of fresh ones, so that
/// writing a result while searching costs no new collision model.
nlohmann::json contacts_json(const Problem& problem, const Schedule& schedule,
                             const BatchEvaluator* evaluator = nullptr);

}  // namespace cellsched::io
