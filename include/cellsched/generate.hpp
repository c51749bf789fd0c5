// Reproducible random cells for tests, benchmarks and timing studies (`cellsched generate`): the
// same on every platform and exact through their JSON config (docs/model.md §8, canonical config).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cellsched/cell.hpp"
#include "cellsched/problem.hpp"

namespace cellsched {

/// Fewest task points generate_cell accepts.
inline constexpr int kGenerateMinPoints = 2;
/// Most task points generate_cell accepts.
inline constexpr int kGenerateMaxPoints = kMaxTasks;
/// Largest angle between a generated tool axis and straight down (degrees).
inline constexpr double kGenerateMaxTiltDeg = 30.0;

/// Layout names: "facing", "side-by-side", "mixed" (two robots), "line", "ring" (2…8 robots).
std::vector<std::string> generate_layouts();

/// What generate_cell builds besides the task count and seed (`generate`'s options).
struct GenerateSpec {
  std::string layout = "facing";
  int robots = kMinRobots;   ///< M; only line and ring take more than two
  double eligibility = 0.0;  ///< share of the tasks made robot-specific (tasks[].robots), [0, 1]
  int obstacles = 0;         ///< K: a table under the tasks and K − 1 posts (0: none), at most 64
};

/// Most obstacles `generate --obstacles` places.
inline constexpr int kGenerateMaxObstacles = 64;

/// A cell of the layout's robots and `n_points` tasks its robots reach; InputError for bad input.
Cell generate_cell(int n_points, std::uint64_t seed, const GenerateSpec& spec);

/// generate_cell with two robots and no robot-specific tasks.
Cell generate_cell(int n_points, std::uint64_t seed, const std::string& layout);

}  // namespace cellsched
