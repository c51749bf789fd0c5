// Checkpoint files of long searches (MODEL.md §9): the search state with the identity of the
// config and settings it belongs to, a format version and a checksum, so that a resumed run
// continues exactly the run that wrote it and anything else is refused with a clear error.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/cell.hpp"

namespace cellsched::io {

/// Value of the "format" key of a checkpoint file; the number is the format version.
inline constexpr const char* kCheckpointFormat = "cellsched.checkpoint/1";

/// Hash of the cell as parsed (its canonical config without the search block: io::cell_to_json).
std::string cell_hash(const Cell& cell);
/// Hash of the cell and the search settings that decide the result (Archipelago::settings()).
std::string config_hash(const Cell& cell, const nlohmann::json& settings);
/// Checksum of a checkpoint document: of its compact dump without the "checksum" key.
std::string checkpoint_checksum(const nlohmann::json& document);

/// The checkpoint document of a search state (docs/model.md §9, format).
nlohmann::json checkpoint_to_json(const Cell& cell, const nlohmann::json& settings,
                                  const std::string& seeded_from, nlohmann::json state);

/// What a checkpoint file gives back.
struct Checkpoint {
  nlohmann::json state;     ///< for ga::Archipelago::restore
  std::string seeded_from;  ///< "" when the run was not seeded
};

/// Reads a checkpoint and checks it against the cell and settings (docs/model.md §9); InputError.
Checkpoint load_checkpoint(const std::string& path, const Cell& cell,
                           const nlohmann::json& settings);

}  // namespace cellsched::io
