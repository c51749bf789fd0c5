// Reading JSON documents with clear errors, and writing them so that no reader ever sees a
// half-written file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cellsched/error.hpp"
#include "cellsched/json_pointer.hpp"

namespace cellsched::io {

/// Files larger than this are refused unread by read_json_file.
inline constexpr std::uintmax_t kMaxJsonFileBytes = 256u << 20;
/// JSON nested deeper than this is refused while parsing (docs/model.md §8, size limits).
inline constexpr std::size_t kMaxJsonDepth = 64;

/// "a number", "a string", …: the type of a JSON value, for messages.
std::string describe_type(const nlohmann::json& v);
/// A number for messages, with up to 12 significant digits.
std::string number_text(double x);

/// A top-level array whose length is checked while parsing (a huge one is refused unheld).
struct TopLevelArrayLimit {
  std::string_view key;          ///< key of the array in the top-level object, e.g. "tasks"
  std::size_t max_elements = 0;  ///< more elements than this are refused
  std::string_view what;         ///< plural noun for the message, e.g. "tasks"
  std::string_view why = {};     ///< optional reason for the limit, appended to the message
};

/// What read_json_file accepts besides valid JSON.
struct JsonFileLimits {
  std::uintmax_t max_bytes = kMaxJsonFileBytes;  ///< larger files are refused unread
  std::string_view kind = {};                    ///< "a cell config", named when too large
  std::optional<TopLevelArrayLimit> array = std::nullopt;  ///< checked while parsing
};

/// Reads and parses a JSON file with the checks of docs/model.md §8; InputError naming the path.
nlohmann::json read_json_file(const std::string& path, const JsonFileLimits& limits = {});

/// The parsing half of read_json_file: `text` with the same checks, messages naming `source`.
nlohmann::json parse_json_text(const std::string& text, const std::string& source,
                               const std::optional<TopLevelArrayLimit>& limit = std::nullopt);

/// Writes `j` to `path` atomically (docs/model.md §8, §9); InputError naming the path on failure.
void write_json_atomically(const std::string& path, const nlohmann::json& j);
/// The same for any text, written as given.
void write_text_atomically(const std::string& path, const std::string& text);
/// Refuses an unwritable output path before any work and removes its stale temporaries (§8, §9).
void check_output_path(const std::string& path);

}  // namespace cellsched::io
