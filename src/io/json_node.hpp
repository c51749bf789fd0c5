// A value of a JSON document with its place (source, JSON pointer, task), whose checked reads
// throw InputError naming that place. Private to the io readers.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cellsched/error.hpp"
#include "cellsched/geometry.hpp"
#include "cellsched/io/files.hpp"

namespace cellsched::io {

using json = nlohmann::json;

/// A value in the document with its JSON pointer and, inside a task, the task it belongs to.
class Node {
 public:
  Node(const json& value, std::string pointer, const std::string& source,
       std::optional<int> task_id = std::nullopt)
      : value_(value), pointer_(std::move(pointer)), source_(source), task_id_(task_id) {}

  const json& value() const noexcept { return value_; }
  const std::string& pointer() const noexcept { return pointer_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(
        InputLocation{source_, pointer_.empty() ? std::string("/") : pointer_, task_id_}, what);
  }

  /// Same node, with the task it belongs to named in every message below it.
  Node about_task(int id) const { return Node(value_, pointer_, source_, id); }
  /// The node a key of this object would have, for messages about a key that may be absent.
  [[noreturn]] void fail_at(std::string_view key, const std::string& what) const {
    Node(value_, pointer_ + "/" + escape_pointer_token(key), source_, task_id_).fail(what);
  }

  bool has(const char* key) const { return value_.contains(key); }
  Node operator[](const char* key) const {
    return Node(value_.at(key), pointer_ + "/" + escape_pointer_token(key), source_, task_id_);
  }
  Node operator[](std::size_t i) const {
    return Node(value_.at(i), pointer_ + "/" + std::to_string(i), source_, task_id_);
  }
  std::size_t size() const noexcept { return value_.size(); }

  /// Requires an object whose keys are all in `allowed`.
  void expect_object(std::initializer_list<std::string_view> allowed) const {
    expect_object(std::span<const std::string_view>(allowed.begin(), allowed.size()));
  }
  void expect_object(std::span<const std::string_view> allowed) const {
    if (!value_.is_object()) fail("expected an object, got " + describe_type(value_));
    for (const auto& [key, _] : value_.items()) {
      bool known = false;
      for (std::string_view a : allowed) known = known || key == a;
      if (!known) {
        std::string names;
        for (std::string_view a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
        Node(value_[key], pointer_ + "/" + escape_pointer_token(key), source_, task_id_)
            .fail("unknown key \"" + key + "\" (allowed: " + names + ")");
      }
    }
  }

  /// Requires an array of exactly n elements (any n when n < 0).
  void expect_array(std::ptrdiff_t n, std::string_view what) const {
    if (!value_.is_array())
      fail("expected an array of " + (n >= 0 ? std::to_string(n) + " " : std::string()) +
           std::string(what) + ", got " + describe_type(value_));
    if (n >= 0 && static_cast<std::ptrdiff_t>(value_.size()) != n)
      fail("expected " + std::to_string(n) + " " + std::string(what) + ", got " +
           std::to_string(value_.size()));
  }

  double number() const {
    if (!value_.is_number()) fail("expected a number, got " + describe_type(value_));
    const double x = value_.get<double>();
    if (!std::isfinite(x)) fail("expected a finite number, got " + number_text(x));
    return x;
  }

  double number_at_least(double lo) const {
    const double x = number();
    if (x < lo) fail("expected a number ≥ " + number_text(lo) + ", got " + number_text(x));
    return x;
  }

  double positive() const {
    const double x = number();
    if (!(x > 0)) fail("expected a positive number, got " + number_text(x));
    return x;
  }

  double fraction() const {
    const double x = number();
    if (x < 0 || x > 1) fail("expected a number in [0, 1], got " + number_text(x));
    return x;
  }

  /// An integer in [lo, hi]; 3.0 is accepted, 3.5 is not.
  long long integer(long long lo, long long hi) const {
    if (!value_.is_number()) fail("expected an integer, got " + describe_type(value_));
    long long v;
    if (value_.is_number_unsigned()) {
      const auto u = value_.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<long long>::max()))
        fail("integer " + std::to_string(u) + " is too large");
      v = static_cast<long long>(u);
    } else if (value_.is_number_integer()) {
      v = value_.get<long long>();
    } else {
      const double x = value_.get<double>();
      if (!std::isfinite(x) || x != std::floor(x) || std::fabs(x) > 9.0e15)
        fail("expected an integer, got " + number_text(x));
      v = static_cast<long long>(x);
    }
    if (v < lo || v > hi)
      fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           std::to_string(v));
    return v;
  }

  std::uint64_t unsigned_integer() const {
    if (value_.is_number_unsigned()) return value_.get<std::uint64_t>();
    return static_cast<std::uint64_t>(integer(0, std::numeric_limits<long long>::max()));
  }

  bool boolean() const {
    if (!value_.is_boolean()) fail("expected true or false, got " + describe_type(value_));
    return value_.get<bool>();
  }

  std::string string(bool allow_empty = false) const {
    if (!value_.is_string()) fail("expected a string, got " + describe_type(value_));
    std::string s = value_.get<std::string>();
    if (!allow_empty && s.empty()) fail("expected a non-empty string");
    return s;
  }

  template <std::size_t N>
  std::array<double, N> numbers() const {
    expect_array(static_cast<std::ptrdiff_t>(N), "numbers");
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = (*this)[i].number();
    return out;
  }

  Vec3 vec3() const {
    const auto a = numbers<3>();
    return {a[0], a[1], a[2]};
  }

 private:
  const json& value_;
  std::string pointer_;
  const std::string& source_;
  std::optional<int> task_id_;
};

}  // namespace cellsched::io
