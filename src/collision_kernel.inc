// The hot path of the collision check: link-pair gap kernel, fast forward kinematics and the
// broad/narrow phase of one interval pair. Included by collision.cpp once per instruction-set
// level, inside a namespace and a `#pragma GCC target` region, with CELLSCHED_SQRT8 defined as
// that level's square root of eight doubles and CELLSCHED_MASK8 as its lane mask (bit j set
// when lane j of a comparison is true). Everything here is written so that GCC vectorises
// it: eight-lane vector types, branch-free selects, no library calls.
// NOLINTBEGIN (not a standalone header)

inline double min2(double a, double b) noexcept { return b < a ? b : a; }
inline double max2(double a, double b) noexcept { return a < b ? b : a; }
inline double clamp01(double x) noexcept { return min2(max2(x, 0.0), 1.0); }

inline V8 load8(const double* p) noexcept {
  V8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store8(double* p, V8 v) noexcept { std::memcpy(p, &v, sizeof v); }
inline V8 min8(V8 a, V8 b) noexcept { return b < a ? b : a; }
inline V8 max8(V8 a, V8 b) noexcept { return a < b ? b : a; }
inline V8 clamp01(V8 x) noexcept {
  const V8 zero = {}, one = zero + 1.0;
  return min8(max8(x, zero), one);
}

/// sin and cos of a vector of angles (|x| < 2^30), accurate to 2e-10. Reduction by π/2 in
/// two parts (Cody–Waite), Taylor polynomials on [−π/4, π/4], quadrant by selects.
template <class V = V8, class Vi = V8i>
__attribute__((always_inline)) inline void fast_sincos(V x, V& s, V& c) noexcept {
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
  const V sr = r + r * z * ((((-2.5052108385441720e-8 * z + 2.7557319223985893e-6) * z -
                               1.9841269841269841e-4) * z + 8.3333333333333333e-3) * z -
                             1.6666666666666667e-1);
  const V cr = 1.0 - 0.5 * z +
               z * z * (((-2.7557319223985891e-7 * z + 2.4801587301587302e-5) * z -
                         1.3888888888888889e-3) * z + 4.1666666666666667e-2);
  const Vi odd = (q & 1) != 0;
  const V s0 = odd ? cr : sr;
  const V c0 = odd ? sr : cr;
  s = (q & 2) != 0 ? -s0 : s0;
  c = ((q + 1) & 2) != 0 ? -c0 : c0;
}

/// Two independent fast_sincos evaluations, written side by side so that their dependency chains
/// are scheduled together.
__attribute__((always_inline)) inline void fast_sincos2(V8 x, V8 y, V8& sx, V8& cx, V8& sy,
                                                       V8& cy) noexcept {
  fast_sincos(x, sx, cx);
  fast_sincos(y, sy, cy);
}

/// Gap (surface distance minus clearance) of the 25 link pairs between two arms: lane 8·i + j for
/// segment i of A and segment j of B, computed for the rows i in `rows` only. Closest points of
/// segments after Ericson, Real-Time Collision Detection §5.1.9, branch-free: s from the lines'
/// closest points (0 when parallel or degenerate), t from s, then t clamped and s recomputed.
__attribute__((always_inline)) inline void link_gaps(const ArmPoints& A, const ArmPoints& B,
                                                    const double* reach, std::uint32_t rows,
                                                    double* gap) noexcept {
  static_assert(kRowWidth == 8);
  constexpr double kDegenerateSq = 1e-24;
  constexpr double kParallel = 1e-14;
  // B's segments, one per lane (lanes 5…7 hold zero-length copies of P5).
  const V8 qx = load8(B.x), qy = load8(B.y), qz = load8(B.z);
  const V8 ex = load8(B.x + 1) - qx, ey = load8(B.y + 1) - qy, ez = load8(B.z + 1) - qz;
  const V8 e = ex * ex + ey * ey + ez * ez;
  const V8 inv_e = 1.0 / max8(e, V8{} + kDegenerateSq);
  // A's segments likewise, turned into per-row scalars below.
  alignas(64) double adx[kRowWidth], ady[kRowWidth], adz[kRowWidth], aa[kRowWidth],
      inv_aa[kRowWidth];
  {
    const V8 px = load8(A.x), py = load8(A.y), pz = load8(A.z);
    const V8 dx = load8(A.x + 1) - px, dy = load8(A.y + 1) - py, dz = load8(A.z + 1) - pz;
    const V8 a = dx * dx + dy * dy + dz * dz;
    store8(adx, dx), store8(ady, dy), store8(adz, dz), store8(aa, a);
    store8(inv_aa, 1.0 / max8(a, V8{} + kDegenerateSq));
  }
  for (std::uint32_t rs = rows; rs; rs &= rs - 1) {
    const int i = std::countr_zero(rs);
    const double px = A.x[i], py = A.y[i], pz = A.z[i];
    const double dx1 = adx[i], dy1 = ady[i], dz1 = adz[i];
    const double a = aa[i], inv_a = inv_aa[i];
    const V8 rx = px - qx, ry = py - qy, rz = pz - qz;
    const V8 bb = dx1 * ex + dy1 * ey + dz1 * ez;
    const V8 c = dx1 * rx + dy1 * ry + dz1 * rz;
    const V8 f = ex * rx + ey * ry + ez * rz;
    const V8 ae = a * e;
    const V8 denom = ae - bb * bb;
    const V8i skew = denom > kParallel * ae;
    const V8 s_line = (bb * f - c * e) / (skew ? denom : V8{} + 1.0);
    const V8 s0 = skew ? clamp01(s_line) : V8{};
    const V8 t = clamp01((bb * s0 + f) * inv_e);
    const V8 s = clamp01((bb * t - c) * inv_a);
    const V8 dx = rx + s * dx1 - t * ex;
    const V8 dy = ry + s * dy1 - t * ey;
    const V8 dz = rz + s * dz1 - t * ez;
    store8(gap + lane(i, 0), CELLSCHED_SQRT8(dx * dx + dy * dy + dz * dz) - load8(reach + lane(i, 0)));
  }
}

/// Contact between two arms with static poses: some link pair closer than the clearance plus
/// kContactTolerance (the threshold the moving case uses).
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

/// Link points P2…P5 of an arm from the sines and cosines of its paper angles θ (the function
/// kinematics' link_points computes, in the world frame); P0 and P1, which never move, are left
/// as they are in `out`.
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
  px[1] = c[0] * x3 - s[0] * arm.b, py[1] = s[0] * x3 + c[0] * arm.b, pz[1] = arm.c1 + arm.c2 * c[1];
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
  alignas(64) double th[8] = {};
  for (int j = 0; j < kJoints; ++j) th[j] = m.theta0[j] + u * m.dtheta[j];
  return load8(th);
}

