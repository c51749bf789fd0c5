// Random-key encoding (include/cellsched/random_key.hpp): known answers, every key vector decodes
// to a valid chromosome (checked against a slow selection-sort oracle), and every chromosome is
// reachable (exhaustively for N = 3, on seeded random cases up to N = 40).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/operators.hpp"
#include "cellsched/ga/random.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/random_key.hpp"

namespace cellsched {
namespace {

/// The oracle's sequence: repeatedly take the unused task of least clamped key, lowest index first.
std::vector<int> selection_order(const std::vector<double>& keys, int n) {
  auto clamped = [&](int i) {
    const double x = keys[static_cast<std::size_t>(i)];
    return std::isnan(x) ? 0.0 : std::clamp(x, 0.0, 1.0);
  };
  std::vector<int> seq;
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  for (int step = 0; step < n; ++step) {
    int pick = -1;
    for (int i = 0; i < n; ++i)
      if (!used[static_cast<std::size_t>(i)] && (pick < 0 || clamped(i) < clamped(pick))) pick = i;
    used[static_cast<std::size_t>(pick)] = true;
    seq.push_back(pick);
  }
  return seq;
}

void expect_valid(const Chromosome& c, int n) {
  ASSERT_EQ(c.seq.size(), static_cast<std::size_t>(n));
  std::vector<int> sorted = c.seq;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < n; ++i) ASSERT_EQ(sorted[static_cast<std::size_t>(i)], i);
  ASSERT_EQ(c.cfg.size(), static_cast<std::size_t>(n));
  for (std::uint8_t g : c.cfg) ASSERT_LE(g, 7);
  ASSERT_EQ(c.split.size(), static_cast<std::size_t>(n - 2));
  for (std::uint8_t b : c.split) ASSERT_LE(b, 1);
  ASSERT_GE(c.n1(), 1);
  ASSERT_LE(c.n1(), n - 1);
}

TEST(RandomKey, DimensionIsThreeNMinusTwo) {
  EXPECT_EQ(random_key_dimension(2), 4u);
  EXPECT_EQ(random_key_dimension(18), 52u);
  EXPECT_THROW(random_key_dimension(1), std::invalid_argument);
}

TEST(RandomKey, KnownAnswer) {
  const std::vector<double> keys{0.9,  0.1,   0.5,   0.3,  // seq keys: argsort 1, 3, 2, 0
                                 0.0,  0.124, 0.125, 1.0,  // genes 0, 0, 1, 7 (1.0 clamped)
                                 0.49, 0.5};               // split bits 0, 1
  const Chromosome c = decode_random_keys(keys, 4);
  EXPECT_EQ(c.seq, (std::vector<int>{1, 3, 2, 0}));
  EXPECT_EQ(c.cfg, (std::vector<std::uint8_t>{0, 0, 1, 7}));
  EXPECT_EQ(c.split, (std::vector<std::uint8_t>{0, 1}));
  EXPECT_EQ(c.n1(), 2);
}

TEST(RandomKey, TiesKeepIndexOrderAndOutOfRangeKeysAreClamped) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  // seq keys: 0.5, NaN (→ 0), −3 (→ 0), +inf (→ 1), 0.5: ties 1, 2 and 0, 4 keep index order.
  const std::vector<double> keys{0.5, nan,   -3.0, inf, 0.5, -1.0, 2.0,
                                 nan, 0.999, 0.5,  nan, inf, -inf};
  const Chromosome c = decode_random_keys(keys, 5);
  EXPECT_EQ(c.seq, (std::vector<int>{1, 2, 0, 4, 3}));
  EXPECT_EQ(c.cfg, (std::vector<std::uint8_t>{0, 7, 0, 7, 4}));
  EXPECT_EQ(c.split, (std::vector<std::uint8_t>{0, 1, 0}));
}

TEST(RandomKey, WrongLengthThrows) {
  EXPECT_THROW(decode_random_keys(std::vector<double>(9, 0.5), 4), std::invalid_argument);
  EXPECT_THROW(decode_random_keys(std::vector<double>(11, 0.5), 4), std::invalid_argument);
  EXPECT_THROW(decode_random_keys(std::vector<double>(1, 0.5), 1), std::invalid_argument);
}

