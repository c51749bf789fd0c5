// Fast continuous collision check (MODEL.md §3): the sweep over two timelines and the checker's
// queries; the model is built in collision_setup.cpp, the kernels are in collision_kernel.inc.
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
#include "cellsched/collision.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "collision_model.hpp"

namespace cellsched {

using namespace collision_detail;

namespace {

/// The motion of `arm` (robot `robot`) during interval `iv`, as the kernels read it.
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

/// Fetches the records of a timeline's moves, scattered over a large table, before the sweep.
__attribute__((always_inline)) inline void prefetch_moves(
    const ArmModel& arm, std::span<const TimelineInterval> tl) noexcept {
  if (arm.moves.empty()) return;
  for (const TimelineInterval& iv : tl)
    if (!iv.is_static())
      __builtin_prefetch(&arm.moves[static_cast<std::size_t>(arm.compact[iv.from]) * arm.n_compact +
                                    arm.compact[iv.to]]);
}

/// Contact of arms A and B standing still at nodes `from_a` and `from_b` (table, or kernel).
__attribute__((always_inline)) inline bool static_contact(const ArmModel& A, const ArmModel& B,
                                                          int from_a, int from_b,
                                                          const std::vector<std::uint8_t>& table,
                                                          const Kernels& kern,
                                                          const double* reach) {
  const int ca = A.compact[from_a], cb = B.compact[from_b];
  return table.empty() ? kern.static_pair_contact(A.points[ca], B.points[cb], reach)
                       : table[static_cast<std::size_t>(ca) * B.n_compact + cb] != 0;
}

/// Appends colliding pair (i, j) of the sorted robots in the caller's robot order.
inline void record_pair(std::vector<IntervalPair>& pairs, std::size_t i, std::size_t j,
                        bool swapped) {
  pairs.push_back(swapped ? IntervalPair{static_cast<int>(j), static_cast<int>(i)}
                          : IntervalPair{static_cast<int>(i), static_cast<int>(j)});
}

}  // namespace

int CollisionChecker::count(int a, std::span<const TimelineInterval> ta, int b,
                            std::span<const TimelineInterval> tb,
                            std::vector<IntervalPair>* pairs) const {
  return sweep(a, ta, b, tb, pairs, std::numeric_limits<int>::max());
}

int CollisionChecker::count_up_to(int a, std::span<const TimelineInterval> ta, int b,
                                  std::span<const TimelineInterval> tb, int limit) const {
  return std::min(sweep(a, ta, b, tb, nullptr, limit), limit);
}

int CollisionChecker::count_up_to(const Schedule& s, int limit) const {
  const std::vector<Timeline> timelines = build_timelines(problem_, s);
  int total = 0;
  for (int a = 0; a < static_cast<int>(timelines.size()) && total < limit; ++a)
    for (int b = a + 1; b < static_cast<int>(timelines.size()) && total < limit; ++b)
      total += count_up_to(a, timelines[a], b, timelines[b], limit - total);
  return total;
}

bool CollisionChecker::touches(int a, std::span<const TimelineInterval> ta, int b,
                               std::span<const TimelineInterval> tb) const {
  return sweep(a, ta, b, tb, nullptr, 1) > 0;
}

int CollisionChecker::sweep(int a, std::span<const TimelineInterval> ta, int b,
                            std::span<const TimelineInterval> tb, std::vector<IntervalPair>* pairs,
                            int stop_at) const {
  const CollisionModel& m = *model_;
  const bool swapped = a > b;
  if (swapped) {
    std::swap(a, b);
    std::swap(ta, tb);
  }
  if (m.apart[a * m.n_robots + b]) return 0;
  const ArmModel& A = m.arms[a];
  const ArmModel& B = m.arms[b];
  const double* reach = m.lane_reach[a * m.n_robots + b].data();
  const std::vector<std::uint8_t>& table = m.static_contact[a * m.n_robots + b];
  const Kernels& kern = *m.kernels;
  prefetch_moves(A, ta);
  prefetch_moves(B, tb);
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
        contact = static_contact(A, B, ia.from, ib.from, table, kern, reach);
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
        if (pairs) record_pair(*pairs, i, j, swapped);
        if (count >= stop_at) return count;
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
  model_->kernels->points_at(m, t, p);
  std::array<Vec3, kLinkPoints> out;
  for (int i = 0; i < kLinkPoints; ++i) out[i] = Vec3(p.x[i], p.y[i], p.z[i]);
  return out;
}

std::array<double, std::size_t{kLinks} * kLinks> link_pair_distances(
    const std::array<Vec3, kLinkPoints>& a, const std::array<Vec3, kLinkPoints>& b) {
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

}  // namespace cellsched
