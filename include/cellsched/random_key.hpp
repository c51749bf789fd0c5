// Random-key encoding of the paper's chromosome, for optimisers over a box such as pagmo2's `sga`
// (bench/peer_pagmo.cpp): a point of [0,1]^(3N−2) decodes to a Chromosome (MODEL.md §5), which the
// usual decoder and evaluator then take as they are.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "cellsched/schedule.hpp"

namespace cellsched {

/// Number of keys for N ≥ 2 tasks and M robots: N sequence, N configuration and the split keys
/// (N − 2 for two robots: 3N − 2; N robot keys for more: 3N).
std::size_t random_key_dimension(int n_tasks, int n_robots = 2);

/// The chromosome of random_key_dimension(N, M) keys (docs/model.md §5); always a valid one.
Chromosome decode_random_keys(std::span<const double> keys, int n_tasks, int n_robots = 2);
/// The same into `out`, reusing its storage (no allocation once it has held N tasks).
void decode_random_keys(std::span<const double> keys, int n_tasks, Chromosome& out,
                        int n_robots = 2);

/// Keys that decode_random_keys maps back to the valid chromosome `c` (docs/model.md §5).
std::vector<double> encode_random_keys(const Chromosome& c, int n_robots = 2);

}  // namespace cellsched