TEST(RandomKey, RandomKeysAlwaysGiveAValidChromosome) {
  ga::Rng rng(5);
  Chromosome reused;
  for (int trial = 0; trial < 4000; ++trial) {
    const int n = rng.between(2, 40);
    std::vector<double> keys(random_key_dimension(n));
    for (double& k : keys) {
      const auto kind = rng.below(20);
      // Mostly uniform keys; some exact bounds, repeated values and out-of-range values.
      k = kind == 0   ? 0.0
          : kind == 1 ? 1.0
          : kind == 2 ? 0.5
          : kind == 3 ? 3.0 * rng.uniform() - 1.0
                      : rng.uniform();
    }
    const Chromosome c = decode_random_keys(keys, n);
    expect_valid(c, n);
    ASSERT_EQ(c.seq, selection_order(keys, n)) << "trial " << trial;
    decode_random_keys(keys, n, reused);  // the reusing form agrees after any earlier size
    ASSERT_EQ(reused, c);
  }
}

TEST(RandomKey, EveryChromosomeOfThreeTasksIsReachable) {
  std::vector<int> seq{0, 1, 2};
  int count = 0;
  do {
    for (int genes = 0; genes < 8 * 8 * 8; ++genes) {
      for (std::uint8_t bit = 0; bit < 2; ++bit) {
        Chromosome c{
            seq,
            {static_cast<std::uint8_t>(genes % 8), static_cast<std::uint8_t>(genes / 8 % 8),
             static_cast<std::uint8_t>(genes / 64)},
            {bit}};
        const std::vector<double> keys = encode_random_keys(c);
        for (double k : keys) ASSERT_TRUE(k > 0.0 && k < 1.0);
        ASSERT_EQ(decode_random_keys(keys, 3), c);
        ++count;
      }
    }
  } while (std::next_permutation(seq.begin(), seq.end()));
  EXPECT_EQ(count, 6 * 512 * 2);
}

TEST(RandomKey, RandomChromosomesRoundTrip) {
  ga::Rng rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = rng.between(2, 40);
    Chromosome c;
    ga::randomise(c, n, rng);
    ASSERT_EQ(decode_random_keys(encode_random_keys(c), n), c) << "trial " << trial;
  }
}

TEST(RandomKey, EncodeRejectsInvalidChromosomes) {
  EXPECT_THROW(encode_random_keys(Chromosome{{0, 0, 2}, {0, 0, 0}, {0}}), std::invalid_argument);
  EXPECT_THROW(encode_random_keys(Chromosome{{0, 1, 3}, {0, 0, 0}, {0}}), std::invalid_argument);
  EXPECT_THROW(encode_random_keys(Chromosome{{0, 1, 2}, {0, 8, 0}, {0}}), std::invalid_argument);
  EXPECT_THROW(encode_random_keys(Chromosome{{0, 1, 2}, {0, 0}, {0}}), std::invalid_argument);
  EXPECT_THROW(encode_random_keys(Chromosome{{0, 1, 2}, {0, 0, 0}, {2}}), std::invalid_argument);
  EXPECT_THROW(encode_random_keys(Chromosome{{0, 1, 2}, {0, 0, 0}, {}}), std::invalid_argument);
  EXPECT_THROW(encode_random_keys(Chromosome{{0}, {0}, {}}), std::invalid_argument);
}

TEST(RandomKey, DecodedKeysEvaluateLikeTheChromosome) {
  const Problem problem(generate_cell(7, 3, "facing"));
  const BatchEvaluator evaluator(problem);
  ga::Rng rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    Chromosome c;
    ga::randomise(c, 7, rng);
    const Evaluation a = evaluator.evaluate(c);
    const Evaluation b = evaluator.evaluate(decode_random_keys(encode_random_keys(c), 7));
    EXPECT_EQ(a.objective, b.objective);
    EXPECT_EQ(a.collisions, b.collisions);
  }
}

}  // namespace
}  // namespace cellsched
