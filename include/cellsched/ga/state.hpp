// Search state as JSON, for checkpoints (MODEL.md §9): exact encodings of doubles and 64-bit words
// as hex strings, chromosomes and evaluations, and a checked reader whose every error names the
// JSON pointer of the bad value. Used by Island::save_state / restore_state and the archipelago.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cellsched/error.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/ga/random.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::ga::state {

using Json = nlohmann::json;

/// A double as C99 hex-float text ("0x1.8p+1", "-0x0p+0", "inf", "-inf", "nan"): exact.
Json real(double v);
/// A 64-bit word as "0x" and 16 hex digits.
Json word(std::uint64_t v);
/// An Rng's state as four words.
Json rng(const Rng& r);
/// {"seq": [...], "cfg": [...], "split": [...]}.
Json chromosome(const Chromosome& c);
/// {"objective", "cycle_time", "robot_cycle_time": [M], "collisions", "unreachable"}.
Json evaluation(const Evaluation& e, int n_robots = 2);

/// FNV-1a 64-bit hash of bytes (for checksums and config hashes; not cryptographic).
std::uint64_t fnv1a64(std::string_view bytes) noexcept;
/// "fnv1a64:" and 16 hex digits of fnv1a64(bytes).
std::string hash_text(std::string_view bytes);

/// Checked read access to a state document: InputError "/pointer: expected …" on a mismatch.
class Reader {
 public:
  explicit Reader(const Json& j, std::string pointer = "") : j_(&j), pointer_(std::move(pointer)) {}

  /// Member `key` of an object (missing: an error).
  Reader at(std::string_view key) const;
  /// Element i of an array.
  Reader at(std::size_t i) const;
  /// Length of an array.
  std::size_t size() const;
  /// Length of an array that must be exactly n.
  void expect_size(std::size_t n) const;
  /// True where this is an object holding `key`.
  bool has(std::string_view key) const;

  /// An integer in [lo, hi].
  std::int64_t integer(std::int64_t lo, std::int64_t hi) const;
  int int_in(int lo, int hi) const { return static_cast<int>(integer(lo, hi)); }
  bool boolean() const;
  std::string string() const;
  double real() const;
  std::uint64_t word() const;
  Rng rng() const;
  /// A chromosome that is valid for N tasks (seq a permutation, genes 0…7, N − 2 bits) and
  /// M robots, with `priority_genes` priority genes (`wait` mode, key `priority`).
  Chromosome chromosome(int n_tasks, int n_robots = 2, int priority_genes = 0) const;
  Evaluation evaluation(int n_robots = 2) const;

  const Json& json() const noexcept { return *j_; }
  const std::string& pointer() const noexcept { return pointer_; }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  const Json* j_;  ///< not owned: the document must outlive the reader
  std::string pointer_;
};

}  // namespace cellsched::ga::state
