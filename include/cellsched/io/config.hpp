// Reading and validating cell configs (MODEL.md §8). Every error names the file and the JSON path
// or task id.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/cell.hpp"

namespace cellsched::io {

/// Bad user input: the message names what is wrong and where. The CLI exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses and validates a cell config file. Throws InputError ("FILE: /json/path: what").
Cell load_cell(const std::string& path);
/// Parses and validates the text of a config (as load_cell does after reading the file); `source`
/// names it in messages.
Cell parse_cell_text(const std::string& text, const std::string& source);
/// Validates an already parsed config; `source` names it in messages.
Cell parse_cell(const nlohmann::json& j, const std::string& source);

}  // namespace cellsched::io
