// The paper's genetic operators (docs/model.md §6, paper §4.4): random chromosomes, roulette-wheel
// selection, OX and one-cut-point crossover, inversion and boundary mutation.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cellsched/ga/random.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::ga {

/// Bits of one cfg gene (eight configurations).
inline constexpr int kGeneBits = 3;

/// Length L of the binary part: 3N cfg bits, then the split genes (N − 2 bits for two robots),
/// then the priority genes (`wait` mode: M − 1).
constexpr int binary_length(int n_tasks, int n_robots = 2, int priority_genes = 0) noexcept {
  return kGeneBits * n_tasks + split_shape(n_robots, n_tasks).length + priority_genes;
}
/// Bit i of the cfg bits, or split gene i − 3N after them (a bit for two robots), or the priority
/// gene after those.
int binary_bit(const Chromosome& c, int i) noexcept;

/// True when c is a chromosome for N tasks and M robots: seq a permutation of 0…N−1, N genes in
/// 0…7, the split of split_shape(M, N), and no priority genes or M − 1 with the split's values.
bool is_valid(const Chromosome& c, int n_tasks, int n_robots = 2) noexcept;

/// Overwrites c with a uniformly random chromosome for N ≥ 2 tasks (reusing its storage), with
/// `priority_genes` priority genes (priority_length: M − 1 in `wait` mode) drawn after the split.
void randomise(Chromosome& c, int n_tasks, Rng& rng, int n_robots = 2, int priority_genes = 0);

/// OX crossover of a and b keeping a[first…last], first ≤ last < N; `used`: scratch of N entries.
void order_crossover(std::span<const int> a, std::span<const int> b, int first, int last,
                     std::span<int> child, std::vector<std::uint8_t>& used);

/// One-cut-point crossover of the binary parts at 0 < cut < L (only cfg and split are set); for
/// M > 2 robots the split genes count one position each.
void one_point_crossover(const Chromosome& a, const Chromosome& b, int cut, Chromosome& child_a,
                         Chromosome& child_b) noexcept;

/// The paper's crossover of a and b into two children that already have the parents' sizes.
void crossover(const Chromosome& a, const Chromosome& b, Chromosome& child_a, Chromosome& child_b,
               Rng& rng, std::vector<std::uint8_t>& used);

/// Probability that a chromosome's seq is inverted: 1 − (1 − rate)^N.
double inversion_probability(double mutation_rate, int n_tasks) noexcept;

/// Inversion: reverses seq[i…j] between two distinct random positions i < j.
void invert(std::vector<int>& seq, Rng& rng) noexcept;

/// The paper's mutation of c; returns the number of events (an inversion or a redrawn gene).
/// Split genes are redrawn in 0…values−1 (split_shape: 2 for two robots, else M).
int mutate(Chromosome& c, double rate, double inversion_p, Rng& rng, int split_values = 2) noexcept;

/// What one breeding step did, for tests and statistics.
struct BreedingCounts {
  int pairs = 0;       ///< parent pairs formed
  int crossovers = 0;  ///< pairs that were crossed
  int mutations = 0;   ///< mutation events over all children (see mutate)
};

/// One pair's two children: crossed with probability `crossover_rate` or copied, then mutated.
BreedingCounts breed_pair(const Chromosome& a, const Chromosome& b, Chromosome& child_a,
                          Chromosome& child_b, double crossover_rate, double mutation_rate,
                          double inversion_p, Rng& rng, std::vector<std::uint8_t>& scratch,
                          int split_values = 2);

/// One generation's children (as many as `parents`, indices into `population`), pair by pair.
BreedingCounts breed(std::span<const Chromosome> population, std::span<const int> parents,
                     std::span<Chromosome> children, double crossover_rate, double mutation_rate,
                     double inversion_p, Rng& rng, std::vector<std::uint8_t>& scratch,
                     int split_values = 2);

/// Fitness F = 1/E (Eq. 8) for selection: E ≤ kMinObjective counts as kMinObjective, E = ∞ gives 0.
double fitness(double objective) noexcept;
/// Smallest objective the fitness distinguishes (keeps F finite when E = 0).
inline constexpr double kMinObjective = 1e-12;

/// Roulette-wheel selection with probabilities F_i / Σ F (uniform where Σ F is not positive).
class RouletteWheel {
 public:
  /// Builds the wheel for the population's objectives E_i.
  void build(std::span<const double> objectives);
  /// Index of one selected member.
  int spin(Rng& rng) const noexcept;
  /// Selection probability of member i.
  double probability(int i) const noexcept;

 private:
  std::vector<double> cumulative_;  ///< running sums of F_i / Σ F
  int last_positive_ = 0;           ///< last member with positive probability
  bool uniform_ = false;
};

}  // namespace cellsched::ga
