// Writing a cell as a config (MODEL.md §8) that io::parse_cell reads back to the same cell.
#pragma once

#include <nlohmann/json.hpp>

#include "cellsched/cell.hpp"
#include "cellsched/ga/settings.hpp"

namespace cellsched::io {

/// The canonical config of a cell, without `search` (docs/model.md §8, canonical config).
nlohmann::json cell_to_json(const Cell& cell);
/// cell_to_json with the `search` block of these settings.
nlohmann::json config_to_json(const Cell& cell, const ga::SearchSettings& search);

/// Degrees that give `rad` back exactly, the shortest decimal (docs/model.md §8, canonical config).
double exact_degrees(double rad) noexcept;

}  // namespace cellsched::io
