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

/// Layout names generate_cell accepts: "facing", "side-by-side", "mixed".
std::vector<std::string> generate_layouts();

/// A cell of two robots and `n_points` tasks both reach; InputError for a bad count or layout.
Cell generate_cell(int n_points, std::uint64_t seed, const std::string& layout);

}  // namespace cellsched
