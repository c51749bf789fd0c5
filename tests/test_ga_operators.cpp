// The search's random numbers and the paper's genetic operators (MODEL.md §6): known answers,
// invariants over seeded random cases, and rates checked statistically.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "cellsched/ga/operators.hpp"
#include "cellsched/ga/random.hpp"
#include "cellsched/ga/stopping.hpp"
#include "cellsched/ga/topology.hpp"

namespace cellsched::ga {
namespace {

/// Deviation allowed between an observed and an expected frequency, in standard errors.
constexpr double kSigmas = 5.0;

/// |observed − p| within kSigmas standard errors of a binomial proportion over n trials.
void expect_rate(double observed, double p, double n, const char* what) {
  const double se = std::sqrt(p * (1 - p) / n);
  EXPECT_NEAR(observed, p, kSigmas * se + 1e-12) << what;
}

bool is_permutation_of_range(const std::vector<int>& seq) {
  std::vector<int> sorted = seq;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < static_cast<int>(sorted.size()); ++i)
    if (sorted[i] != i) return false;
  return true;
}

Chromosome random_chromosome(int n, Rng& rng) {
  Chromosome c;
  randomise(c, n, rng);
  return c;
}

// --- random numbers ---

TEST(Rng, SplitMix64MatchesPublishedSequence) {
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(splitmix64(state), 0x6E789E6AA1B965F4ULL);
}

TEST(Rng, Xoshiro256StarStarMatchesReferenceVector) {
  Rng rng;
  rng.set_state({1, 2, 3, 4});
  EXPECT_EQ(rng.next(), 11520ULL);
  EXPECT_EQ(rng.next(), 0ULL);
  EXPECT_EQ(rng.next(), 1509978240ULL);
  EXPECT_EQ(rng.next(), 1215971899390074240ULL);
}

TEST(Rng, SeedingAndStreamsAreFixed) {
  Rng a(0);
  EXPECT_EQ(a.state()[0], 0xE220A8397B1DCDAFULL);  // state filled by splitmix64 of the seed
  EXPECT_EQ(a.next(), 0x99EC5F36CB75F2B4ULL);
  Rng s = Rng::stream(42, 1);
  EXPECT_EQ(s.next(), 0x50086EF83CBF4F4AULL);
  EXPECT_EQ(s.next(), 0xBA285EC21347D703ULL);
  Rng z = Rng::stream(42, 0);
  Rng r42(42);
  EXPECT_EQ(z.next(), r42.next());
  Rng j(42);
  j.jump();
  j.jump();
  Rng s2 = Rng::stream(42, 2);
  EXPECT_EQ(j.state(), s2.state());
}

TEST(Rng, KeyedStreamsAreFixedAndDistinct) {
  Rng a = Rng::keyed(123, 4), b = Rng::keyed(123, 4);
  EXPECT_EQ(a.state(), b.state());
  std::set<std::uint64_t> first;
  for (std::uint64_t key : {0ULL, 1ULL, 123ULL})
    for (std::uint64_t i = 0; i < 200; ++i) first.insert(Rng::keyed(key, i).next());
  EXPECT_EQ(first.size(), 600u);
}

TEST(Rng, BelowIsUniformAndInRange) {
  Rng rng(7);
  constexpr int kBins = 7;
  constexpr int kDraws = 70000;
  std::vector<int> count(kBins, 0);
  for (int i = 0; i < kDraws; ++i) {
    const auto x = rng.below(kBins);
    ASSERT_LT(x, static_cast<std::uint64_t>(kBins));
    ++count[x];
  }
  double chi2 = 0;
  const double expected = static_cast<double>(kDraws) / kBins;
  for (int c : count) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 22.46);  // χ²(6) at p = 0.001
  for (int i = 0; i < 1000; ++i) {
    const int v = rng.between(-3, 2);
    ASSERT_GE(v, -3);
    ASSERT_LE(v, 2);
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  EXPECT_EQ(rng.below(1), 0u);
  EXPECT_FALSE(rng.bernoulli(0.0));
  EXPECT_TRUE(rng.bernoulli(1.0));
}

// --- chromosomes ---

TEST(Operators, BinaryPartIsCfgBitsMostSignificantFirstThenSplit) {
  Chromosome c{{0, 1, 2, 3}, {3, 6, 5, 7}, {1, 0}, {}};  // the paper's genes 011 110 101 111
  ASSERT_EQ(binary_length(4), 14);
  const std::vector<int> expected = {0, 1, 1, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1, 0};
  for (int i = 0; i < 14; ++i) EXPECT_EQ(binary_bit(c, i), expected[i]) << i;
}

TEST(Operators, RandomChromosomesAreValidAndPermutationsUniform) {
  Rng rng(3);
  std::map<std::vector<int>, int> perms;
  constexpr int kTrials = 6000;
  for (int t = 0; t < kTrials; ++t) {
    const Chromosome c = random_chromosome(3, rng);
    ASSERT_TRUE(is_valid(c, 3));
    ++perms[c.seq];
  }
  ASSERT_EQ(perms.size(), 6u);
  for (const auto& [seq, count] : perms)
    expect_rate(count / double(kTrials), 1.0 / 6, kTrials, "perm");
  for (int n : {2, 5, 18, 40}) {
    const Chromosome c = random_chromosome(n, rng);
    EXPECT_TRUE(is_valid(c, n));
    EXPECT_GE(c.n1(), 1);
    EXPECT_LE(c.n1(), n - 1);
  }
  Chromosome bad = random_chromosome(5, rng);
  bad.seq[0] = bad.seq[1];
  EXPECT_FALSE(is_valid(bad, 5));
  EXPECT_FALSE(is_valid(random_chromosome(5, rng), 6));
}

TEST(Operators, OrderCrossoverKnownAnswer) {
  // Michalewicz, "Genetic Algorithms + Data Structures = Evolution Programs", OX example
  // (tasks 1…9 shifted to 0…8): cut points after positions 3 and 7.
  const std::vector<int> p1 = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<int> p2 = {3, 4, 1, 0, 7, 6, 5, 8, 2};
  std::vector<int> child(9);
  std::vector<std::uint8_t> used;
  order_crossover(p1, p2, 3, 6, child, used);
  EXPECT_EQ(child, (std::vector<int>{1, 0, 7, 3, 4, 5, 6, 8, 2}));
  order_crossover(p2, p1, 3, 6, child, used);
  EXPECT_EQ(child, (std::vector<int>{2, 3, 4, 0, 7, 6, 5, 8, 1}));
}

TEST(Operators, OrderCrossoverChildrenArePermutationsKeepingTheSlice) {
  Rng rng(11);
  std::vector<std::uint8_t> used;
  for (int trial = 0; trial < 5000; ++trial) {
    const int n = 2 + static_cast<int>(rng.below(30));
    const Chromosome a = random_chromosome(n, rng), b = random_chromosome(n, rng);
    int first = static_cast<int>(rng.below(n)), last = static_cast<int>(rng.below(n));
    if (first > last) std::swap(first, last);
    std::vector<int> child(n);
    order_crossover(a.seq, b.seq, first, last, child, used);
    ASSERT_TRUE(is_permutation_of_range(child));
    for (int i = first; i <= last; ++i) ASSERT_EQ(child[i], a.seq[i]);
    // Outside the slice the tasks keep b's relative (cyclic) order.
    std::vector<int> rest_child, rest_b;
    std::set<int> slice(a.seq.begin() + first, a.seq.begin() + last + 1);
    for (int s = 1; s <= n; ++s) {
      const int cb = b.seq[(last + s) % n];
      if (!slice.count(cb)) rest_b.push_back(cb);
      if (s <= n - (last - first + 1)) rest_child.push_back(child[(last + s) % n]);
    }
    ASSERT_EQ(rest_child, rest_b);
  }
}

TEST(Operators, OnePointCrossoverSwapsTheBitStringsAtTheCut) {
  Rng rng(5);
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 2 + static_cast<int>(rng.below(20));
    const Chromosome a = random_chromosome(n, rng), b = random_chromosome(n, rng);
    const int cut = rng.between(1, binary_length(n) - 1);
    Chromosome ca = a, cb = b;
    one_point_crossover(a, b, cut, ca, cb);
    for (int i = 0; i < binary_length(n); ++i) {
      ASSERT_EQ(binary_bit(ca, i), binary_bit(i < cut ? a : b, i)) << "cut " << cut << " bit " << i;
      ASSERT_EQ(binary_bit(cb, i), binary_bit(i < cut ? b : a, i));
    }
    ASSERT_EQ(ca.seq, a.seq);  // the sequence is OX's job
  }
}

