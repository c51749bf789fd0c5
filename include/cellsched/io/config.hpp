// Reading and validating cell configs (docs/model.md §8). Every error names the file and the JSON
// path or task id.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/cell.hpp"
#include "cellsched/error.hpp"
#include "cellsched/ga/settings.hpp"

namespace cellsched::io {

/// A config file: the cell and the search settings of its `search` block.
struct Config {
  Cell cell;
  ga::SearchSettings search;
};

/// Parses and validates a config file. Throws InputError ("FILE: /json/path: what").
Config load_config(const std::string& path);
/// Parses and validates the text of a config; `source` names it in messages.
Config parse_config_text(const std::string& text, const std::string& source);
/// Validates an already parsed config; `source` names it in messages.
Config parse_config(const nlohmann::json& j, const std::string& source);

/// The cell of load_config(path).
Cell load_cell(const std::string& path);
/// The cell of parse_config_text(text, source).
Cell parse_cell_text(const std::string& text, const std::string& source);
/// The cell of parse_config(j, source).
Cell parse_cell(const nlohmann::json& j, const std::string& source);

}  // namespace cellsched::io
