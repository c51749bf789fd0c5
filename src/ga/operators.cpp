#include "cellsched/ga/operators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cellsched/kinematics.hpp"

namespace cellsched::ga {

namespace {

/// All three bits of a cfg gene.
constexpr unsigned kGeneMask = (1u << kGeneBits) - 1;

}  // namespace

int binary_bit(const Chromosome& c, int i) noexcept {
  const int cfg_bits = kGeneBits * static_cast<int>(c.cfg.size());
  if (i < cfg_bits) {
    const int gene = i / kGeneBits;
    const int bit_from_top = i % kGeneBits;
    return (c.cfg[gene] >> (kGeneBits - 1 - bit_from_top)) & 1;
  }
  const int split_genes = static_cast<int>(c.split.size());
  if (i < cfg_bits + split_genes) return c.split[i - cfg_bits];
  return c.priority[i - cfg_bits - split_genes];
}

bool is_valid(const Chromosome& c, int n_tasks, int n_robots) noexcept {
  if (n_tasks < 2 || n_robots < kMinRobots || n_robots > kMaxRobots) return false;
  const auto n = static_cast<std::size_t>(n_tasks);
  const SplitShape shape = split_shape(n_robots, n_tasks);
  if (c.seq.size() != n || c.cfg.size() != n ||
      c.split.size() != static_cast<std::size_t>(shape.length))
    return false;
  std::vector<std::uint8_t> seen(n, 0);
  for (int task : c.seq) {
    if (task < 0 || task >= n_tasks || seen[task]) return false;
    seen[task] = 1;
  }
  for (std::uint8_t g : c.cfg)
    if (g >= kConfigs) return false;
  for (std::uint8_t b : c.split)
    if (b >= shape.values) return false;
  if (!c.priority.empty() && c.priority.size() + 1 != static_cast<std::size_t>(n_robots))
    return false;
  for (std::uint8_t g : c.priority)
    if (g >= shape.values) return false;
  return true;
}

void randomise(Chromosome& c, int n_tasks, Rng& rng, int n_robots, int priority_genes) {
  const auto n = static_cast<std::size_t>(n_tasks);
  c.seq.resize(n);
  for (int i = 0; i < n_tasks; ++i) c.seq[i] = i;
  for (int i = n_tasks - 1; i > 0; --i)  // Fisher–Yates
    std::swap(c.seq[i], c.seq[rng.below(static_cast<std::uint64_t>(i) + 1)]);
  c.cfg.resize(n);
  for (std::uint8_t& g : c.cfg) g = static_cast<std::uint8_t>(rng.below(kConfigs));
  const SplitShape shape = split_shape(n_robots, n_tasks);
  c.split.resize(static_cast<std::size_t>(shape.length));
  for (std::uint8_t& b : c.split)
    b = static_cast<std::uint8_t>(rng.below(static_cast<std::uint64_t>(shape.values)));
  c.priority.resize(static_cast<std::size_t>(priority_genes));
  for (std::uint8_t& g : c.priority)
    g = static_cast<std::uint8_t>(rng.below(static_cast<std::uint64_t>(shape.values)));
}

void order_crossover(std::span<const int> a, std::span<const int> b, int first, int last,
                     std::span<int> child, std::vector<std::uint8_t>& used) {
  const int n = static_cast<int>(a.size());
  if (used.size() < a.size()) used.resize(a.size());
  std::fill(used.begin(), used.begin() + n, std::uint8_t{0});
  for (int i = first; i <= last; ++i) {
    child[i] = a[i];
    used[a[i]] = 1;
  }
  int write = (last + 1) % n;
  for (int step = 1; step <= n; ++step) {
    const int task = b[(last + step) % n];
    if (used[task]) continue;
    child[write] = task;
    write = (write + 1) % n;
  }
}

void one_point_crossover(const Chromosome& a, const Chromosome& b, int cut, Chromosome& child_a,
                         Chromosome& child_b) noexcept {
  const int n = static_cast<int>(a.cfg.size());
  const int cfg_bits = kGeneBits * n;
  for (int g = 0; g < n; ++g) {
    const int start = g * kGeneBits;
    // Bits of this gene that lie before the cut come from the first parent.
    const int from_first = std::clamp(cut - start, 0, kGeneBits);
    const unsigned high = (kGeneMask << (kGeneBits - from_first)) & kGeneMask;
    child_a.cfg[g] = static_cast<std::uint8_t>((a.cfg[g] & high) | (b.cfg[g] & ~high & kGeneMask));
    child_b.cfg[g] = static_cast<std::uint8_t>((b.cfg[g] & high) | (a.cfg[g] & ~high & kGeneMask));
  }
  const int split_genes = static_cast<int>(a.split.size());
  for (int i = 0; i < split_genes; ++i) {
    const bool before_cut = cfg_bits + i < cut;
    child_a.split[i] = before_cut ? a.split[i] : b.split[i];
    child_b.split[i] = before_cut ? b.split[i] : a.split[i];
  }
  // `wait` mode: the priority genes follow the split (MODEL.md §5).
  const int priority_genes = static_cast<int>(a.priority.size());
  for (int i = 0; i < priority_genes; ++i) {
    const bool before_cut = cfg_bits + split_genes + i < cut;
    child_a.priority[i] = before_cut ? a.priority[i] : b.priority[i];
    child_b.priority[i] = before_cut ? b.priority[i] : a.priority[i];
  }
}

void crossover(const Chromosome& a, const Chromosome& b, Chromosome& child_a, Chromosome& child_b,
               Rng& rng, std::vector<std::uint8_t>& used) {
  const int n = static_cast<int>(a.seq.size());
  int first = static_cast<int>(rng.below(n));
  int last = static_cast<int>(rng.below(n));
  if (first > last) std::swap(first, last);
  order_crossover(a.seq, b.seq, first, last, child_a.seq, used);
  order_crossover(b.seq, a.seq, first, last, child_b.seq, used);
  const int length = kGeneBits * n + static_cast<int>(a.split.size() + a.priority.size());
  const int cut = rng.between(1, length - 1);
  one_point_crossover(a, b, cut, child_a, child_b);
}

double inversion_probability(double mutation_rate, int n_tasks) noexcept {
  return 1.0 - std::pow(1.0 - mutation_rate, n_tasks);
}

void invert(std::vector<int>& seq, Rng& rng) noexcept {
  const int n = static_cast<int>(seq.size());
  if (n < 2) return;
  int i = static_cast<int>(rng.below(n));
  int j = static_cast<int>(rng.below(n - 1));
  if (j >= i) ++j;  // distinct from i, uniform over the other n − 1 positions
  if (i > j) std::swap(i, j);
  std::reverse(seq.begin() + i, seq.begin() + j + 1);
}

int mutate(Chromosome& c, double rate, double inversion_p, Rng& rng, int split_values) noexcept {
  int changed = 0;
  if (rng.bernoulli(inversion_p)) {
    invert(c.seq, rng);
    ++changed;
  }
  for (std::uint8_t& g : c.cfg) {
    if (rng.bernoulli(rate)) {
      g = static_cast<std::uint8_t>(rng.below(kConfigs));
      ++changed;
    }
  }
  for (std::uint8_t& bit : c.split) {
    if (rng.bernoulli(rate)) {
      bit = static_cast<std::uint8_t>(rng.below(static_cast<std::uint64_t>(split_values)));
      ++changed;
    }
  }
  for (std::uint8_t& g : c.priority) {  // `wait` mode only: as a split gene
    if (rng.bernoulli(rate)) {
      g = static_cast<std::uint8_t>(rng.below(static_cast<std::uint64_t>(split_values)));
      ++changed;
    }
  }
  return changed;
}

BreedingCounts breed_pair(const Chromosome& a, const Chromosome& b, Chromosome& child_a,
                          Chromosome& child_b, double crossover_rate, double mutation_rate,
                          double inversion_p, Rng& rng, std::vector<std::uint8_t>& scratch,
                          int split_values) {
  BreedingCounts counts;
  counts.pairs = 1;
  child_a = a;  // copies, or the sizes crossover needs (it overwrites every gene)
  child_b = b;
  if (rng.bernoulli(crossover_rate)) {
    crossover(a, b, child_a, child_b, rng, scratch);
    counts.crossovers = 1;
  }
  counts.mutations += mutate(child_a, mutation_rate, inversion_p, rng, split_values);
  counts.mutations += mutate(child_b, mutation_rate, inversion_p, rng, split_values);
  return counts;
}

BreedingCounts breed(std::span<const Chromosome> population, std::span<const int> parents,
                     std::span<Chromosome> children, double crossover_rate, double mutation_rate,
                     double inversion_p, Rng& rng, std::vector<std::uint8_t>& scratch,
                     int split_values) {
  BreedingCounts counts;
  const std::size_t p = parents.size();
  for (std::size_t i = 0; i + 1 < p; i += 2) {
    const BreedingCounts c =
        breed_pair(population[parents[i]], population[parents[i + 1]], children[i], children[i + 1],
                   crossover_rate, mutation_rate, inversion_p, rng, scratch, split_values);
    counts.pairs += c.pairs;
    counts.crossovers += c.crossovers;
    counts.mutations += c.mutations;
  }
  if (p % 2 == 1) {
    children[p - 1] = population[parents[p - 1]];
    counts.mutations += mutate(children[p - 1], mutation_rate, inversion_p, rng, split_values);
  }
  return counts;
}

double fitness(double objective) noexcept {
  if (std::isnan(objective)) return 0.0;
  if (objective == std::numeric_limits<double>::infinity()) return 0.0;
  return 1.0 / std::max(objective, kMinObjective);
}

void RouletteWheel::build(std::span<const double> objectives) {
  const std::size_t n = objectives.size();
  cumulative_.resize(n);
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) total += fitness(objectives[i]);
  uniform_ = !(total > 0.0) || !std::isfinite(total);
  if (uniform_) return;
  double running = 0.0;
  last_positive_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double p = fitness(objectives[i]) / total;
    running += p;
    cumulative_[i] = running;
    if (p > 0.0) last_positive_ = static_cast<int>(i);
  }
}

int RouletteWheel::spin(Rng& rng) const noexcept {
  const int n = static_cast<int>(cumulative_.size());
  if (uniform_) return static_cast<int>(rng.below(n));
  const double u = rng.uniform() * cumulative_.back();
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
  const int i = static_cast<int>(it - cumulative_.begin());
  return std::min(i, last_positive_);
}

double RouletteWheel::probability(int i) const noexcept {
  if (uniform_) return 1.0 / static_cast<double>(cumulative_.size());
  return cumulative_[i] - (i > 0 ? cumulative_[i - 1] : 0.0);
}

}  // namespace cellsched::ga