TEST(Operators, CrossoverAndMutationKeepChromosomesValid) {
  Rng rng(17);
  std::vector<std::uint8_t> used;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 2 + static_cast<int>(rng.below(25));
    const Chromosome a = random_chromosome(n, rng), b = random_chromosome(n, rng);
    Chromosome ca = a, cb = b;
    crossover(a, b, ca, cb, rng, used);
    mutate(ca, 0.2, 0.5, rng);
    mutate(cb, 0.2, 0.5, rng);
    for (const Chromosome* c : {&ca, &cb}) {
      ASSERT_TRUE(is_valid(*c, n));
      ASSERT_GE(c->n1(), 1);
      ASSERT_LE(c->n1(), n - 1);
    }
  }
}

TEST(Operators, InversionReversesOneSegmentOfAtLeastTwo) {
  Rng rng(23);
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 2 + static_cast<int>(rng.below(15));
    std::vector<int> seq(n);
    std::iota(seq.begin(), seq.end(), 0);
    std::vector<int> inverted = seq;
    invert(inverted, rng);
    int i = 0;
    while (i < n && inverted[i] == i) ++i;
    int j = n - 1;
    while (j >= 0 && inverted[j] == j) --j;
    ASSERT_LT(i, j);  // something changed, a segment of two or more
    for (int k = i; k <= j; ++k) ASSERT_EQ(inverted[k], i + j - k);
  }
}

