// The one error type of the library (docs/architecture.md, "Errors"): bad user input with where it
// sits. Everything else that is thrown is a bug or the environment failing, and the CLI says so.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

namespace cellsched {

/// Where a bad input sits; every part is optional.
struct InputLocation {
  std::string file;            ///< the file (or source name, or "--flag"); empty: none
  std::string pointer;         ///< JSON pointer inside it ("/search/migrants"); empty: none
  std::optional<int> task_id;  ///< the task the value belongs to
};

/// A place in a file (or on a command-line option, named as the file), optionally at a pointer.
InputLocation at(std::string file, std::string pointer = {});

/// "FILE: /pointer: task id N: message", the parts that are empty left out.
std::string format_input_error(const InputLocation& where, const std::string& message);

/// Bad user input (a config, schedule, checkpoint or command-line value): what and where. Exit 2.
class InputError : public std::runtime_error {
 public:
  /// An error whose message already says where (or needs no place).
  explicit InputError(const std::string& message);
  InputError(InputLocation where, const std::string& message);

  const InputLocation& where() const noexcept { return where_; }
  /// The message without the location.
  const std::string& message() const noexcept { return message_; }
  /// The same error placed in `file`; an error that names a file already is returned as it is.
  InputError in_file(const std::string& file) const;
  /// The same error with `prefix` before its pointer (e.g. "/state" + "/islands/0").
  InputError under(const std::string& prefix) const;

 private:
  InputLocation where_;
  std::string message_;
};

}  // namespace cellsched
