#include "cellsched/random_key.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace cellsched {

namespace {

/// Genes per visit (configurations 0…7) and the split key's threshold for a 1 bit.
constexpr int kGenes = 8;
constexpr double kSplitThreshold = 0.5;

/// x clamped to [0, 1]; NaN gives 0.
double clamp_key(double x) noexcept { return x >= 0.0 ? std::min(x, 1.0) : 0.0; }

void check_tasks(int n_tasks, int n_robots) {
  if (n_tasks < 2)
    throw std::invalid_argument("random keys: need at least 2 tasks, got " +
                                std::to_string(n_tasks));
  if (n_robots < kMinRobots || n_robots > kMaxRobots)
    throw std::invalid_argument("random keys: need 2 to 8 robots, got " + std::to_string(n_robots));
}

}  // namespace

std::size_t random_key_dimension(int n_tasks, int n_robots) {
  check_tasks(n_tasks, n_robots);
  return 2 * static_cast<std::size_t>(n_tasks) +
         static_cast<std::size_t>(split_shape(n_robots, n_tasks).length);
}

void decode_random_keys(std::span<const double> keys, int n_tasks, Chromosome& out, int n_robots) {
  const std::size_t dimension = random_key_dimension(n_tasks, n_robots);
  if (keys.size() != dimension)
    throw std::invalid_argument("random keys: " + std::to_string(n_tasks) + " tasks need " +
                                std::to_string(dimension) + " keys, got " +
                                std::to_string(keys.size()));
  const auto n = static_cast<std::size_t>(n_tasks);
  out.seq.resize(n);
  std::iota(out.seq.begin(), out.seq.end(), 0);
  // Stable on clamped keys: a strict weak order even with NaN, ties keep index order.
  std::stable_sort(out.seq.begin(), out.seq.end(), [&](int a, int b) {
    return clamp_key(keys[static_cast<std::size_t>(a)]) <
           clamp_key(keys[static_cast<std::size_t>(b)]);
  });
  out.cfg.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int g = static_cast<int>(std::floor(kGenes * clamp_key(keys[n + i])));
    out.cfg[i] = static_cast<std::uint8_t>(std::min(g, kGenes - 1));
  }
  if (n_robots == 2) {
    out.split.resize(n - 2);
    for (std::size_t j = 0; j + 2 < n; ++j)
      out.split[j] = clamp_key(keys[2 * n + j]) >= kSplitThreshold ? 1 : 0;
    return;
  }
  out.split.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const int g = static_cast<int>(std::floor(n_robots * clamp_key(keys[2 * n + j])));
    out.split[j] = static_cast<std::uint8_t>(std::min(g, n_robots - 1));
  }
}

Chromosome decode_random_keys(std::span<const double> keys, int n_tasks, int n_robots) {
  Chromosome c;
  decode_random_keys(keys, n_tasks, c, n_robots);
  return c;
}

std::vector<double> encode_random_keys(const Chromosome& c, int n_robots) {
  const std::size_t n = c.seq.size();
  check_tasks(static_cast<int>(n), n_robots);
  std::vector<bool> seen(n, false);
  for (int task : c.seq) {
    if (task < 0 || static_cast<std::size_t>(task) >= n || seen[static_cast<std::size_t>(task)])
      throw std::invalid_argument("random keys: seq is not a permutation of 0…" +
                                  std::to_string(n - 1));
    seen[static_cast<std::size_t>(task)] = true;
  }
  if (c.cfg.size() != n)
    throw std::invalid_argument("random keys: cfg has " + std::to_string(c.cfg.size()) +
                                " genes, seq " + std::to_string(n) + " tasks");
  const SplitShape shape = split_shape(n_robots, static_cast<int>(n));
  if (c.split.size() != static_cast<std::size_t>(shape.length))
    throw std::invalid_argument("random keys: split has " + std::to_string(c.split.size()) +
                                " genes, " + std::to_string(n) + " tasks and " +
                                std::to_string(n_robots) + " robots need " +
                                std::to_string(shape.length));
  std::vector<double> keys(random_key_dimension(static_cast<int>(n), n_robots));
  const double nd = static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    keys[static_cast<std::size_t>(c.seq[i])] = (static_cast<double>(i) + 0.5) / nd;
    if (c.cfg[i] >= kGenes)
      throw std::invalid_argument("random keys: cfg[" + std::to_string(i) +
                                  "] = " + std::to_string(c.cfg[i]) + " is not a gene 0…7");
    keys[n + i] = (c.cfg[i] + 0.5) / kGenes;
  }
  for (std::size_t j = 0; j < static_cast<std::size_t>(shape.length); ++j) {
    if (c.split[j] >= shape.values)
      throw std::invalid_argument("random keys: split[" + std::to_string(j) +
                                  "] = " + std::to_string(c.split[j]) + " is not a gene 0…" +
                                  std::to_string(shape.values - 1));
    // (2b + 1)/4 for a split bit b, (g + ½)/M for a robot gene g: the middle of its key range.
    keys[2 * n + j] = (2.0 * c.split[j] + 1.0) / (2.0 * shape.values);
  }
  return keys;
}

}  // namespace cellsched
