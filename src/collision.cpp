// Fast continuous collision check (MODEL.md §3).
//
// Built once per Problem. Per robot: the paper angles θ and world link points P0…P5 of every valid
// node, and for every move (node pair) a bound V_l on the speed of any point of each link l plus
// the link points at the move's mid-time, in one 64-byte record. Per robot pair: the static
// contact table of every pair of nodes, and whether the arms' reach spheres are apart.
//
// Per interval pair (overlap [lo, hi]) of robots whose reach spheres meet:
//   * both standing still: one table lookup;
//   * one standing still: the moving arm's mid-time record is a real instant of the pair, so the
//     25 link-pair gaps there, minus V_l·h (h: how far [lo, hi] gets from the mid-time), dismiss
//     link pairs that cannot touch over the whole overlap, and serve as the first sample;
//   * narrow phase (both moving: on all link pairs; such an asynchronous mid-time test, grown by
//     V·τ/2, hardly ever dismisses a link pair when the robots share a workspace, and skipping it
//     measured 10 % faster on every generated layout): conservative advancement around the
//     midpoint t of a window [a, b]: with gap g_p at t and relative speed bound
//     V_p = V_A,i + V_B,j, link pair p cannot touch in [t − g_p/V_p, t + g_p/V_p]; the uncovered
//     sides become new windows, each with the link pairs not yet certified there. Contact is
//     reported when a gap is below kContactTolerance, so every step certifies at least
//     kContactTolerance / V and the search ends.
//
// Speed bounds (per move, per link): the velocity of a point P of the arm is Σ_j θ̇_j z_j × (P − o_j).
// In the frame turned by θ1, joint 1 moves P by θ̇1·(−y, x, 0) while joints 2 and 3 (parallel axes
// along y) move it within the x–z plane, so |v| ≤ sqrt((θ̇1·|x|)² + (θ̇1·|y| + |v23|)²) + |v456|,
// with |x| bounded over the move by the ranges of sin on the joint intervals and |v23| by
// |θ̇2|·c2 + |θ̇2 + θ̇3|·|P − elbow| (shoulder and elbow turning against each other partly cancel).
// A point of a segment moves no faster than the faster of its endpoints, so per link
// V_l = max(S_l, S_{l+1}) with S_k the bound of point P_k.
//
// The hot path lives in collision_kernel.inc, compiled for three instruction-set levels.
#include "cellsched/collision.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#define CELLSCHED_X86 1
#else
#define CELLSCHED_X86 0
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

