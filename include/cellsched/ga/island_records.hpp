// What an island records as it evolves: per-generation statistics and best-ever improvements.
#pragma once

#include <cstdint>

#include "cellsched/evaluator.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::ga {

/// Statistics of one island's population after one generation.
struct IslandGeneration {
  int generation = 0;            ///< 0 = initial population
  double best = 0.0;             ///< least E in the population
  double mean = 0.0;             ///< mean E of the population
  std::int64_t evaluations = 0;  ///< evaluator calls so far (cache misses)
  std::int64_t cache_hits = 0;   ///< members taken from the cache so far
};

/// A strict improvement of an island's best-ever chromosome.
struct Improvement {
  int generation = 0;     ///< generation it was found in
  Chromosome chromosome;  ///< the chromosome
  Evaluation evaluation;  ///< its evaluation
};

}  // namespace cellsched::ga
