#pragma once
// tbb::parallel_for made visible to ThreadSanitizer. In ordinary builds these wrappers are exactly
// tbb::parallel_for. Debian's libtbb.so is not built with TSan, so its scheduler hands work and
// completion from thread to thread unseen; in TSan builds the wrappers therefore run the same
// splitting (the range's own split until it is indivisible, as simple_partitioner does) on
// tbb::task_group, where every hand-over is one TSan can see or one we state:
//   - the caller's writes before the loop reach each task through the task functor, which
//     releases itself when built or copied and acquires itself before it reads anything;
//   - a finished task's last touch of its parent is the release of the group's wait_context (an
//     atomic in TBB's header, so instrumented), which ~task_group acquires.
// tbb::parallel_for cannot give the second: the worker that finishes last reads the root
// wait_node on the caller's stack (fold_tree reads its my_parent) after every release a body can
// state and wakes the caller through libtbb.so, so TSan reported the caller's next use of that
// stack as a race with it (CI, SolveCli.MemeticAndMixedPresets…, twice).
// Every parallel loop of the library uses these wrappers.
#include <tbb/blocked_range.h>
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
#include <tbb/task_group.h>
#endif

namespace cellsched {

#ifdef CELLSCHED_TSAN_ANNOTATIONS
namespace detail {
template <class Range, class Body>
void split_and_run(const Range& range, const Body& body);

/// One piece of a loop as a task_group functor: its range and the loop's body.
template <class Range, class Body>
class SplitTask {
 public:
  SplitTask(const Range& range, const Body& body) : range_(range), body_(&body) {
    __tsan_release(this);  // after the spawning thread's writes; every copy or use acquires
  }
  SplitTask(const SplitTask& o) : range_(acquired(o).range_), body_(o.body_) {
    __tsan_release(this);
  }
  SplitTask& operator=(const SplitTask&) = delete;
  ~SplitTask() = default;

  void operator()() const {
    __tsan_acquire(const_cast<SplitTask*>(this));
    split_and_run(range_, *body_);
  }

 private:
  static const SplitTask& acquired(const SplitTask& o) {
    __tsan_acquire(const_cast<SplitTask*>(&o));
    return o;
  }

  Range range_;
  const Body* body_;
};

/// Splits off and spawns right halves while the range divides, runs the rest here, then waits.
template <class Range, class Body>
void split_and_run(const Range& range, const Body& body) {
  tbb::task_group group;
  Range rest(range);
  while (rest.is_divisible()) {
    Range right(rest, tbb::split());
    group.run(SplitTask<Range, Body>(right, body));
  }
  body(static_cast<const Range&>(rest));
  group.wait();
}  // ~task_group acquires what every finished task released
}  // namespace detail
#endif

/// tbb::parallel_for(range, body, partitioner…): body(subrange) over pieces of `range`.
template <class Range, class Body, class... Partitioner>
void parallel_for_range(const Range& range, const Body& body,
                        [[maybe_unused]] Partitioner&&... partitioner) {
#ifdef CELLSCHED_TSAN_ANNOTATIONS
  if (!range.empty()) detail::split_and_run(range, body);
#else
  tbb::parallel_for(range, body, std::forward<Partitioner>(partitioner)...);
#endif
}

/// tbb::parallel_for(first, last, f): f(i) for every i in [first, last).
template <class Index, class F>
void parallel_for_index(Index first, Index last, const F& f) {
  parallel_for_range(tbb::blocked_range<Index>(first, last),
                     [&](const tbb::blocked_range<Index>& r) {
                       for (Index i = r.begin(); i != r.end(); ++i) f(i);
                     });
}

}  // namespace cellsched