// Define CELLSCHED_COLLISION_STATS to print how much work the check does (development aid).
#ifdef CELLSCHED_COLLISION_STATS
#include <cstdio>
namespace cellsched {
namespace {
struct CollisionStats {
  long pairs = 0, broad_out = 0, narrow = 0, samples = 0, contact = 0;
  ~CollisionStats() {
    std::fprintf(stderr, "collision stats: pairs %ld, dismissed by the broad phase %ld, narrow %ld, samples %ld, contacts %ld\n",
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

namespace cellsched {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Bound on the rounding error of a computed link-pair gap in double precision (metres).
constexpr double kDistanceSlack = 1e-8;
/// Relative inflation of the speed bounds against rounding.
constexpr double kSpeedInflation = 1.0 + 1e-9;
/// Angle intervals are widened by this much (radians) before their sin/cos ranges are taken.
constexpr double kAngleSlack = 1e-12;
/// Lanes of the link-pair kernels: row i (link i of the first arm) holds the links of the second
/// arm in lanes 8·i + j, j < 5; lanes j ≥ 5 pad each row to a full vector and are never active.
constexpr int kRowWidth = 8;
constexpr int kLanes = kLinks * kRowWidth;
constexpr int lane(int i, int j) { return i * kRowWidth + j; }
constexpr std::uint64_t make_valid_lanes() {
  std::uint64_t m = 0;
  for (int i = 0; i < kLinks; ++i)
    for (int j = 0; j < kLinks; ++j) m |= std::uint64_t{1} << lane(i, j);
  return m;
}
constexpr std::uint64_t kValidLanes = make_valid_lanes();
/// Rows (links of the first arm) with some lane set in `lanes`.
constexpr std::uint32_t active_rows(std::uint64_t lanes) {
  std::uint32_t rows = 0;
  for (int i = 0; i < kLinks; ++i) rows |= static_cast<std::uint32_t>(((lanes >> (i * kRowWidth)) & 0xFF) != 0) << i;
  return rows;
}
/// The per-move table is precomputed when it takes at most this many bytes per robot; larger cells
/// compute move bounds on the fly.
constexpr std::size_t kMaxMoveTableBytes = std::size_t{96} << 20;
constexpr std::size_t kMaxStaticTableBytes = std::size_t{64} << 20;
/// The narrow phase samples two windows at a time while its stack holds between 2 and this many,
/// and one at a time otherwise.
constexpr int kBatchedDepth = 32;
/// Size of the narrow phase's window stack. Each window is at most half its parent, and a window
/// shorter than 2·kContactTolerance/V has no children, so windows are at most
/// D = log2(T·V / kContactTolerance) + 2 levels deep — under 64 for any T·V below 10^15 m. A
/// two-window step leaves at most kBatchedDepth + 2 windows; above kBatchedDepth, one-window steps
/// work depth first on the top window, adding at most D + 1 before the stack is back at
/// kBatchedDepth. So the stack never holds more than kBatchedDepth + 2 + D < kMaxWindows − 4.
constexpr int kMaxWindows = 128;

/// The six link points of one arm at one instant, world frame, structure of arrays.
/// Entries 6…8 repeat P5 so that the kernel can load P0…P7 and P1…P8 as full vectors.
struct ArmPoints {
  static constexpr int kStored = kLinkPoints + 3;
  double x[kStored];
  double y[kStored];
  double z[kStored];

  void set(int i, const Vec3& p) noexcept {
    x[i] = p.x(), y[i] = p.y(), z[i] = p.z();
    if (i == kLinkPoints - 1)
      for (int k = kLinkPoints; k < kStored; ++k) x[k] = p.x(), y[k] = p.y(), z[k] = p.z();
  }
};

/// Range [lo, hi] of sin over the angle interval [a, b] (a ≤ b).
void sin_range(double a, double b, double& lo, double& hi) noexcept {
  a -= kAngleSlack;
  b += kAngleSlack;
  const double sa = std::sin(a), sb = std::sin(b);
  lo = std::min(sa, sb);
  hi = std::max(sa, sb);
  // Does [a, b] contain π/2 + 2πn (maximum) or −π/2 + 2πn (minimum)?
  if (std::ceil((a - kPi / 2) / (2 * kPi)) * (2 * kPi) + kPi / 2 <= b) hi = 1.0;
  if (std::ceil((a + kPi / 2) / (2 * kPi)) * (2 * kPi) - kPi / 2 <= b) lo = -1.0;
  lo = std::max(-1.0, lo - 1e-15);
  hi = std::min(1.0, hi + 1e-15);
}

void cos_range(double a, double b, double& lo, double& hi) noexcept {
  sin_range(a + kPi / 2, b + kPi / 2, lo, hi);
}

/// Largest |x| for x in [lo, hi].
double max_abs(double lo, double hi) noexcept { return std::max(std::abs(lo), std::abs(hi)); }

/// Rounds a non-negative double up to a float.
float float_up(double v) noexcept {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

/// Bounds of one move: the link points P2…P5 at the move's mid-time (world frame; P0 and P1 never
/// move) and per-link speed bounds (links 1…4; the column never moves).
struct alignas(64) MoveBound {
  float mid[4][3];
  float speed[kLinks - 1];
};
static_assert(sizeof(MoveBound) == 64);

/// Everything the check knows about one robot.
struct ArmModel {
  // OPW constants (MODEL.md §1).
  double a1 = 0, b = 0, c1 = 0, c2 = 0;
  double k = 0, cos_psi = 1, sin_psi = 0;  ///< elbow → wrist centre: length and angle ψ3
  Vec3 wrist_to_tcp = Vec3::Zero();        ///< c4·e_z + tool translation, in the flange frame
  double l5 = 0;                           ///< |wrist_to_tcp|: P5's distance from axes 4, 5
  double l6 = 0;                           ///< P5's distance from axis 6
  Mat3 base_r = Mat3::Identity();
  Vec3 base_t = Vec3::Zero();
  double base[12] = {};                    ///< base_r row-major, then base_t (for the hot path)
  bool yaw_base = false;                   ///< base_r is a turn about z by base_yaw
  double base_yaw = 0;                     ///< folded into θ1 when yaw_base
  double wrist_w[3] = {};                  ///< wrist_to_tcp (for the hot path)
  bool tcp_on_flange_axis = false;         ///< wrist_w has no x or y part
  std::array<double, kJoints> sign{}, offset{};
  std::array<double, kLinks> radius{};

  int n_nodes = 0;                 ///< 8N + 1 (home last)
  std::vector<int> compact;        ///< [node]: compact index of a usable node, or −1
  std::vector<int> node_of;        ///< [compact index]: node
  int n_compact = 0;
  std::vector<double> theta;       ///< [c·6 + j]: paper angles
  std::vector<ArmPoints> points;   ///< [c]: link points of the static arm
  std::vector<MoveBound> moves;    ///< [ca·n_compact + cb], empty when computed on the fly
  double mid_error = 0;            ///< largest rounding error of the float mid points (m)

  /// Paper angles from joint values.
  void angles(const Joints& q, double* t) const noexcept {
    for (int j = 0; j < kJoints; ++j) t[j] = q[j] * sign[j] - offset[j];
  }

  /// Per-link speed bounds (link 0 first) of a move from angles ta to tb taking τ seconds.
  void move_speeds(const double* ta, const double* tb, double tau, double* v) const noexcept {
    double w[kJoints];
    for (int j = 0; j < kJoints; ++j) w[j] = tau > 0 ? std::abs(tb[j] - ta[j]) / tau : 0.0;
    double lo2, hi2, lo23, hi23, lo3c, hi3c;
    sin_range(std::min(ta[1], tb[1]), std::max(ta[1], tb[1]), lo2, hi2);
    const double psi = std::atan2(sin_psi, cos_psi);
    const double u_a = ta[1] + ta[2] + psi, u_b = tb[1] + tb[2] + psi;
    sin_range(std::min(u_a, u_b), std::max(u_a, u_b), lo23, hi23);
    const double e_a = ta[2] + psi, e_b = tb[2] + psi;
    cos_range(std::min(e_a, e_b), std::max(e_a, e_b), lo3c, hi3c);
    // In the frame turned by θ1, a point at (x, y, z) moves with ω1·(−y, x, 0) from joint 1 and
    // within the x–z plane from joints 2 and 3 (their axes are parallel to y), so
    // |v| ≤ sqrt((ω1·|x|)² + (ω1·|y| + |v23|)²) + |v456|. Bounds of |x| over the move:
    const double x3 = max_abs(a1 + c2 * lo2, a1 + c2 * hi2);
    const double x4 = max_abs(a1 + std::min(c2 * lo2, c2 * hi2) + std::min(k * lo23, k * hi23),
                              a1 + std::max(c2 * lo2, c2 * hi2) + std::max(k * lo23, k * hi23));
    const double y = std::abs(b);
    // Distance of P4 from axis 2: |c2·e(θ2) + k·e(θ2 + θ3 + ψ3)| = sqrt(c2² + k² + 2·c2·k·cos(θ3 + ψ3)).
    const double d24 = std::sqrt(std::max(0.0, c2 * c2 + k * k + 2 * c2 * k * (c2 * k >= 0 ? hi3c : lo3c)));
    auto combine = [&](double x, double yy, double v23) {
      return std::hypot(w[0] * x, w[0] * yy + v23);
    };
    // In-plane velocity from joints 2 and 3 at a point P = o3 + q (o3 on the elbow axis): it is
    // e_y × (θ̇2·(P − o2) + θ̇3·q) with P − o2 = c2·e2 + q, so |v23| ≤ |θ̇2|·c2 + |θ̇2 + θ̇3|·|q|
    // (signed rates: shoulder and elbow turning against each other partly cancel), as well as
    // |θ̇2|·|P − o2| + |θ̇3|·|q|.
    const double w23 = tau > 0 ? std::abs((tb[1] - ta[1]) + (tb[2] - ta[2])) / tau : 0.0;
    const double ak = std::abs(k), ac2 = std::abs(c2);
    const double v23_4 = std::min(w[1] * d24 + w[2] * ak, w[1] * ac2 + w23 * ak);
    const double v23_5 = std::min(w[1] * (d24 + l5) + w[2] * (ak + l5), w[1] * ac2 + w23 * (ak + l5));
    const double s2 = w[0] * std::hypot(a1, b);
    const double s3 = combine(x3, y, w[1] * ac2);
    const double s4 = combine(x4, y, v23_4);
    const double s5 = combine(x4 + l5, y + l5, v23_5) + (w[3] + w[4]) * l5 + w[5] * l6;
    v[0] = 0.0;
    v[1] = s2 * kSpeedInflation;
    v[2] = std::max(s2, s3) * kSpeedInflation;
    v[3] = std::max(s3, s4) * kSpeedInflation;
    v[4] = std::max(s4, s5) * kSpeedInflation;
  }
};

struct CollisionModel {
  std::vector<ArmModel> arms;
  double clearance = 0;
  /// [a·R + b] for a < b: radius sums plus clearance per lane.
  std::vector<std::array<double, kLanes>> lane_reach;
  /// [a·R + b] for a < b: static contact of node pairs [ca·n_compact(b) + cb]; empty = on the fly.
  std::vector<std::vector<std::uint8_t>> static_contact;
  /// [a·R + b] for a < b: the robots' reach spheres are apart, so they can never touch.
  std::vector<std::uint8_t> apart;
  int n_robots = 0;
};

namespace {

/// One arm during one interval, as the narrow phase sees it.
struct ArmMotion {
  const ArmModel* arm = nullptr;
  bool moving = false;
  double start = 0, inv_tau = 0;        ///< move start time and 1/τ
  double theta0[8]{}, dtheta[8]{};      ///< angles and their change (lanes 6, 7: zero)
  double speed[kLinks]{};               ///< per-link speed bound (0 when static)
  double ref_time = 0;                  ///< instant of `ref`
  ArmPoints ref{};                      ///< link points at ref_time (exact when static)
  double ref_error = 0;                 ///< position error of `ref` (float storage)
};

void load_move_bound(const ArmModel& arm, const Problem& problem, int robot, int ca, int cb,
                     MoveBound& mb);

void setup_motion(const ArmModel& arm, const Problem& problem, int robot,
                  const TimelineInterval& iv, ArmMotion& m) {
  m.arm = &arm;
  const int ca = arm.compact[iv.from];
  if (iv.is_static()) {
    m.moving = false;
    m.ref = arm.points[ca];
    m.ref_time = iv.start;
    m.ref_error = 0;
    for (double& v : m.speed) v = 0;
    return;
  }
  const int cb = arm.compact[iv.to];
  m.moving = true;
  const double tau = problem.robot(robot).tau(iv.from, iv.to);
  m.start = iv.start;
  m.inv_tau = 1.0 / tau;
  const double* ta = &arm.theta[static_cast<std::size_t>(ca) * kJoints];
  const double* tb = &arm.theta[static_cast<std::size_t>(cb) * kJoints];
  for (int j = 0; j < kJoints; ++j) {
    m.theta0[j] = ta[j];
    m.dtheta[j] = tb[j] - ta[j];
  }
  MoveBound local;
  const MoveBound* mb = &local;
  if (!arm.moves.empty()) {
    mb = &arm.moves[static_cast<std::size_t>(ca) * arm.n_compact + cb];
  } else {
    load_move_bound(arm, problem, robot, ca, cb, local);
  }
  m.speed[0] = 0;
  for (int l = 1; l < kLinks; ++l) m.speed[l] = mb->speed[l - 1];
  m.ref = arm.points[ca];  // P0 and P1 never move
  for (int i = 0; i < 4; ++i) m.ref.set(i + 2, Vec3(mb->mid[i][0], mb->mid[i][1], mb->mid[i][2]));
  m.theta0[0] += arm.base_yaw;  // place() turns by θ1 + yaw instead of applying the base rotation
  m.ref_time = iv.start + 0.5 * tau;
  m.ref_error = arm.mid_error;
}

void compute_move_bound(const ArmModel& arm, const RobotModel& model, const Joints& qa,
                        const Joints& qb, double tau, MoveBound& mb, double& err) {
  double ta[kJoints], tb[kJoints];
  arm.angles(qa, ta);
  arm.angles(qb, tb);
  double v[kLinks];
  arm.move_speeds(ta, tb, tau, v);
  for (int l = 1; l < kLinks; ++l) mb.speed[l - 1] = float_up(v[l]);
  Joints qm;
  for (int j = 0; j < kJoints; ++j) qm[j] = 0.5 * (qa[j] + qb[j]);
  const auto pts = link_points(model, qm);
  err = 0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 w = arm.base_r * pts[i + 2] + arm.base_t;
    for (int d = 0; d < 3; ++d) {
      mb.mid[i][d] = static_cast<float>(w[d]);
      err = std::max(err, std::abs(static_cast<double>(mb.mid[i][d]) - w[d]));
    }
  }
}

void load_move_bound(const ArmModel& arm, const Problem& problem, int robot, int ca, int cb,
                     MoveBound& mb) {
  const RobotTables& t = problem.robot(robot);
  const int a = arm.node_of[ca], b = arm.node_of[cb];
  double err;
  compute_move_bound(arm, problem.cell().robots[robot].model, t.joints[a], t.joints[b],
                     t.tau(a, b), mb, err);
}

}  // namespace

// ---- Hot path -------------------------------------------------------------------------------
// collision_kernel.inc is compiled three times: for x86-64-v4 (AVX-512), x86-64-v3 (AVX2, FMA)
// and the x86-64 baseline (SSE2); the widest level the CPU supports is picked once at run time.
// (Elsewhere it is compiled once, portably.)

// The eight-lane helpers are internal and always inlined, so their argument ABI is moot.
#pragma GCC diagnostic ignored "-Wpsabi"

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

#if CELLSCHED_X86
// Each kernel level is compiled for its own instruction set, whichever compiler builds it: GCC takes
// a target pragma, clang a target attribute applied to every function of the region. The feature
// lists are those of x86-64-v4 and x86-64-v3 less what the kernels have no use for; best_simd_level()
// tests exactly these features at run time.
#define CELLSCHED_V3_FEATURES "avx,avx2,fma,bmi,bmi2,popcnt"
#define CELLSCHED_V4_FEATURES CELLSCHED_V3_FEATURES ",avx512f,avx512dq,avx512vl,avx512bw,avx512cd"
#define CELLSCHED_PRAGMA(x) _Pragma(#x)
#if defined(__clang__)
#define CELLSCHED_TARGET_PUSH(features) \
  CELLSCHED_PRAGMA(clang attribute push(__attribute__((target(features))), apply_to = function))
#define CELLSCHED_TARGET_POP _Pragma("clang attribute pop")
#else
#define CELLSCHED_TARGET_PUSH(features) _Pragma("GCC push_options") CELLSCHED_PRAGMA(GCC target(features))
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
/// name(x, y): op on each of the n parts of x and y, the result read as a V8 (member v) or V8i (member m).
#define CELLSCHED_PARTS_BINARY(name, Result, member, op, n)                                     \
  __attribute__((always_inline)) inline Result name(V8 x, V8 y) noexcept {                      \
    Parts a, b;                                                                                 \
    a.v = x, b.v = y;                                                                           \
    for (int k = 0; k < (n); ++k) a.p[k] = op(a.p[k], b.p[k]);                                  \
    return a.member;                                                                            \
  }
#define CELLSCHED_PARTS_OPS(Part, n, sqrt_op, min_op, max_op, gt_op, movemask_op, set1_op, lanes) \
  union Parts {                                                                                 \
    V8 v;                                                                                       \
    V8i m;                                                                                      \
    Part p[n];                                                                                  \
  };                                                                                            \
  __attribute__((always_inline)) inline V8 sqrt8(V8 x) noexcept {                               \
    Parts a;                                                                                    \
    a.v = x;                                                                                    \
    for (int k = 0; k < (n); ++k) a.p[k] = sqrt_op(a.p[k]);                                     \
    return a.v;                                                                                 \
  }                                                                                             \
  __attribute__((always_inline)) inline unsigned mask8(V8i m) noexcept {                        \
    Parts a;                                                                                    \
    a.m = m;                                                                                    \
    unsigned bits = 0;                                                                          \
    for (int k = 0; k < (n); ++k) bits |= static_cast<unsigned>(movemask_op(a.p[k])) << (k * (lanes)); \
    return bits;                                                                                \
  }                                                                                             \
  CELLSCHED_PARTS_BINARY(min8_parts, V8, v, min_op, n)                                          \
  CELLSCHED_PARTS_BINARY(max8_parts, V8, v, max_op, n)                                          \
  CELLSCHED_PARTS_BINARY(gt8_parts, V8i, m, gt_op, n)                                           \
  __attribute__((always_inline)) inline V8 splat8_parts(double x) noexcept {                    \
    Parts a;                                                                                    \
    for (int k = 0; k < (n); ++k) a.p[k] = set1_op(x);                                          \
    return a.v;                                                                                 \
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
#else   // not x86-64: one portable build of the kernels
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

/// The kernel entry points of one instruction-set level.
struct Kernels {
  bool (*motions_in_contact)(const ArmMotion&, const ArmMotion&, const double*, double, double);
  bool (*static_pair_contact)(const ArmPoints&, const ArmPoints&, const double*);
  void (*pair_distances)(const ArmPoints&, const ArmPoints&, double*);
  void (*points_at)(const ArmMotion&, double, ArmPoints&);
};

const Kernels& kernels(SimdLevel level) {
  static const Kernels base{isa_base::motions_in_contact, isa_base::static_pair_contact,
                            isa_base::pair_distances, isa_base::points_at};
#if CELLSCHED_X86
  static const Kernels v4{isa_v4::motions_in_contact, isa_v4::static_pair_contact,
                          isa_v4::pair_distances, isa_v4::points_at};
  static const Kernels v3{isa_v3::motions_in_contact, isa_v3::static_pair_contact,
                          isa_v3::pair_distances, isa_v3::points_at};
  switch (level) {
    case SimdLevel::kAvx512: return v4;
    case SimdLevel::kAvx2: return v3;
    case SimdLevel::kBaseline: break;
  }
#else
  (void)level;
#endif
  return base;
}

}  // namespace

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
    if (v4) return SimdLevel::kAvx512;
    if (v3) return SimdLevel::kAvx2;
#endif
    return SimdLevel::kBaseline;
  }();
  return level;
}

CollisionChecker::CollisionChecker(const Problem& problem)
    : CollisionChecker(problem, best_simd_level()) {}

CollisionChecker::CollisionChecker(const Problem& problem, SimdLevel level)
    : problem_(problem), model_(std::make_unique<CollisionModel>()), level_(level) {
  if (static_cast<int>(level) > static_cast<int>(best_simd_level()))
    throw std::invalid_argument("CollisionChecker: this CPU does not support the requested SIMD level");
  CollisionModel& m = *model_;
  const Cell& cell = problem.cell();
  const int n = problem.n_tasks();
  m.n_robots = problem.n_robots();
  m.clearance = cell.collision.clearance;
  for (int r = 0; r < m.n_robots; ++r) {
    const Robot& robot = cell.robots[r];
    const RobotModel& model = robot.model;
    const OpwParameters& p = model.opw;
    const RobotTables& tab = problem.robot(r);
    ArmModel arm;
    arm.a1 = p.a1, arm.b = p.b, arm.c1 = p.c1, arm.c2 = p.c2;
    arm.k = std::hypot(p.a2, p.c3);
    const double psi = std::atan2(p.a2, p.c3);
    arm.cos_psi = std::cos(psi), arm.sin_psi = std::sin(psi);
    arm.wrist_to_tcp = Vec3(0, 0, p.c4) + model.tool.translation();
    arm.l5 = arm.wrist_to_tcp.norm();
    arm.l6 = std::hypot(arm.wrist_to_tcp.x(), arm.wrist_to_tcp.y());
    arm.tcp_on_flange_axis = arm.l6 == 0.0;
    arm.base_r = robot.base.linear();
    arm.base_t = robot.base.translation();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) arm.base[3 * r + c] = arm.base_r(r, c);
      arm.base[9 + r] = arm.base_t[r];
      arm.wrist_w[r] = arm.wrist_to_tcp[r];
    }
    // Every link point is Rz(θ1)·(a point that does not depend on θ1), so a base turned about z
    // only adds its yaw to θ1.
    constexpr double kUpright = 1e-12;
    arm.yaw_base = std::abs(arm.base_r(2, 2) - 1.0) < kUpright && std::abs(arm.base_r(0, 2)) < kUpright &&
                   std::abs(arm.base_r(1, 2)) < kUpright && std::abs(arm.base_r(2, 0)) < kUpright &&
                   std::abs(arm.base_r(2, 1)) < kUpright;
    arm.base_yaw = arm.yaw_base ? std::atan2(arm.base_r(1, 0), arm.base_r(0, 0)) : 0.0;
    arm.sign = p.sign_corrections;
    arm.offset = p.offsets;
    arm.radius = model.link_radius;
    arm.n_nodes = n * kConfigs + 1;
    arm.compact.assign(arm.n_nodes, -1);
    for (int node = 0; node < arm.n_nodes; ++node) {
      if (node == tab.home_node() || tab.valid[node]) {
        arm.compact[node] = arm.n_compact++;
        arm.node_of.push_back(node);
      }
    }
    arm.theta.resize(static_cast<std::size_t>(arm.n_compact) * kJoints);
    arm.points.resize(arm.n_compact);
    for (int c = 0; c < arm.n_compact; ++c) {
      const Joints& q = tab.joints[arm.node_of[c]];
      arm.angles(q, &arm.theta[static_cast<std::size_t>(c) * kJoints]);
      const auto pts = link_points(model, q);
      for (int i = 0; i < kLinkPoints; ++i) arm.points[c].set(i, arm.base_r * pts[i] + arm.base_t);
    }
    const std::size_t n_moves = static_cast<std::size_t>(arm.n_compact) * arm.n_compact;
    if (n_moves * sizeof(MoveBound) <= kMaxMoveTableBytes) {
      arm.moves.resize(n_moves);
      for (int ca = 0; ca < arm.n_compact; ++ca) {
        for (int cb = 0; cb < arm.n_compact; ++cb) {
          const int a = arm.node_of[ca], b = arm.node_of[cb];
          if (a == tab.home_node() || b == tab.home_node()) continue;  // never a move
          double err;
          compute_move_bound(arm, model, tab.joints[a], tab.joints[b], tab.tau(a, b),
                             arm.moves[static_cast<std::size_t>(ca) * arm.n_compact + cb], err);
          arm.mid_error = std::max(arm.mid_error, err);
        }
      }
    } else {
      // On-the-fly bounds: bound the float rounding of mid points from the coordinates' size.
      double extent = 0;
      for (const ArmPoints& ap : arm.points)
        for (int i = 0; i < kLinkPoints; ++i)
          extent = std::max({extent, std::abs(ap.x[i]), std::abs(ap.y[i]), std::abs(ap.z[i])});
      const double reach = std::abs(p.a1) + std::abs(p.b) + std::abs(p.c1) + std::abs(p.c2) +
                           arm.k + arm.l5;
      arm.mid_error = (extent + reach) * std::ldexp(1.0, -23);
    }
    m.arms.push_back(std::move(arm));
  }
  // Reach sphere of each arm: centred on P1, holding every link point of every configuration.
  auto reach_sphere = [&](int r, Vec3& centre) {
    const ArmModel& arm = m.arms[r];
    centre = arm.base_r * Vec3(0, 0, arm.c1) + arm.base_t;
    const double chain = std::hypot(arm.a1, arm.b) + std::abs(arm.c2) + arm.k + arm.l5;
    return std::max(std::abs(arm.c1), chain) + *std::max_element(arm.radius.begin(), arm.radius.end());
  };
  m.apart.assign(static_cast<std::size_t>(m.n_robots) * m.n_robots, 0);
  for (int a = 0; a < m.n_robots; ++a) {
    for (int b = a + 1; b < m.n_robots; ++b) {
      Vec3 ca, cb;
      const double ra = reach_sphere(a, ca), rb = reach_sphere(b, cb);
      m.apart[a * m.n_robots + b] = (ca - cb).norm() > ra + rb + m.clearance + kContactTolerance;
    }
  }
  m.lane_reach.resize(static_cast<std::size_t>(m.n_robots) * m.n_robots);
  m.static_contact.resize(m.lane_reach.size());
  for (int a = 0; a < m.n_robots; ++a) {
    for (int b = a + 1; b < m.n_robots; ++b) {
      auto& reach = m.lane_reach[a * m.n_robots + b];
      for (int i = 0; i < kLinks; ++i)
        for (int j = 0; j < kRowWidth; ++j)
          reach[lane(i, j)] = m.arms[a].radius[i] + m.arms[b].radius[j < kLinks ? j : 0] + m.clearance;
      const ArmModel& A = m.arms[a];
      const ArmModel& B = m.arms[b];
      const std::size_t cells = static_cast<std::size_t>(A.n_compact) * B.n_compact;
      if (cells > kMaxStaticTableBytes) continue;
      auto& table = m.static_contact[a * m.n_robots + b];
      table.resize(cells);
      for (int ca = 0; ca < A.n_compact; ++ca)
        for (int cb = 0; cb < B.n_compact; ++cb)
          table[static_cast<std::size_t>(ca) * B.n_compact + cb] =
              kernels(level_).static_pair_contact(A.points[ca], B.points[cb], reach.data());
    }
  }
}

CollisionChecker::~CollisionChecker() = default;

int CollisionChecker::count(int a, std::span<const TimelineInterval> ta, int b,
                            std::span<const TimelineInterval> tb,
                            std::vector<IntervalPair>* pairs) const {
  const CollisionModel& m = *model_;
  bool swapped = false;
  if (a > b) {
    std::swap(a, b);
    std::swap(ta, tb);
    swapped = true;
  }
  if (m.apart[a * m.n_robots + b]) return 0;
  const ArmModel& A = m.arms[a];
  const ArmModel& B = m.arms[b];
  const double* reach = m.lane_reach[a * m.n_robots + b].data();
  const std::vector<std::uint8_t>& table = m.static_contact[a * m.n_robots + b];
  const Kernels& kern = kernels(level_);
  // The move records are scattered over a large table: fetch them all before the sweep needs them.
  for (const auto& [arm, tl] : {std::pair{&A, ta}, std::pair{&B, tb}}) {
    if (arm->moves.empty()) continue;
    for (const TimelineInterval& iv : tl)
      if (!iv.is_static())
        __builtin_prefetch(&arm->moves[static_cast<std::size_t>(arm->compact[iv.from]) * arm->n_compact +
                                       arm->compact[iv.to]]);
  }
  ArmMotion ma, mb;
  int count = 0;
  std::size_t i = 0, j = 0;
  int set_i = -1, set_j = -1;
  while (i < ta.size() && j < tb.size()) {
    const TimelineInterval& ia = ta[i];
    const TimelineInterval& ib = tb[j];
    const double lo = std::max(ia.start, ib.start);
    const double hi = std::min(ia.end, ib.end);
    if (hi > lo) {
      bool contact;
      if (ia.is_static() && ib.is_static()) {
        const int ca = A.compact[ia.from], cb = B.compact[ib.from];
        contact = table.empty()
                      ? kern.static_pair_contact(A.points[ca], B.points[cb], reach)
                      : table[static_cast<std::size_t>(ca) * B.n_compact + cb] != 0;
      } else {
        if (set_i != static_cast<int>(i)) {
          setup_motion(A, problem_, a, ia, ma);
          set_i = static_cast<int>(i);
        }
        if (set_j != static_cast<int>(j)) {
          setup_motion(B, problem_, b, ib, mb);
          set_j = static_cast<int>(j);
        }
        contact = kern.motions_in_contact(ma, mb, reach, lo, hi);
      }
      if (contact) {
        ++count;
        if (pairs) {
          pairs->push_back(swapped ? IntervalPair{static_cast<int>(j), static_cast<int>(i)}
                                   : IntervalPair{static_cast<int>(i), static_cast<int>(j)});
        }
      }
    }
    if (ia.end < ib.end) {
      ++i;
    } else if (ib.end < ia.end) {
      ++j;
    } else {
      ++i;
      ++j;
    }
  }
  return count;
}

std::array<double, kLinks> CollisionChecker::link_speed_bounds(int robot, int from_node,
                                                               int to_node) const {
  const ArmModel& arm = model_->arms.at(robot);
  const int ca = arm.compact.at(from_node), cb = arm.compact.at(to_node);
  if (ca < 0 || cb < 0 || from_node == problem_.robot(robot).home_node() ||
      to_node == problem_.robot(robot).home_node())
    throw std::invalid_argument("link_speed_bounds: nodes " + std::to_string(from_node) + ", " +
                                std::to_string(to_node) + " are not valid task nodes");
  MoveBound mb;
  if (!arm.moves.empty()) {
    mb = arm.moves[static_cast<std::size_t>(ca) * arm.n_compact + cb];
  } else {
    load_move_bound(arm, problem_, robot, ca, cb, mb);
  }
  std::array<double, kLinks> v{};
  for (int l = 1; l < kLinks; ++l) v[l] = mb.speed[l - 1];
  return v;
}

std::array<Vec3, kLinkPoints> CollisionChecker::link_points_at(int robot,
                                                               const TimelineInterval& iv,
                                                               double t) const {
  const ArmModel& arm = model_->arms.at(robot);
  if (arm.compact.at(iv.from) < 0 || arm.compact.at(iv.to) < 0)
    throw std::invalid_argument("link_points_at: interval nodes are not valid");
  ArmMotion m;
  setup_motion(arm, problem_, robot, iv, m);
  ArmPoints p;
  kernels(level_).points_at(m, t, p);
  std::array<Vec3, kLinkPoints> out;
  for (int i = 0; i < kLinkPoints; ++i) out[i] = Vec3(p.x[i], p.y[i], p.z[i]);
  return out;
}

std::array<double, std::size_t{kLinks} * kLinks> link_pair_distances(const std::array<Vec3, kLinkPoints>& a,
                                                        const std::array<Vec3, kLinkPoints>& b) {
  ArmPoints pa, pb;
  for (int i = 0; i < kLinkPoints; ++i) {
    pa.set(i, a[i]);
    pb.set(i, b[i]);
  }
  std::array<double, std::size_t{kLinks} * kLinks> out;
  kernels(best_simd_level()).pair_distances(pa, pb, out.data());
  return out;
}

int CollisionChecker::count(const Schedule& s) const {
  const std::vector<Timeline> timelines = build_timelines(problem_, s);
  int total = 0;
  for (int a = 0; a < static_cast<int>(timelines.size()); ++a)
    for (int b = a + 1; b < static_cast<int>(timelines.size()); ++b)
      total += count(a, timelines[a], b, timelines[b]);
  return total;
}

// ---- Timelines -------------------------------------------------------------------------------

double tour_cycle_time(const Problem& problem, int robot, std::span<const int> nodes) {
  const RobotTables& tab = problem.robot(robot);
  double t = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (i > 0) t += tab.tau(nodes[i - 1], nodes[i]);
    t += problem.dwell(nodes[i] / kConfigs);
  }
  if (nodes.size() > 1) t += tab.tau(nodes.back(), nodes.front());
  return t;
}

double append_timeline(const Problem& problem, int robot, std::span<const int> nodes,
                       double cycle_time, Timeline& out) {
  const RobotTables& tab = problem.robot(robot);
  if (nodes.empty()) {
    if (cycle_time > 0.0) out.push_back({0.0, cycle_time, tab.home_node(), tab.home_node()});
    return 0.0;
  }
  double t = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (i > 0) {
      const double s = t;
      t += tab.tau(nodes[i - 1], nodes[i]);
      if (t > s) out.push_back({s, t, nodes[i - 1], nodes[i]});
    }
    const double s = t;
    t += problem.dwell(nodes[i] / kConfigs);
    if (t > s) out.push_back({s, t, nodes[i], nodes[i]});
  }
  if (nodes.size() > 1) {
    const double s = t;
    t += tab.tau(nodes.back(), nodes.front());
    if (t > s) out.push_back({s, t, nodes.back(), nodes.front()});
  }
  if (cycle_time > t) out.push_back({t, cycle_time, nodes.front(), nodes.front()});
  return t;
}

