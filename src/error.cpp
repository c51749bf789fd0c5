#include "cellsched/error.hpp"

#include <utility>

namespace cellsched {

InputLocation at(std::string file, std::string pointer) {
  return {std::move(file), std::move(pointer), std::nullopt};
}

std::string format_input_error(const InputLocation& where, const std::string& message) {
  std::string text;
  const auto add = [&](const std::string& part) {
    if (part.empty()) return;
    text += part;
    text += ": ";
  };
  add(where.file);
  add(where.pointer);
  if (where.task_id) add("task id " + std::to_string(*where.task_id));
  return text + message;
}

InputError::InputError(const std::string& message) : InputError(InputLocation{}, message) {}

InputError::InputError(InputLocation where, const std::string& message)
    : std::runtime_error(format_input_error(where, message)),
      where_(std::move(where)),
      message_(message) {}

InputError InputError::in_file(const std::string& file) const {
  if (!where_.file.empty()) return *this;
  InputLocation where = where_;
  where.file = file;
  return {std::move(where), message_};
}

InputError InputError::under(const std::string& prefix) const {
  InputLocation where = where_;
  where.pointer = prefix + where.pointer;
  return {std::move(where), message_};
}

}  // namespace cellsched
