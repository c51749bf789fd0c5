// Reproducible random cells for tests, benchmarks and timing studies (`cellsched generate`).
// The same (n_points, seed, layout) gives the same cell on every platform: the generator uses its
// own uniform mappings over std::mt19937_64 (whose output sequence the standard fixes), and every
// sampled value lies on a decimal grid (0.1 mm, 0.01°) so that the cell survives a round trip
// through its JSON config bit for bit.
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
