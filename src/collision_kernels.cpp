// The collision check's kernels, per instruction-set level (docs/architecture.md, "The collision
// kernels"): collision_kernel.inc is compiled here three times, for x86-64-v4 (AVX-512), x86-64-v3
// (AVX2, FMA) and the x86-64 baseline (SSE2); the widest level the CPU supports is picked once at
// run time. (Elsewhere it is compiled once, portably.)
#include "collision_model.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#define CELLSCHED_X86 1
#else
#define CELLSCHED_X86 0
#endif

#include <bit>
#include <cmath>
#include <cstring>

// Define CELLSCHED_COLLISION_STATS to print how much work the check does (development aid).
#ifdef CELLSCHED_COLLISION_STATS
#include <cstdio>
namespace cellsched {
namespace {
struct CollisionStats {
  long pairs = 0, broad_out = 0, narrow = 0, samples = 0, contact = 0;
  ~CollisionStats() {
    std::fprintf(stderr,
                 "collision stats: pairs %ld, dismissed by the broad phase %ld, narrow %ld, "
                 "samples %ld, contacts %ld\n",
                 pairs, broad_out, narrow, samples, contact);
  }
};
CollisionStats g_collision_stats;
}  // namespace
}  // namespace cellsched
#define CELLSCHED_STAT(x) (g_collision_stats.x)
#else
#define CELLSCHED_STAT(x) ((void)0)
#endif

// The eight-lane helpers are internal and always inlined, so their argument ABI is moot.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace cellsched::collision_detail {

