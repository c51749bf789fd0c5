// JSON pointers (RFC 6901), shared by the config reader and the search-state reader.
#pragma once

#include <string>
#include <string_view>

namespace cellsched {

/// `key` escaped as one token of a JSON pointer (RFC 6901: "~" → "~0", "/" → "~1").
std::string escape_pointer_token(std::string_view key);

}  // namespace cellsched
