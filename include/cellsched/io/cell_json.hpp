// Writing a cell as a config (MODEL.md §8) that io::parse_cell reads back to the same cell.
#pragma once

#include <nlohmann/json.hpp>

#include "cellsched/cell.hpp"
#include "cellsched/ga/settings.hpp"

namespace cellsched::io {

/// The config of a cell: robots by built-in model name with explicit overrides only where they
/// differ from that model (or by `opw` with limits and speeds where the kinematics differ), tasks
/// with id, xyz, rpy_deg and dwell_s, and the collision block. Angles in degrees,
/// chosen so that reading them back gives the same radians wherever a double allows it.
nlohmann::json cell_to_json(const Cell& cell);
/// cell_to_json with the `search` block of these settings.
nlohmann::json config_to_json(const Cell& cell, const ga::SearchSettings& search);

/// Degrees for an angle in radians such that `deg · (π/180)` gives `rad` back exactly where some
/// double does (else to the nearest double), preferring the shortest decimal (so
/// 0.5235987755982988 rad becomes 30).
double exact_degrees(double rad) noexcept;

}  // namespace cellsched::io
