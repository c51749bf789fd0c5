// Random-key encoding of the paper's chromosome, for optimisers over a box such as pagmo2's `sga`
// (bench/peer_pagmo.cpp): a point of [0,1]^(3N−2) decodes to a Chromosome (MODEL.md §5), which the
// usual decoder and evaluator then take as they are.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "cellsched/schedule.hpp"

namespace cellsched {

/// Keys for N tasks: N sequence keys, N configuration keys, N − 2 split keys (3N − 2 in all).
/// Requires N ≥ 2.
std::size_t random_key_dimension(int n_tasks);

/// Decodes keys (random_key_dimension(n_tasks) of them, each meant to lie in [0, 1]) to a
/// chromosome: `seq` is the argsort of keys[0…N) (ties in index order), cfg[i] = ⌊8·keys[N+i]⌋
/// clamped to 0…7, split[j] = 1 where keys[2N+j] ≥ 0.5. Keys outside [0, 1] are clamped; NaN counts
/// as 0. Any key vector of the right length gives a valid chromosome. Throws std::invalid_argument
/// for another length or N < 2.
Chromosome decode_random_keys(std::span<const double> keys, int n_tasks);
/// The same into `out`, reusing its storage (no allocation once it has held N tasks).
void decode_random_keys(std::span<const double> keys, int n_tasks, Chromosome& out);

/// Keys that decode_random_keys maps back to `c` (every chromosome is reachable): task seq[i] gets
/// the key (i + ½)/N, gene g the key (g + ½)/8, a split bit b the key (2b + 1)/4. Throws
/// std::invalid_argument when `c` is not a valid chromosome (seq a permutation of 0…N−1, genes
/// 0…7, N − 2 split bits of 0/1).
std::vector<double> encode_random_keys(const Chromosome& c);

}  // namespace cellsched
