// The paper's genetic operators (MODEL.md §6, paper §4.4): random initial chromosomes,
// roulette-wheel selection on normalised fitness 1/E, OX crossover on the sequence, one-cut-point
// crossover on the binary part, inversion and boundary mutation.
//
// The binary part is one bit string of L = 3N + (N − 2) bits: the cfg genes, each written most
// significant bit first (gene 3 = 011, as in the paper's example), then the split bits.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cellsched/ga/random.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::ga {

/// Bits of one cfg gene (eight configurations).
inline constexpr int kGeneBits = 3;

/// Length L of the binary part for N tasks: 3N cfg bits then N − 2 split bits.
constexpr int binary_length(int n_tasks) noexcept { return kGeneBits * n_tasks + (n_tasks - 2); }
/// Bit i (0…L−1) of the binary part.
int binary_bit(const Chromosome& c, int i) noexcept;

/// True when c is a chromosome for N tasks: seq a permutation of 0…N−1, N genes in 0…7, N − 2 bits.
bool is_valid(const Chromosome& c, int n_tasks) noexcept;

/// Overwrites c with a uniformly random chromosome for N ≥ 2 tasks (reusing its storage).
void randomise(Chromosome& c, int n_tasks, Rng& rng);

/// OX crossover (Davis 1985): child[first…last] = a[first…last]; the other positions, from
/// last + 1 onwards and wrapping, take b's tasks in b's order from last + 1 (wrapping), skipping
/// those of the slice. `used` is scratch of at least N entries. Requires first ≤ last < N.
void order_crossover(std::span<const int> a, std::span<const int> b, int first, int last,
                     std::span<int> child, std::vector<std::uint8_t>& used);

/// One-cut-point crossover of the binary parts: child_a takes bits [0, cut) from a and [cut, L)
/// from b, child_b the opposite. Requires 0 < cut < L. Only cfg and split of the children change.
void one_point_crossover(const Chromosome& a, const Chromosome& b, int cut, Chromosome& child_a,
                         Chromosome& child_b) noexcept;

/// The paper's crossover of two parents into two children: OX on seq with two random cut points
/// (the same slice for both children, child_a keeping a's slice) and one-cut-point crossover on the
/// binary part at a random cut in 1…L−1. The children must already have the parents' sizes.
void crossover(const Chromosome& a, const Chromosome& b, Chromosome& child_a, Chromosome& child_b,
               Rng& rng, std::vector<std::uint8_t>& used);

/// Probability that a chromosome's seq is inverted: 1 − (1 − rate)^N.
double inversion_probability(double mutation_rate, int n_tasks) noexcept;

/// Inversion: reverses seq[i…j] between two distinct random positions i < j.
void invert(std::vector<int>& seq, Rng& rng) noexcept;

/// The paper's mutation: inversion of seq with probability `inversion_p`, then boundary mutation
/// of each binary gene with probability `rate` (a cfg gene becomes a random 0…7, a split bit a
/// random 0/1). Returns the number of mutation events (an inversion or a redrawn gene).
int mutate(Chromosome& c, double rate, double inversion_p, Rng& rng) noexcept;

/// What one breeding step did, for tests and statistics.
struct BreedingCounts {
  int pairs = 0;       ///< parent pairs formed
  int crossovers = 0;  ///< pairs that were crossed
  int mutations = 0;   ///< mutation events over all children (see mutate)
};

/// One pair's offspring: with probability `crossover_rate` the paper's crossover of a and b,
/// copies of them otherwise; then both children are mutated.
BreedingCounts breed_pair(const Chromosome& a, const Chromosome& b, Chromosome& child_a,
                          Chromosome& child_b, double crossover_rate, double mutation_rate,
                          double inversion_p, Rng& rng, std::vector<std::uint8_t>& scratch);

/// One generation's children from the selected parents (indices into `population`): pairs
/// (0, 1), (2, 3), … go through breed_pair in order, an odd last parent is copied and mutated.
/// `children` has the parents' count.
BreedingCounts breed(std::span<const Chromosome> population, std::span<const int> parents,
                     std::span<Chromosome> children, double crossover_rate, double mutation_rate,
                     double inversion_p, Rng& rng, std::vector<std::uint8_t>& scratch);

/// Fitness F = 1/E (Eq. 8) for selection: E ≤ kMinObjective counts as kMinObjective, E = ∞ gives 0.
double fitness(double objective) noexcept;
/// Smallest objective the fitness distinguishes (keeps F finite when E = 0).
inline constexpr double kMinObjective = 1e-12;

/// Roulette-wheel selection with probabilities F_i / Σ F (fitness normalised over the population).
/// Where no member has positive finite fitness the wheel is uniform.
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
