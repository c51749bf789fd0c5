#pragma once
/// \file
/// tbb::parallel_for, made visible to ThreadSanitizer.
///
/// A parallel loop orders memory: what the caller wrote before the loop is seen by every task,
/// and what the tasks wrote is seen by the caller after the loop returns. oneTBB provides that
/// ordering inside libtbb.so, which Debian does not build with -fsanitize=thread, so a TSan build
/// does not see it and reports races between the caller and the tasks that cannot happen. These
/// wrappers state the same ordering to TSan with its annotations (a release before the loop and at
/// the end of every task, an acquire at the start of every task and after the loop); in any other
/// build they are exactly tbb::parallel_for. Every parallel loop of the library goes through them.
#include <tbb/parallel_for.h>

#include <utility>

#if defined(__SANITIZE_THREAD__)
#define CELLSCHED_TSAN_ANNOTATIONS 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define CELLSCHED_TSAN_ANNOTATIONS 1
#endif
#endif
#ifdef CELLSCHED_TSAN_ANNOTATIONS
#include <sanitizer/tsan_interface.h>
#endif

namespace cellsched {

/// The hand-over point of one parallel loop (no state outside a TSan build).
class LoopFence {
 public:
  void acquire() noexcept {
#ifdef CELLSCHED_TSAN_ANNOTATIONS
    __tsan_acquire(&token_);
#endif
  }
  void release() noexcept {
#ifdef CELLSCHED_TSAN_ANNOTATIONS
    __tsan_release(&token_);
#endif
  }

 private:
  [[maybe_unused]] char token_ = 0;
};

/// tbb::parallel_for(first, last, f).
template <class Index, class F>
void parallel_for_index(Index first, Index last, const F& f) {
  LoopFence fence;
  fence.release();
  tbb::parallel_for(first, last, [&](Index i) {
    fence.acquire();
    f(i);
    fence.release();
  });
  fence.acquire();
}

/// tbb::parallel_for(range, body, partitioner…).
template <class Range, class Body, class... Partitioner>
void parallel_for_range(const Range& range, const Body& body, Partitioner&&... partitioner) {
  LoopFence fence;
  fence.release();
  tbb::parallel_for(
      range,
      [&](const Range& r) {
        fence.acquire();
        body(r);
        fence.release();
      },
      std::forward<Partitioner>(partitioner)...);
  fence.acquire();
}

}  // namespace cellsched