/// Link points of the moving arms at time t. With both arms moving, their sixteen angles go
/// through one sin/cos evaluation so that the two polynomial chains overlap.
__attribute__((always_inline)) inline void motions_at(const ArmMotion& A, const ArmMotion& B,
                                                     double t, ArmPoints& pa,
                                                     ArmPoints& pb) noexcept {
  alignas(64) double s[16], c[16];
  if (A.moving && B.moving) {
    V8 sa, ca, sb, cb;
    fast_sincos2(angles_at(A, t), angles_at(B, t), sa, ca, sb, cb);
    store8(s, sa);
    store8(c, ca);
    store8(s + 8, sb);
    store8(c + 8, cb);
    place(*A.arm, s, c, pa);
    place(*B.arm, s + 8, c + 8, pb);
    return;
  }
  const ArmMotion& m = A.moving ? A : B;
  V8 sv, cv;
  fast_sincos(angles_at(m, t), sv, cv);
  store8(s, sv);
  store8(c, cv);
  place(*m.arm, s, c, A.moving ? pa : pb);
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

/// Is there contact between the two arms somewhere in [lo, hi]? (Broad then narrow phase.)
bool motions_in_contact(const ArmMotion& A, const ArmMotion& B, const double* reach, double lo,
                   double hi) {
  // Only the rows of a window's active lanes are ever read, and each sample writes those rows
  // before they are read, so neither array needs clearing.
  alignas(64) double gap[kLanes];
  alignas(64) double radius[kLanes];
  alignas(64) double inv_speed[kLanes];
  const double ha = max2(A.ref_time - lo, hi - A.ref_time);
  const double hb = max2(B.ref_time - lo, hi - B.ref_time);
  const double slack = kDistanceSlack + A.ref_error + B.ref_error;

  alignas(64) double vb_lanes[kRowWidth];
  for (int j = 0; j < kRowWidth; ++j) vb_lanes[j] = B.speed[j < kLinks ? j : 0];
  const V8 vb = load8(vb_lanes);
  CELLSCHED_STAT(pairs++);
  std::uint64_t active = kValidLanes;
  if (!(A.moving && B.moving)) {
    // One arm stands still, so the reference positions are those of a real instant: lane (i, j)
    // cannot touch in [lo, hi] when its gap there exceeds V_A,i·h_A + V_B,j·h_B. (With both arms
    // moving, the reference instants differ and such a test, grown by V·τ/2, hardly ever
    // dismisses a lane in cells where the robots share a workspace; the first sample does better.)
    link_gaps(A.ref, B.ref, reach, kAllRows, gap);
    active = 0;
    for (int i = 0; i < kLinks; ++i) {
      const V8 bound = load8(gap + lane(i, 0)) - slack - A.speed[i] * ha - vb * hb;
      active |= static_cast<std::uint64_t>(CELLSCHED_MASK8(bound < 0.0) & 0x1Fu) << (i * kRowWidth);
    }
  }
  if (!active) {
    CELLSCHED_STAT(broad_out++);
    return false;
  }
  for (int i = 0; i < kLinks; ++i) {
    const V8 v = A.speed[i] + vb;
    const V8i moving = v > 0.0;
    store8(inv_speed + lane(i, 0), moving ? 1.0 / (moving ? v : V8{} + 1.0) : V8{} + 1e300);
  }
  CELLSCHED_STAT(narrow++);

  // Narrow phase: conservative advancement around window midpoints, depth first. When only one
  // arm moves, the broad phase's gaps are those of a real instant (its reference time, which may
  // lie outside [lo, hi]) and serve as the first sample.
  Window stack[kMaxWindows];
  int top = 0;
  stack[top++] = {lo, hi, active};
  ArmPoints pa = A.ref, pb = B.ref;
  bool reuse_reference = A.moving != B.moving;
  while (top > 0) {
    const Window w = stack[--top];
    const std::uint32_t rows = active_rows(w.active);
    double t, sample_slack;
    if (reuse_reference) {
      reuse_reference = false;
      t = A.moving ? A.ref_time : B.ref_time;
      sample_slack = slack;
    } else {
      CELLSCHED_STAT(samples++);
      t = 0.5 * (w.a + w.b);
      sample_slack = kDistanceSlack;
      motions_at(A, B, t, pa, pb);
      link_gaps(pa, pb, reach, rows, gap);
    }
    const bool inside = t >= w.a && t <= w.b;
    // Per active row: certified radius of each lane, contact test, smallest radius.
    const V8i lane_bit = {1, 2, 4, 8, 16, 32, 64, 128};
    V8 r_lanes = V8{} + kInf;
    unsigned contact = 0;
    for (std::uint32_t rs = rows; rs; rs &= rs - 1) {
      const int i = std::countr_zero(rs);
      const unsigned on = (w.active >> (i * kRowWidth)) & 0xFFu;
      const V8 g = load8(gap + lane(i, 0));
      const V8 rad = (g - sample_slack) * load8(inv_speed + lane(i, 0));
      store8(radius + lane(i, 0), rad);
      contact |= on & CELLSCHED_MASK8(g < kContactTolerance);
      r_lanes = min8(r_lanes, (lane_bit & static_cast<long long>(on)) != 0 ? rad : V8{} + kInf);
    }
    if (contact && inside) {
      CELLSCHED_STAT(contact++);
      return true;
    }
    double r_min = r_lanes[0];
    for (int j = 1; j < kRowWidth; ++j) r_min = min2(r_min, r_lanes[j]);
    if (!inside && !(r_min > 0.0)) {  // a reference instant outside the window that certifies
      stack[top++] = w;                 // nothing: sample the window as usual
      continue;
    }
    const double left_end = min2(t - r_min, w.b), right_start = max2(t + r_min, w.a);
    if (left_end <= w.a && right_start >= w.b) continue;
    std::uint64_t left = 0, right = 0;
    for (std::uint32_t rs = rows; rs; rs &= rs - 1) {
      const int i = std::countr_zero(rs);
      const unsigned on = (w.active >> (i * kRowWidth)) & 0xFFu;
      const V8 rad = load8(radius + lane(i, 0));
      left |= static_cast<std::uint64_t>(on & CELLSCHED_MASK8(t - rad > w.a)) << (i * kRowWidth);
      right |= static_cast<std::uint64_t>(on & CELLSCHED_MASK8(t + rad < w.b)) << (i * kRowWidth);
    }
    if (top + 2 > kMaxWindows) return true;  // unreachable (see kMaxWindows); stay conservative
    if (right_start < w.b && right) stack[top++] = {right_start, w.b, right};
    if (left_end > w.a && left) stack[top++] = {w.a, left_end, left};
  }
  return false;
}

// NOLINTEND