TEST(Operators, InversionProbabilityIsOneMinusSurvivalOverNGenes) {
  EXPECT_DOUBLE_EQ(inversion_probability(0.004, 12), 1 - std::pow(0.996, 12));
  EXPECT_DOUBLE_EQ(inversion_probability(0.0, 12), 0.0);
  EXPECT_DOUBLE_EQ(inversion_probability(1.0, 3), 1.0);
}

TEST(Operators, MutationRatesAreHonoured) {
  // Observable effects: a redrawn cfg gene changes with probability 7/8, a redrawn split bit with
  // 1/2, an inversion always changes seq.
  Rng rng(29);
  constexpr int kN = 10;
  constexpr double kRate = 0.05;
  constexpr int kTrials = 40000;
  const double p_inv = inversion_probability(kRate, kN);
  long seq_changed = 0, cfg_changed = 0, split_changed = 0;
  for (int t = 0; t < kTrials; ++t) {
    const Chromosome before = random_chromosome(kN, rng);
    Chromosome c = before;
    mutate(c, kRate, p_inv, rng);
    seq_changed += c.seq != before.seq;
    for (int i = 0; i < kN; ++i) cfg_changed += c.cfg[i] != before.cfg[i];
    for (int i = 0; i < kN - 2; ++i) split_changed += c.split[i] != before.split[i];
  }
  expect_rate(seq_changed / double(kTrials), p_inv, kTrials, "inversion");
  expect_rate(cfg_changed / double(kTrials * kN), kRate * 7 / 8, kTrials * kN, "cfg gene");
  expect_rate(split_changed / double(kTrials * (kN - 2)), kRate / 2, kTrials * (kN - 2),
              "split bit");
}

TEST(Operators, PaperMutationRateOnAPopulation) {
  // The paper's 0.004 over many children of N = 12: inversion share 1 − 0.996^12 ≈ 4.7 %.
  Rng rng(31);
  constexpr int kN = 12;
  constexpr int kTrials = 60000;
  const double p_inv = inversion_probability(0.004, kN);
  long inverted = 0;
  for (int t = 0; t < kTrials; ++t) {
    Chromosome c = random_chromosome(kN, rng);
    const auto seq = c.seq;
    mutate(c, 0.004, p_inv, rng);
    inverted += c.seq != seq;
  }
  expect_rate(inverted / double(kTrials), p_inv, kTrials, "paper inversion");
}

TEST(Operators, CrossoverRateIsHonoured) {
  // Parents with no bit in common: a crossed child always mixes them (the cut lies in 1…L−1),
  // a copied one equals its parent.
  constexpr int kN = 9;
  Chromosome a{{}, std::vector<std::uint8_t>(kN, 0), std::vector<std::uint8_t>(kN - 2, 0), {}};
  Chromosome b{{}, std::vector<std::uint8_t>(kN, 7), std::vector<std::uint8_t>(kN - 2, 1), {}};
  for (int i = 0; i < kN; ++i) {
    a.seq.push_back(i);
    b.seq.push_back(kN - 1 - i);
  }
  const std::vector<Chromosome> population = {a, b};
  constexpr int kPairs = 20000;
  std::vector<int> parents;
  for (int i = 0; i < kPairs; ++i) {
    parents.push_back(0);
    parents.push_back(1);
  }
  std::vector<Chromosome> children(parents.size());
  std::vector<std::uint8_t> scratch;
  Rng rng(37);
  const BreedingCounts counts = breed(population, parents, children, 0.75, 0.0, 0.0, rng, scratch);
  EXPECT_EQ(counts.pairs, kPairs);
  EXPECT_EQ(counts.mutations, 0);
  int mixed = 0;
  for (int i = 0; i < kPairs; ++i) {
    const Chromosome& c = children[2 * i];
    const bool copy = c == a;
    mixed += !copy;
    ASSERT_TRUE(is_valid(c, kN));
  }
  EXPECT_EQ(mixed, counts.crossovers);
  expect_rate(mixed / double(kPairs), 0.75, kPairs, "crossover");
}