namespace {

/// Eight doubles, lowered by GCC to whatever vectors the target has (one zmm, two ymm, four xmm).
using V8 __attribute__((vector_size(64))) = double;
using V8i __attribute__((vector_size(64))) = long long;

constexpr std::uint32_t kAllRows = (1u << kLinks) - 1;

/// A window of the narrow phase: time span and the lanes not yet certified over it.
struct Window {
  double a, b;
  std::uint64_t active;
};

/// The narrow phase samples two windows per step while its stack holds 2 to this many, else one.
constexpr int kBatchedDepth = 32;
/// Size of the narrow phase's window stack; it never holds more than kMaxWindows − 4 (MODEL.md §3).
constexpr int kMaxWindows = 128;

#if CELLSCHED_X86
// Each kernel level is compiled for its own instruction set, whichever compiler builds it: GCC
// takes a target pragma, clang a target attribute applied to every function of the region. The
// feature lists are those of x86-64-v4 and x86-64-v3 less what the kernels have no use for;
// best_simd_level() tests exactly these features at run time.
#define CELLSCHED_V3_FEATURES "avx,avx2,fma,bmi,bmi2,popcnt"
#define CELLSCHED_V4_FEATURES CELLSCHED_V3_FEATURES ",avx512f,avx512dq,avx512vl,avx512bw,avx512cd"
#define CELLSCHED_PRAGMA(x) _Pragma(#x)
#if defined(__clang__)
#define CELLSCHED_TARGET_PUSH(features) \
  CELLSCHED_PRAGMA(clang attribute push(__attribute__((target(features))), apply_to = function))
#define CELLSCHED_TARGET_POP _Pragma("clang attribute pop")
#else
#define CELLSCHED_TARGET_PUSH(features) \
  _Pragma("GCC push_options") CELLSCHED_PRAGMA(GCC target(features))
#define CELLSCHED_TARGET_POP _Pragma("GCC pop_options")
#endif

namespace isa_v4 {
CELLSCHED_TARGET_PUSH(CELLSCHED_V4_FEATURES)
#pragma GCC diagnostic push
#if defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#else
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 on _mm512_undefined_pd()
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#define CELLSCHED_SQRT8(v) ((V8)_mm512_sqrt_pd((__m512d)(v)))
#define CELLSCHED_MASK8(m) static_cast<unsigned>(_mm512_movepi64_mask((__m512i)(m)))
// minpd(x, y) = x < y ? x : y and maxpd(x, y) = x > y ? x : y, NaN handling included.
#define CELLSCHED_MIN8(x, y) ((V8)_mm512_min_pd((__m512d)(x), (__m512d)(y)))
#define CELLSCHED_MAX8(x, y) ((V8)_mm512_max_pd((__m512d)(x), (__m512d)(y)))
#define CELLSCHED_NATIVE_SELECT 1
#include "collision_kernel.inc"
#undef CELLSCHED_SQRT8
#undef CELLSCHED_MASK8
#undef CELLSCHED_MIN8
#undef CELLSCHED_MAX8
#undef CELLSCHED_NATIVE_SELECT
#pragma GCC diagnostic pop
CELLSCHED_TARGET_POP
}  // namespace isa_v4

// Below AVX-512 an eight-lane vector is worked on as its native parts (two ymm, four xmm), through
// a union: GCC and clang define reading a member other than the one last written.
// NOLINTBEGIN(cppcoreguidelines-pro-type-union-access)
/// name(x, y): op on each of the n parts of x and y, the result read as a V8 (member v) or V8i
/// (member m).
#define CELLSCHED_PARTS_BINARY(name, Result, member, op, n)                \
  __attribute__((always_inline)) inline Result name(V8 x, V8 y) noexcept { \
    Parts a, b;                                                            \
    a.v = x, b.v = y;                                                      \
    for (int k = 0; k < (n); ++k) a.p[k] = op(a.p[k], b.p[k]);             \
    return a.member;                                                       \
  }
#define CELLSCHED_PARTS_OPS(Part, n, sqrt_op, min_op, max_op, gt_op, movemask_op, set1_op, lanes) \
  union Parts {                                                                                   \
    V8 v;                                                                                         \
    V8i m;                                                                                        \
    Part p[n];                                                                                    \
  };                                                                                              \
  __attribute__((always_inline)) inline V8 sqrt8(V8 x) noexcept {                                 \
    Parts a;                                                                                      \
    a.v = x;                                                                                      \
    for (int k = 0; k < (n); ++k) a.p[k] = sqrt_op(a.p[k]);                                       \
    return a.v;                                                                                   \
  }                                                                                               \
  __attribute__((always_inline)) inline unsigned mask8(V8i m) noexcept {                          \
    Parts a;                                                                                      \
    a.m = m;                                                                                      \
    unsigned bits = 0;                                                                            \
    for (int k = 0; k < (n); ++k)                                                                 \
      bits |= static_cast<unsigned>(movemask_op(a.p[k])) << (k * (lanes));                        \
    return bits;                                                                                  \
  }                                                                                               \
  CELLSCHED_PARTS_BINARY(min8_parts, V8, v, min_op, n)                                            \
  CELLSCHED_PARTS_BINARY(max8_parts, V8, v, max_op, n)                                            \
  CELLSCHED_PARTS_BINARY(gt8_parts, V8i, m, gt_op, n)                                             \
  __attribute__((always_inline)) inline V8 splat8_parts(double x) noexcept {                      \
    Parts a;                                                                                      \
    for (int k = 0; k < (n); ++k) a.p[k] = set1_op(x);                                            \
    return a.v;                                                                                   \
  }
#define CELLSCHED_SQRT8(v) sqrt8(v)
#define CELLSCHED_MASK8(m) mask8(m)
#define CELLSCHED_MIN8(x, y) min8_parts(x, y)
#define CELLSCHED_MAX8(x, y) max8_parts(x, y)
#define CELLSCHED_GT8(x, y) gt8_parts(x, y)
#define CELLSCHED_SPLAT8(x) splat8_parts(x)

namespace isa_v3 {
CELLSCHED_TARGET_PUSH(CELLSCHED_V3_FEATURES)
inline __m256d cmp_gt4(__m256d a, __m256d b) noexcept { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
CELLSCHED_PARTS_OPS(__m256d, 2, _mm256_sqrt_pd, _mm256_min_pd, _mm256_max_pd, cmp_gt4,
                    _mm256_movemask_pd, _mm256_set1_pd, 4)
#include "collision_kernel.inc"
CELLSCHED_TARGET_POP
}  // namespace isa_v3

namespace isa_base {
CELLSCHED_PARTS_OPS(__m128d, 4, _mm_sqrt_pd, _mm_min_pd, _mm_max_pd, _mm_cmpgt_pd, _mm_movemask_pd,
                    _mm_set1_pd, 2)
#include "collision_kernel.inc"
}  // namespace isa_base
#undef CELLSCHED_SQRT8
#undef CELLSCHED_MASK8
#undef CELLSCHED_MIN8
#undef CELLSCHED_MAX8
#undef CELLSCHED_GT8
#undef CELLSCHED_SPLAT8
#undef CELLSCHED_PARTS_OPS
#undef CELLSCHED_PARTS_BINARY
// NOLINTEND(cppcoreguidelines-pro-type-union-access)
#else  // not x86-64: one portable build of the kernels
namespace isa_base {
inline V8 sqrt8(V8 v) noexcept {
  for (int j = 0; j < 8; ++j) v[j] = std::sqrt(v[j]);
  return v;
}
inline unsigned mask8(V8i m) noexcept {
  unsigned bits = 0;
  for (int j = 0; j < 8; ++j) bits |= static_cast<unsigned>(m[j] != 0) << j;
  return bits;
}
#define CELLSCHED_SQRT8(v) sqrt8(v)
#define CELLSCHED_MASK8(m) mask8(m)
#include "collision_kernel.inc"
#undef CELLSCHED_SQRT8
#undef CELLSCHED_MASK8
}  // namespace isa_base
#endif

}  // namespace

const Kernels& kernels(SimdLevel level) {
  static const Kernels base{isa_base::motions_in_contact, isa_base::static_pair_contact,
                            isa_base::pair_distances, isa_base::points_at};
#if CELLSCHED_X86
  static const Kernels v4{isa_v4::motions_in_contact, isa_v4::static_pair_contact,
                          isa_v4::pair_distances, isa_v4::points_at};
  static const Kernels v3{isa_v3::motions_in_contact, isa_v3::static_pair_contact,
                          isa_v3::pair_distances, isa_v3::points_at};
  switch (level) {
    case SimdLevel::avx512: return v4;
    case SimdLevel::avx2: return v3;
    case SimdLevel::baseline: break;
  }
#else
  (void)level;
#endif
  return base;
}

}  // namespace cellsched::collision_detail

namespace cellsched {

SimdLevel best_simd_level() noexcept {
  static const SimdLevel level = [] {
#if CELLSCHED_X86
    __builtin_cpu_init();
    const bool v3 = __builtin_cpu_supports("avx") && __builtin_cpu_supports("avx2") &&
                    __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
                    __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("popcnt");
    const bool v4 = v3 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                    __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
                    __builtin_cpu_supports("avx512cd");
    if (v4) return SimdLevel::avx512;
    if (v3) return SimdLevel::avx2;
#endif
    return SimdLevel::baseline;
  }();
  return level;
}

}  // namespace cellsched
