// The hot path of the collision check: link-pair gap kernel, fast forward kinematics and the
// broad/narrow phase of one interval pair. Included by collision.cpp once per instruction-set
// level, inside a namespace and a `#pragma GCC target` region, with CELLSCHED_SQRT8 defined as
// that level's square root of eight doubles and CELLSCHED_MASK8 as its lane mask (bit j set
// when lane j of a comparison is true), and optionally CELLSCHED_MIN8 / CELLSCHED_MAX8 (minpd,
// maxpd), CELLSCHED_GT8 (compare into a lane mask), CELLSCHED_SPLAT8 (broadcast) and
// CELLSCHED_NATIVE_SELECT (blend by a mask natively) where the level does those better than GCC's
// generic lowering. Everything here is written so that GCC vectorises it: eight-lane vector
// types, branch-free selects through select8, no library calls (docs/architecture.md, "The
// collision kernels").
// NOLINTBEGIN (not a standalone header)

inline double min2(double a, double b) noexcept { return b < a ? b : a; }
inline double max2(double a, double b) noexcept { return a < b ? b : a; }
inline double clamp01(double x) noexcept { return min2(max2(x, 0.0), 1.0); }

__attribute__((always_inline)) inline V8 load8(const double* p) noexcept {
  V8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
__attribute__((always_inline)) inline void store8(double* p, V8 v) noexcept {
  std::memcpy(p, &v, sizeof v);
}
#ifdef CELLSCHED_MIN8
// One instruction each (the compare-and-select form becomes a compare and a masked move).
__attribute__((always_inline)) inline V8 min8(V8 a, V8 b) noexcept { return CELLSCHED_MIN8(b, a); }
__attribute__((always_inline)) inline V8 max8(V8 a, V8 b) noexcept { return CELLSCHED_MAX8(b, a); }
#else
__attribute__((always_inline)) inline V8 min8(V8 a, V8 b) noexcept { return b < a ? b : a; }
__attribute__((always_inline)) inline V8 max8(V8 a, V8 b) noexcept { return a < b ? b : a; }
#endif

// Lane masks (all bits set where true) and blends by them. GCC 12 lowers a comparison of
// eight-lane vectors into a mask, and a blend by a mask held in a variable, lane by lane with
// branches on targets narrower than 512 bits; so the levels below AVX-512 define
// CELLSCHED_GT8 with their own compare instructions and blend by bitwise operations, which every
// target has at full width. AVX-512 compares into mask registers and blends with them natively.
__attribute__((always_inline)) inline V8i gt8(V8 a, V8 b) noexcept {
#ifdef CELLSCHED_GT8
  return CELLSCHED_GT8(a, b);
#else
  return a > b;
#endif
}
__attribute__((always_inline)) inline V8i lt8(V8 a, V8 b) noexcept { return gt8(b, a); }
/// x in every lane.
__attribute__((always_inline)) inline V8 splat8(double x) noexcept {
#ifdef CELLSCHED_SPLAT8
  return CELLSCHED_SPLAT8(x);  // below AVX-512, broadcasts: GCC's own splat spills eight stores
#else
  return V8{} + x;
#endif
}
/// m ? a : b, lane by lane (m from gt8, lt8 or bit_mask).
__attribute__((always_inline)) inline V8 select8(V8i m, V8 a, V8 b) noexcept {
#ifdef CELLSCHED_NATIVE_SELECT
  return m ? a : b;
#else
  return (V8)(((V8i)a & m) | ((V8i)b & ~m));
#endif
}
/// A mask for select8 from lanes that hold 0 or 1.
__attribute__((always_inline)) inline V8i bit_mask(V8i bits) noexcept {
#ifdef CELLSCHED_NATIVE_SELECT
  return bits;
#else
  return -bits;  // by arithmetic: integer comparisons are lowered lane by lane below AVX-512
#endif
}

__attribute__((always_inline)) inline V8 clamp01(V8 x) noexcept {
  const V8 zero = {}, one = zero + 1.0;
  return min8(max8(x, zero), one);
}

/// sin and cos of a vector of angles (|x| < 2^30), accurate to 2e-10.
__attribute__((always_inline)) inline void fast_sincos(V8 x, V8& s, V8& c) noexcept {
  // Reduction by π/2 in two parts (Cody–Waite), Taylor polynomials on [−π/4, π/4], quadrant by
  // selects.
  using V = V8;
  using Vi = V8i;
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;  // first 33 bits of π/2
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // π/2 − kPio2Hi
  constexpr double kRoundMagic = 6755399441055744.0;      // 1.5·2^52: adding it rounds to integer
  const V big = x * kTwoOverPi + kRoundMagic;
  const V k = big - kRoundMagic;
  const Vi q = (Vi)big;  // the bits of big; the low ones hold k mod 2^51
  const V r = (x - k * kPio2Hi) - k * kPio2Lo;
  const V z = r * r;
  // Taylor polynomials on |r| ≤ π/4: errors below 7e-12 (sin, degree 11) and 1.2e-10 (cos,
  // degree 10), i.e. below 1 nm at the arms' reach; kDistanceSlack covers them.
  const V sr =
      r +
      r * z *
          ((((-2.5052108385441720e-8 * z + 2.7557319223985893e-6) * z - 1.9841269841269841e-4) * z +
            8.3333333333333333e-3) *
               z -
           1.6666666666666667e-1);
  const V cr =
      1.0 - 0.5 * z +
      z * z *
          (((-2.7557319223985891e-7 * z + 2.4801587301587302e-5) * z - 1.3888888888888889e-3) * z +
           4.1666666666666667e-2);
  const Vi odd = bit_mask(q & 1);
  const V s0 = select8(odd, cr, sr);
  const V c0 = select8(odd, sr, cr);
  // Negation flips the sign bit: bit 1 of q (of q + 1) moved there.
  s = (V)((Vi)s0 ^ ((q & 2) << 62));
  c = (V)((Vi)c0 ^ (((q + 1) & 2) << 62));
}

/// The link segments of two arms at one instant, ready for the gap kernel.
struct Segments {
  V8 qx, qy, qz, ex, ey, ez, e, inv_e;  // B's segments, one a lane (lanes 5…7: zero-length at P5)
  alignas(64) double px[kRowWidth], py[kRowWidth], pz[kRowWidth];  // A's, one a row
  alignas(64) double dx[kRowWidth], dy[kRowWidth], dz[kRowWidth], aa[kRowWidth], inv_aa[kRowWidth];
};

constexpr double kDegenerateSq = 1e-24;
constexpr double kParallel = 1e-14;

__attribute__((always_inline)) inline void prepare_segments(const ArmPoints& A, const ArmPoints& B,
                                                            Segments& sg) noexcept {
  static_assert(kRowWidth == 8);
  sg.qx = load8(B.x), sg.qy = load8(B.y), sg.qz = load8(B.z);
  sg.ex = load8(B.x + 1) - sg.qx, sg.ey = load8(B.y + 1) - sg.qy, sg.ez = load8(B.z + 1) - sg.qz;
  sg.e = sg.ex * sg.ex + sg.ey * sg.ey + sg.ez * sg.ez;
  sg.inv_e = 1.0 / max8(sg.e, splat8(kDegenerateSq));
  const V8 px = load8(A.x), py = load8(A.y), pz = load8(A.z);
  const V8 dx = load8(A.x + 1) - px, dy = load8(A.y + 1) - py, dz = load8(A.z + 1) - pz;
  const V8 a = dx * dx + dy * dy + dz * dz;
  store8(sg.px, px), store8(sg.py, py), store8(sg.pz, pz);
  store8(sg.dx, dx), store8(sg.dy, dy), store8(sg.dz, dz), store8(sg.aa, a);
  store8(sg.inv_aa, 1.0 / max8(a, splat8(kDegenerateSq)));
}

/// Gaps (surface distance minus clearance) of segment i of A and, lane j, segment j of B.
__attribute__((always_inline)) inline V8 row_gap(const Segments& sg, const double* reach,
                                                 int i) noexcept {
  // Closest points of segments after Ericson, Real-Time Collision Detection §5.1.9, branch-free:
  // s from the lines' closest points (0 when parallel or degenerate), t from s, then t clamped and
  // s recomputed.
  const V8 px = splat8(sg.px[i]), py = splat8(sg.py[i]), pz = splat8(sg.pz[i]);
  const V8 dx1 = splat8(sg.dx[i]), dy1 = splat8(sg.dy[i]), dz1 = splat8(sg.dz[i]);
  const V8 a = splat8(sg.aa[i]), inv_a = splat8(sg.inv_aa[i]);
  const V8 rx = px - sg.qx, ry = py - sg.qy, rz = pz - sg.qz;
  const V8 bb = dx1 * sg.ex + dy1 * sg.ey + dz1 * sg.ez;
  const V8 c = dx1 * rx + dy1 * ry + dz1 * rz;
  const V8 f = sg.ex * rx + sg.ey * ry + sg.ez * rz;
  const V8 ae = a * sg.e;
  const V8 denom = ae - bb * bb;
  const V8i skew = gt8(denom, kParallel * ae);
  const V8 s_line = (bb * f - c * sg.e) / select8(skew, denom, splat8(1.0));
  const V8 s0 = select8(skew, clamp01(s_line), V8{});
  const V8 t = clamp01((bb * s0 + f) * sg.inv_e);
  const V8 s = clamp01((bb * t - c) * inv_a);
  const V8 dx = rx + s * dx1 - t * sg.ex;
  const V8 dy = ry + s * dy1 - t * sg.ey;
  const V8 dz = rz + s * dz1 - t * sg.ez;
  return CELLSCHED_SQRT8(dx * dx + dy * dy + dz * dz) - load8(reach + lane(i, 0));
}

/// Gaps of the 25 link pairs between two arms (lane 8·i + j), for the rows i in `rows` only.
__attribute__((always_inline)) inline void link_gaps(const ArmPoints& A, const ArmPoints& B,
                                                     const double* reach, std::uint32_t rows,
                                                     double* gap) noexcept {
  Segments sg;
  prepare_segments(A, B, sg);
  for (std::uint32_t rs = rows; rs; rs &= rs - 1) {
    const int i = std::countr_zero(rs);
    store8(gap + lane(i, 0), row_gap(sg, reach, i));
  }
}

/// Contact of two arms with static poses: some link-pair gap below kContactTolerance (as in
/// motion).
bool static_pair_contact(const ArmPoints& A, const ArmPoints& B, const double* reach) noexcept {
  alignas(64) double gap[kLanes];
  link_gaps(A, B, reach, kAllRows, gap);
  bool contact = false;
  for (int i = 0; i < kLinks; ++i)
    for (int j = 0; j < kLinks; ++j) contact |= gap[lane(i, j)] < kContactTolerance;
  return contact;
}

void pair_distances(const ArmPoints& A, const ArmPoints& B, double* out) noexcept {
  alignas(64) double reach[kLanes] = {};
  alignas(64) double gap[kLanes];
  link_gaps(A, B, reach, kAllRows, gap);
  for (int i = 0; i < kLinks; ++i)
    for (int j = 0; j < kLinks; ++j) out[i * kLinks + j] = gap[lane(i, j)];
}

/// World link points P2…P5 (as link_points) from sin and cos of the paper angles; P0, P1 stay.
__attribute__((always_inline)) inline void place(const ArmModel& arm, const double* s,
                                                 const double* c, ArmPoints& out) noexcept {
  const double s23 = s[1] * c[2] + c[1] * s[2];
  const double c23 = c[1] * c[2] - s[1] * s[2];
  const double sp = s23 * arm.cos_psi + c23 * arm.sin_psi;  // sin(θ2 + θ3 + ψ3)
  const double cp = c23 * arm.cos_psi - s23 * arm.sin_psi;
  // P2…P5 in the base frame (P0 and P1 never move and are left as they are in `out`).
  double px[4], py[4], pz[4];
  px[0] = c[0] * arm.a1 - s[0] * arm.b, py[0] = s[0] * arm.a1 + c[0] * arm.b, pz[0] = arm.c1;
  const double x3 = arm.a1 + arm.c2 * s[1];
  px[1] = c[0] * x3 - s[0] * arm.b, py[1] = s[0] * x3 + c[0] * arm.b,
  pz[1] = arm.c1 + arm.c2 * c[1];
  const double x4 = x3 + arm.k * sp;
  px[2] = c[0] * x4 - s[0] * arm.b, py[2] = s[0] * x4 + c[0] * arm.b, pz[2] = pz[1] + arm.k * cp;
  // P5 = P4 + R_0c(θ1, θ23)·R_ce(θ4, θ5, θ6)·w.
  const double wx = arm.wrist_w[0], wy = arm.wrist_w[1], wz = arm.wrist_w[2];
  const double s4 = s[3], c4 = c[3], s5 = s[4], c5 = c[4];
  // u = R_ce·w; with the TCP on the flange axis (the usual tool) θ6 drops out.
  double ux = c4 * s5 * wz, uy = s4 * s5 * wz, uz = c5 * wz;
  if (!arm.tcp_on_flange_axis) {
    const double s6 = s[5], c6 = c[5];
    ux += (c4 * c5 * c6 - s4 * s6) * wx + (-c4 * c5 * s6 - s4 * c6) * wy;
    uy += (s4 * c5 * c6 + c4 * s6) * wx + (-s4 * c5 * s6 + c4 * c6) * wy;
    uz += -s5 * c6 * wx + s5 * s6 * wy;
  }
  const double vx = c[0] * c23 * ux - s[0] * uy + c[0] * s23 * uz;
  const double vy = s[0] * c23 * ux + c[0] * uy + s[0] * s23 * uz;
  const double vz = -s23 * ux + c23 * uz;
  px[3] = px[2] + vx, py[3] = py[2] + vy, pz[3] = pz[2] + vz;
  if (arm.yaw_base) {  // the yaw is already in θ1
    for (int i = 0; i < 4; ++i) {
      out.x[i + 2] = px[i] + arm.base[9];
      out.y[i + 2] = py[i] + arm.base[10];
      out.z[i + 2] = pz[i] + arm.base[11];
    }
  } else {
    for (int i = 0; i < 4; ++i) {
      out.x[i + 2] = arm.base[0] * px[i] + arm.base[1] * py[i] + arm.base[2] * pz[i] + arm.base[9];
      out.y[i + 2] = arm.base[3] * px[i] + arm.base[4] * py[i] + arm.base[5] * pz[i] + arm.base[10];
      out.z[i + 2] = arm.base[6] * px[i] + arm.base[7] * py[i] + arm.base[8] * pz[i] + arm.base[11];
    }
  }
  // Entries 6…8 repeat P5 (see ArmPoints).
  for (int i = kLinkPoints; i < ArmPoints::kStored; ++i)
    out.x[i] = out.x[5], out.y[i] = out.y[5], out.z[i] = out.z[5];
}

/// Paper angles of a moving arm at time t of its interval (lanes 6, 7: zero).
__attribute__((always_inline)) inline V8 angles_at(const ArmMotion& m, double t) noexcept {
  const double u = clamp01((t - m.start) * m.inv_tau);
  return load8(m.theta0) + u * load8(m.dtheta);
}

/// Link points of the moving arms at instants t[k] into pa[k], pb[k] (fixed points already set).
template <int K>
__attribute__((always_inline)) inline void motions_at(const ArmMotion& A, const ArmMotion& B,
                                                      const double* t, ArmPoints* pa,
                                                      ArmPoints* pb) noexcept {
  // All the arms' angle vectors go through sin/cos side by side so that their chains overlap.
  alignas(64) double s[2 * K][8], c[2 * K][8];
  if (A.moving && B.moving) {
    V8 x[2 * K], sv[2 * K], cv[2 * K];
    for (int k = 0; k < K; ++k) x[2 * k] = angles_at(A, t[k]), x[2 * k + 1] = angles_at(B, t[k]);
    for (int m = 0; m < 2 * K; ++m) fast_sincos(x[m], sv[m], cv[m]);
    for (int m = 0; m < 2 * K; ++m) store8(s[m], sv[m]), store8(c[m], cv[m]);
    for (int k = 0; k < K; ++k) {
      place(*A.arm, s[2 * k], c[2 * k], pa[k]);
      place(*B.arm, s[2 * k + 1], c[2 * k + 1], pb[k]);
    }
    return;
  }
  const ArmMotion& m = A.moving ? A : B;
  V8 x[K], sv[K], cv[K];
  for (int k = 0; k < K; ++k) x[k] = angles_at(m, t[k]);
  for (int k = 0; k < K; ++k) fast_sincos(x[k], sv[k], cv[k]);
  for (int k = 0; k < K; ++k) store8(s[k], sv[k]), store8(c[k], cv[k]);
  for (int k = 0; k < K; ++k) place(*m.arm, s[k], c[k], A.moving ? pa[k] : pb[k]);
}

/// Link points of one arm at time t of its interval (for tests).
void points_at(const ArmMotion& m, double t, ArmPoints& out) noexcept {
  out = m.ref;
  if (!m.moving) return;
  alignas(64) double s[8], c[8];
  V8 sv, cv;
  fast_sincos(angles_at(m, t), sv, cv);
  store8(s, sv);
  store8(c, cv);
  place(*m.arm, s, c, out);
}

/// Row gaps of a sample for window_step, computed from the segments of an instant.
struct SampledGaps {
  const Segments* sg;
  const double* reach;
  __attribute__((always_inline)) V8 operator()(int i) const noexcept {
    return row_gap(*sg, reach, i);
  }
};
/// Row gaps of a sample for window_step, stored earlier.
struct StoredGaps {
  const double* gap;
  __attribute__((always_inline)) V8 operator()(int i) const noexcept {
    return load8(gap + lane(i, 0));
  }
};

/// What one sample tells about its window.
struct WindowStep {
  bool contact;               ///< contact at the sample
  double r_min;               ///< smallest certified radius of the window's lanes
  std::uint64_t left, right;  ///< lanes still uncertified left and right of the sample
};

/// One sample at t of window w: per active row the gaps, radii (g − slack)/V, contact, uncovered
/// lanes.
template <class RowGap>
__attribute__((always_inline)) inline WindowStep window_step(const Window& w, double t,
                                                             double slack, std::uint32_t rows,
                                                             const double* inv_speed,
                                                             RowGap row) noexcept {
  const V8i lane_index = {0, 1, 2, 3, 4, 5, 6, 7};
  V8 r_lanes = splat8(kInf);
  unsigned contact = 0;
  std::uint64_t left = 0, right = 0;
  for (std::uint32_t rs = rows; rs; rs &= rs - 1) {
    const int i = std::countr_zero(rs);
    const unsigned on = (w.active >> (i * kRowWidth)) & 0xFFu;
    const V8 g = row(i);
    const V8 rad = (g - splat8(slack)) * load8(inv_speed + lane(i, 0));
    contact |= on & CELLSCHED_MASK8(lt8(g, splat8(kContactTolerance)));
    const V8i on_lanes = bit_mask(((V8i{} + static_cast<long long>(on)) >> lane_index) & 1);
    r_lanes = min8(r_lanes, select8(on_lanes, rad, splat8(kInf)));
    left |= static_cast<std::uint64_t>(on & CELLSCHED_MASK8(gt8(splat8(t) - rad, splat8(w.a))))
            << (i * kRowWidth);
    right |= static_cast<std::uint64_t>(on & CELLSCHED_MASK8(lt8(splat8(t) + rad, splat8(w.b))))
             << (i * kRowWidth);
  }
  double r_min = r_lanes[0];
  for (int j = 1; j < kRowWidth; ++j) r_min = min2(r_min, r_lanes[j]);
  return {contact != 0, r_min, left, right};
}

/// Pushes the parts of w that the sample at t leaves uncertified, right first (left is taken next).
__attribute__((always_inline)) inline void push_children(const Window& w, double t,
                                                         const WindowStep& step, Window* stack,
                                                         int& top) noexcept {
  const double left_end = min2(t - step.r_min, w.b), right_start = max2(t + step.r_min, w.a);
  if (right_start < w.b && step.right) stack[top++] = {right_start, w.b, step.right};
  if (left_end > w.a && step.left) stack[top++] = {w.a, left_end, step.left};
}

/// Arm B's per-link speed bounds as a row of lanes (lanes j ≥ 5 repeat link 0).
__attribute__((always_inline)) inline V8 row_speeds(const ArmMotion& B) noexcept {
  alignas(64) double vb_lanes[kRowWidth];
  for (int j = 0; j < kRowWidth; ++j) vb_lanes[j] = B.speed[j < kLinks ? j : 0];
  return load8(vb_lanes);
}

/// Broad phase (one arm standing still): the lanes that may touch in [lo, hi]; fills all of `gap`.
__attribute__((always_inline)) inline std::uint64_t broad_phase_lanes(
    const ArmMotion& A, const ArmMotion& B, const double* reach, double lo, double hi, double slack,
    V8 vb, double* gap) noexcept {
  const double ha = max2(A.ref_time - lo, hi - A.ref_time);
  const double hb = max2(B.ref_time - lo, hi - B.ref_time);
  // One arm stands still, so the reference positions are those of a real instant: lane (i, j)
  // cannot touch in [lo, hi] when its gap there exceeds V_A,i·h_A + V_B,j·h_B. (With both arms
  // moving, the reference instants differ and such a test, grown by V·τ/2, hardly ever
  // dismisses a lane in cells where the robots share a workspace; the first sample does better.)
  link_gaps(A.ref, B.ref, reach, kAllRows, gap);
  std::uint64_t active = 0;
  for (int i = 0; i < kLinks; ++i) {
    const V8 bound = load8(gap + lane(i, 0)) - splat8(slack) - splat8(A.speed[i] * ha) - vb * hb;
    active |= static_cast<std::uint64_t>(CELLSCHED_MASK8(lt8(bound, V8{})) & 0x1Fu)
              << (i * kRowWidth);
  }
  return active;
}

/// 1 / (V_A,i + V_B,j) per lane, 1e300 where neither link moves.
__attribute__((always_inline)) inline void inverse_speeds(const ArmMotion& A, V8 vb,
                                                          double* inv_speed) noexcept {
  for (int i = 0; i < kLinks; ++i) {
    const V8 v = splat8(A.speed[i]) + vb;
    const V8i moving = gt8(v, V8{});
    store8(inv_speed + lane(i, 0),
           select8(moving, 1.0 / select8(moving, v, splat8(1.0)), splat8(1e300)));
  }
}

/// The broad phase's gaps as the first sample of the window on the stack (one arm moving).
__attribute__((always_inline)) inline bool first_sample(const ArmMotion& A, const ArmMotion& B,
                                                        const double* gap, const double* inv_speed,
                                                        double slack, Window* stack,
                                                        int& top) noexcept {
  // The gaps are those of a real instant: the moving arm's reference time, maybe outside [lo, hi].
  const Window w = stack[--top];
  const double t = A.moving ? A.ref_time : B.ref_time;
  const WindowStep step =
      window_step(w, t, slack, active_rows(w.active), inv_speed, StoredGaps{gap});
  if (step.contact && t >= w.a && t <= w.b) {
    CELLSCHED_STAT(contact++);
    return true;
  }
  if (!(t >= w.a && t <= w.b) && !(step.r_min > 0.0)) {
    stack[top++] = w;  // a reference instant outside the window that certifies nothing
  } else {
    push_children(w, t, step, stack, top);
  }
  return false;
}

/// Samples the two windows on top of the stack side by side (their chains overlap); true: contact.
__attribute__((always_inline)) inline bool sample_two(const ArmMotion& A, const ArmMotion& B,
                                                      const double* reach, const double* inv_speed,
                                                      ArmPoints* pa, ArmPoints* pb, Window* stack,
                                                      int& top) noexcept {
  const Window w1 = stack[--top];  // the earlier window
  const Window w2 = stack[--top];
  CELLSCHED_STAT(samples += 2);
  const double t[2] = {0.5 * (w1.a + w1.b), 0.5 * (w2.a + w2.b)};
  motions_at<2>(A, B, t, pa, pb);
  Segments sg1, sg2;
  prepare_segments(pa[0], pb[0], sg1);
  prepare_segments(pa[1], pb[1], sg2);
  const std::uint32_t rows1 = active_rows(w1.active), rows2 = active_rows(w2.active);
  const WindowStep s1 =
      window_step(w1, t[0], kDistanceSlack, rows1, inv_speed, SampledGaps{&sg1, reach});
  const WindowStep s2 =
      window_step(w2, t[1], kDistanceSlack, rows2, inv_speed, SampledGaps{&sg2, reach});
  if (s1.contact || s2.contact) {
    CELLSCHED_STAT(contact++);
    return true;
  }
  push_children(w2, t[1], s2, stack, top);  // the later window's children below
  push_children(w1, t[0], s1, stack, top);
  return false;
}

/// Samples the window on top of the stack at its midpoint; true: contact.
__attribute__((always_inline)) inline bool sample_one(const ArmMotion& A, const ArmMotion& B,
                                                      const double* reach, const double* inv_speed,
                                                      ArmPoints* pa, ArmPoints* pb, Window* stack,
                                                      int& top) noexcept {
  const Window w = stack[--top];
  CELLSCHED_STAT(samples++);
  const double t = 0.5 * (w.a + w.b);
  motions_at<1>(A, B, &t, pa, pb);
  Segments sg;
  prepare_segments(pa[0], pb[0], sg);
  const WindowStep step =
      window_step(w, t, kDistanceSlack, active_rows(w.active), inv_speed, SampledGaps{&sg, reach});
  if (step.contact) {
    CELLSCHED_STAT(contact++);
    return true;
  }
  push_children(w, t, step, stack, top);
  return false;
}

/// Is there contact between the two arms somewhere in [lo, hi]? (Broad then narrow phase.)
bool motions_in_contact(const ArmMotion& A, const ArmMotion& B, const double* reach, double lo,
                        double hi) {
  // Only the rows of the active lanes are ever read, and the broad phase writes all rows of
  // `gap` before they are read, so neither array needs clearing.
  alignas(64) double gap[kLanes];
  alignas(64) double inv_speed[kLanes];
  const double slack = kDistanceSlack + A.ref_error + B.ref_error;
  const V8 vb = row_speeds(B);
  CELLSCHED_STAT(pairs++);
  const std::uint64_t active =
      A.moving && B.moving ? kValidLanes : broad_phase_lanes(A, B, reach, lo, hi, slack, vb, gap);
  if (!active) {
    CELLSCHED_STAT(broad_out++);
    return false;
  }
  inverse_speeds(A, vb, inv_speed);
  CELLSCHED_STAT(narrow++);
  // Narrow phase: conservative advancement around window midpoints, depth first, two windows at a
  // time where the stack holds two (their samples are independent, so their dependency chains
  // overlap; the answer, whether some sample finds contact inside its window, does not depend on
  // the order).
  Window stack[kMaxWindows];
  int top = 0;
  stack[top++] = {lo, hi, active};
  ArmPoints pa[2] = {A.ref, A.ref}, pb[2] = {B.ref, B.ref};
  if (A.moving != B.moving && first_sample(A, B, gap, inv_speed, slack, stack, top)) return true;
  while (top > 0) {
    const bool contact = top >= 2 && top <= kBatchedDepth
                             ? sample_two(A, B, reach, inv_speed, pa, pb, stack, top)
                             : sample_one(A, B, reach, inv_speed, pa, pb, stack, top);
    if (contact) return true;
    if (top > kMaxWindows - 4) return true;  // unreachable (see kMaxWindows); stay conservative
  }
  return false;
}

// NOLINTEND