TEST(Operators, OddPopulationCopiesTheLastParent) {
  Rng rng(41);
  const std::vector<Chromosome> population = {random_chromosome(6, rng), random_chromosome(6, rng),
                                              random_chromosome(6, rng)};
  const std::vector<int> parents = {0, 1, 2};
  std::vector<Chromosome> children(3);
  std::vector<std::uint8_t> scratch;
  breed(population, parents, children, 1.0, 0.0, 0.0, rng, scratch);
  EXPECT_EQ(children[2], population[2]);
}

// --- selection ---

TEST(Selection, RouletteIsProportionalToNormalisedFitness) {
  const std::vector<double> objectives = {1.0, 2.0, 4.0, std::numeric_limits<double>::infinity()};
  RouletteWheel wheel;
  wheel.build(objectives);
  EXPECT_NEAR(wheel.probability(0), 4.0 / 7, 1e-12);
  EXPECT_NEAR(wheel.probability(1), 2.0 / 7, 1e-12);
  EXPECT_NEAR(wheel.probability(2), 1.0 / 7, 1e-12);
  EXPECT_EQ(wheel.probability(3), 0.0);
  Rng rng(43);
  constexpr int kSpins = 70000;
  std::vector<int> count(4, 0);
  for (int i = 0; i < kSpins; ++i) ++count[wheel.spin(rng)];
  EXPECT_EQ(count[3], 0);
  for (int i = 0; i < 3; ++i)
    expect_rate(count[i] / double(kSpins), wheel.probability(i), kSpins, "spin");
}

TEST(Selection, DegenerateWheelsAreUniform) {
  const double inf = std::numeric_limits<double>::infinity();
  RouletteWheel wheel;
  wheel.build(std::vector<double>{inf, inf});
  EXPECT_DOUBLE_EQ(wheel.probability(0), 0.5);
  Rng rng(47);
  int zero = 0;
  for (int i = 0; i < 1000; ++i) zero += wheel.spin(rng) == 0;
  EXPECT_GT(zero, 400);
  EXPECT_LT(zero, 600);
  wheel.build(std::vector<double>{0.0, 1.0});  // E = 0 gets a finite, dominant fitness
  EXPECT_GT(wheel.probability(0), 0.999);
  EXPECT_EQ(fitness(inf), 0.0);
}

// --- topology and stopping ---

TEST(Topology, SourcesOfEachIsland) {
  EXPECT_EQ(migration_sources(Topology::ring, 4),
            (std::vector<std::vector<int>>{{3}, {0}, {1}, {2}}));
  EXPECT_EQ(migration_sources(Topology::fully_connected, 3),
            (std::vector<std::vector<int>>{{1, 2}, {0, 2}, {0, 1}}));
  EXPECT_EQ(migration_sources(Topology::none, 3), (std::vector<std::vector<int>>(3)));
  EXPECT_EQ(migration_sources(Topology::ring, 1), (std::vector<std::vector<int>>(1)));
  EXPECT_EQ(parse_topology("fully_connected"), Topology::fully_connected);
  EXPECT_FALSE(parse_topology("star"));
  EXPECT_EQ(to_string(Topology::ring), "ring");
}

TEST(Stopping, FirstRuleToTriggerWins) {
  StoppingRules rules;
  rules.generations = 10;
  rules.target = 5.0;
  rules.stall_generations = 3;
  GenerationStop stop(rules);
  EXPECT_FALSE(stop.after_generation(0, 9.0));
  EXPECT_FALSE(stop.after_generation(1, 8.0));
  EXPECT_FALSE(stop.after_generation(2, 8.0));
  EXPECT_FALSE(stop.after_generation(3, 8.0));
  EXPECT_EQ(stop.after_generation(4, 8.0), Status::stalled);
  GenerationStop target(rules);
  EXPECT_FALSE(target.after_generation(0, 9.0));
  EXPECT_EQ(target.after_generation(1, 5.0), Status::target_reached);
  rules.target = 0;
  rules.stall_generations = 0;
  GenerationStop budget(rules);
  for (int g = 0; g < 10; ++g) EXPECT_FALSE(budget.after_generation(g, 1.0));
  EXPECT_EQ(budget.after_generation(10, 1.0), Status::completed);
  EXPECT_EQ(to_string(Status::interrupted), "interrupted");
  EXPECT_EQ(to_string(Status::target_reached), "target_reached");
}

}  // namespace
}  // namespace cellsched::ga
