#include "cellsched/ga/random.hpp"

namespace cellsched::ga {

namespace {

constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }

/// Jump polynomial of xoshiro256** for 2^128 steps (from the reference implementation).
constexpr std::array<std::uint64_t, 4> kJump = {0x180EC6D33CFD0ABAULL, 0xD5A61266F0C9392CULL,
                                                0xA9582618E03FC9AAULL, 0x39ABDC4529B1661CULL};

/// 128-bit product for Lemire's method (__extension__ keeps -Wpedantic quiet).
__extension__ using U128 = unsigned __int128;

/// 2^-53: maps the top 53 bits of a draw onto [0, 1).
constexpr double kUnitScale = 1.0 / 9007199254740992.0;

}  // namespace

Rng::Rng(std::uint64_t seed) noexcept {
  std::uint64_t sm = seed;
  for (std::uint64_t& word : s_) word = splitmix64(sm);
}

Rng Rng::stream(std::uint64_t seed, std::uint64_t index) noexcept {
  Rng r(seed);
  for (std::uint64_t i = 0; i < index; ++i) r.jump();
  return r;
}

Rng Rng::keyed(std::uint64_t key, std::uint64_t index) noexcept {
  std::uint64_t k = key, i = index;
  const std::uint64_t mixed = splitmix64(k) ^ splitmix64(i) * 0xD1B54A32D192ED03ULL;
  return Rng(mixed);
}

std::uint64_t Rng::next() noexcept {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

std::uint64_t Rng::below(std::uint64_t n) noexcept {
  // Lemire, "Fast random integer generation in an interval" (2019).
  U128 m = static_cast<U128>(next()) * n;
  std::uint64_t low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<U128>(next()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

int Rng::between(int lo, int hi) noexcept {
  const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo) + 1;
  return static_cast<int>(lo + static_cast<std::int64_t>(below(span)));
}

double Rng::uniform() noexcept { return static_cast<double>(next() >> 11) * kUnitScale; }

bool Rng::bernoulli(double p) noexcept {
  if (p <= 0.0) return false;
  if (p >= 1.0) return true;
  return uniform() < p;
}

void Rng::jump() noexcept {
  State t{};
  for (std::uint64_t word : kJump) {
    for (int b = 0; b < 64; ++b) {
      if (word & (std::uint64_t{1} << b)) {
        for (int i = 0; i < 4; ++i) t[i] ^= s_[i];
      }
      next();
    }
  }
  s_ = t;
}

void Rng::set_state(const State& s) noexcept {
  if (s[0] == 0 && s[1] == 0 && s[2] == 0 && s[3] == 0) {
    *this = Rng(0);
    return;
  }
  s_ = s;
}

}  // namespace cellsched::ga
