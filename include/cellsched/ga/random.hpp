// The search's own random numbers: xoshiro256** seeded through splitmix64, with hand-written
// mappings to ranges, so that a seed gives the same run with every compiler and standard library.
#pragma once

#include <array>
#include <cstdint>

namespace cellsched::ga {

/// One step of splitmix64 (Steele, Lea, Flood 2014): advances `state` and returns the next value.
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// xoshiro256** 1.0 (Blackman, Vigna 2018) with uniform integer, real and Bernoulli draws.
class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;

  /// State filled by splitmix64 from `seed`.
  explicit Rng(std::uint64_t seed = 0) noexcept;
  /// Stream `index` of `seed`: its generator after `index` jumps of 2^128 steps (no overlap).
  static Rng stream(std::uint64_t seed, std::uint64_t index) noexcept;
  /// Generator of item `index` under `key`, seeded from both: same draws in any order or thread.
  static Rng keyed(std::uint64_t key, std::uint64_t index) noexcept;

  /// Next 64 random bits.
  std::uint64_t next() noexcept;
  /// Uniform integer in [0, n), n ≥ 1 (Lemire's multiply-and-reject, unbiased).
  std::uint64_t below(std::uint64_t n) noexcept;
  /// Uniform int in [lo, hi], lo ≤ hi.
  int between(int lo, int hi) noexcept;
  /// Uniform real in [0, 1) with 53 random bits.
  double uniform() noexcept;
  /// True with probability p (p ≤ 0: never, p ≥ 1: always).
  bool bernoulli(double p) noexcept;
  /// Advances the generator by 2^128 steps.
  void jump() noexcept;

  /// The raw state (for checkpoints and tests).
  const State& state() const noexcept { return s_; }
  /// Restores a raw state; an all-zero state is replaced by the state of seed 0.
  void set_state(const State& s) noexcept;

 private:
  State s_{};
};

}  // namespace cellsched::ga
