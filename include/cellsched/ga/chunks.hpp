// Chunked loops of an island's work (breeding, evaluation, local search) on the calling task arena.
#pragma once

#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "cellsched/parallel.hpp"

namespace cellsched::ga {

/// Runs body(lo, hi) over [0, n) in chunks of `grain`, on the current arena when `parallel`.
template <class Body>
void for_chunks(std::size_t n, std::size_t grain, bool parallel, const Body& body) {
  if (!parallel || n <= grain) {
    if (n > 0) body(std::size_t{0}, n);
    return;
  }
  // Isolated: while this island waits for its chunks, its thread takes no other island's work
  // (which would hold this island up); idle threads still steal these chunks.
  tbb::this_task_arena::isolate([&] {
    parallel_for_range(
        tbb::blocked_range<std::size_t>(0, n, grain),
        [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); },
        tbb::simple_partitioner());
  });
}

}  // namespace cellsched::ga
