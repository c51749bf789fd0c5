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
/// JSON nested deeper than this is refused while parsing (results are 6 levels deep), so that no
/// recursive walk of a document (copy, comparison, dump) can exhaust the stack.
inline constexpr std::size_t kMaxJsonDepth = 64;

/// "a number", "a string", …: the type of a JSON value, for messages.
std::string describe_type(const nlohmann::json& v);
/// A number for messages, with up to 12 significant digits.
std::string number_text(double x);

/// A top-level array whose length is checked while parsing, so that a huge one is refused before
/// it is held in memory.
struct TopLevelArrayLimit {
  std::string_view key;          ///< key of the array in the top-level object, e.g. "tasks"
  std::size_t max_elements = 0;  ///< more elements than this are refused
  std::string_view what;         ///< plural noun for the message, e.g. "tasks"
  std::string_view why = {};     ///< optional reason for the limit, appended to the message
};

/// What read_json_file accepts besides valid JSON.
struct JsonFileLimits {
  std::uintmax_t max_bytes = kMaxJsonFileBytes;     ///< larger files are refused unread
  std::string_view kind = {};                       ///< "a cell config", named when too large
  std::optional<TopLevelArrayLimit> array = std::nullopt;  ///< checked while parsing
};

/// Reads and parses a JSON file. Throws InputError naming the path when it is missing, a
/// directory, unreadable or too large, on a syntax error ("PATH: line L, column C: …") and on a key
/// given twice in one object ("PATH: /json/pointer: duplicate key …").
nlohmann::json read_json_file(const std::string& path, const JsonFileLimits& limits = {});

/// The parsing half of read_json_file: `text` parsed with the same checks and messages, `source`
/// naming it; with `limit`, also "SOURCE: /KEY: too many WHAT: more than MAX".
nlohmann::json parse_json_text(const std::string& text, const std::string& source,
                               const std::optional<TopLevelArrayLimit>& limit = std::nullopt);

/// Writes `j` (two-space indent, final newline; invalid UTF-8 in strings replaced by U+FFFD) to
/// `path` atomically: into a temporary file in the same directory, flushed to disk, then renamed
/// over `path`. Throws InputError naming the path when it cannot be written; the temporary file is
/// removed on every failure.
void write_json_atomically(const std::string& path, const nlohmann::json& j);
/// The same for any text, written as given.
void write_text_atomically(const std::string& path, const std::string& text);
/// Throws the InputError write_json_atomically (or write_text_atomically) would throw for `path` before it writes anything:
/// an empty or directory path, a missing directory, or one in which no file can be created (tried
/// with a temporary file that is removed again). Commands call it before their work, so that an
/// unwritable --out fails at once and leaves nothing behind. It also removes the temporary files
/// that earlier writers of `path` left when they were killed mid-write: those of processes that no
/// longer run, untouched for ten minutes.
void check_output_path(const std::string& path);

}  // namespace cellsched::io