std::vector<Timeline> build_timelines(const Problem& problem, const Schedule& s) {
  const int robots = static_cast<int>(s.tours.size());
  if (robots > problem.n_robots())
    throw std::invalid_argument("schedule has " + std::to_string(robots) +
                                " tours but the cell has " + std::to_string(problem.n_robots()) +
                                " robots");
  std::vector<std::vector<int>> nodes(robots);
  double T = 0.0;
  for (int r = 0; r < robots; ++r) {
    const RobotTables& tab = problem.robot(r);
    for (std::size_t v = 0; v < s.tours[r].visits.size(); ++v) {
      const Visit& visit = s.tours[r].visits[v];
      if (visit.task < 0 || visit.task >= problem.n_tasks() || visit.config < 0 ||
          visit.config >= kConfigs || !tab.valid[tab.node(visit.task, visit.config)])
        throw std::invalid_argument("robot " + std::to_string(r) + " visit " + std::to_string(v) +
                                    ": no valid configuration " + std::to_string(visit.config) +
                                    " at task index " + std::to_string(visit.task));
      nodes[r].push_back(tab.node(visit.task, visit.config));
    }
    T = std::max(T, tour_cycle_time(problem, r, nodes[r]));
  }
  std::vector<Timeline> out(robots);
  for (int r = 0; r < robots; ++r) append_timeline(problem, r, nodes[r], T, out[r]);
  return out;
}

}  // namespace cellsched
