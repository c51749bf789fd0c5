#pragma once
// tbb::parallel_for made visible to ThreadSanitizer: libtbb.so (not built with TSan) orders the
// caller's and the tasks' memory unseen, so these wrappers state that order with TSan annotations;
// in other builds they are exactly tbb::parallel_for. Every parallel loop of the library uses them.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>
#include <cstdint>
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
// libtsan's dynamic annotation (tsan_interface_ann.cpp): forget every access to [mem, mem+size).
extern "C" void AnnotateNewMemory(const char* file, int line, const volatile void* mem,
                                  std::size_t size);
#endif

namespace cellsched {

namespace detail {
inline void tsan_acquire([[maybe_unused]] const void* p) noexcept {
#ifdef CELLSCHED_TSAN_ANNOTATIONS
  __tsan_acquire(const_cast<void*>(p));
#endif
}
inline void tsan_release([[maybe_unused]] const void* p) noexcept {
#ifdef CELLSCHED_TSAN_ANNOTATIONS
  __tsan_release(const_cast<void*>(p));
#endif
}

/// After tbb::parallel_for has returned, the stack below the frame holding `frame_local` is dead.
/// The worker that finishes a loop last still reads the root wait node that tbb::parallel_for keeps
/// there (fold_tree reads its my_parent, then releases its count) after the last body ran, so after
/// every release FencedBody can state; the caller learns of it through libtbb's uninstrumented
/// wait. Without this TSan reports the caller's next use of that stack (any call as deep) as a race
/// with that read. The root node lies a few hundred bytes below; 16 KiB covers it with room to
/// spare.
inline void tsan_forget_stack_below([[maybe_unused]] const void* frame_local) noexcept {
#ifdef CELLSCHED_TSAN_ANNOTATIONS
  constexpr std::size_t kDeadStack = 16 * 1024;
  const auto top = reinterpret_cast<std::uintptr_t>(frame_local);
  AnnotateNewMemory(__FILE__, __LINE__, reinterpret_cast<const void*>(top - kDeadStack),
                    kDeadStack);
#endif
}

/// The body tbb::parallel_for copies into its tasks, each hand-over ordered for TSan.
template <class Range, class Body>
class FencedBody {
 public:
  FencedBody(const Body& body, const char& done) noexcept : body_(&body), done_(&done) {
    tsan_release(this);  // after the caller's writes; every copy or use acquires what it reads
  }
  FencedBody(const FencedBody& o) noexcept {
    tsan_acquire(&o);
    body_ = o.body_;
    done_ = o.done_;
    tsan_release(this);
  }
  FencedBody& operator=(const FencedBody&) = delete;
  ~FencedBody() = default;

  void operator()(const Range& r) const {
    tsan_acquire(this);
    (*body_)(r);
    tsan_release(done_);  // acquired by the caller after the loop
  }

 private:
  const Body* body_;
  const char* done_;
};
}  // namespace detail

/// tbb::parallel_for(range, body, partitioner…): body(subrange) over pieces of `range`.
template <class Range, class Body, class... Partitioner>
void parallel_for_range(const Range& range, const Body& body, Partitioner&&... partitioner) {
  const char done = 0;
  tbb::parallel_for(range, detail::FencedBody<Range, Body>(body, done),
                    std::forward<Partitioner>(partitioner)...);
  detail::tsan_acquire(&done);
  detail::tsan_forget_stack_below(&done);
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
