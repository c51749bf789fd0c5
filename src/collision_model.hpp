// Internal to the collision check (src/collision*.cpp): the model it builds once per Problem, the
// per-interval arm motion its kernels read, and the kernels' entry points per instruction-set
// level.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "cellsched/collision.hpp"

namespace cellsched {

namespace collision_detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
/// Bound on the rounding error of a computed link-pair gap in double precision (metres).
inline constexpr double kDistanceSlack = 1e-8;
/// Lanes per row of the link-pair kernels: row i holds link i of arm A against B's links j < 5.
inline constexpr int kRowWidth = 8;
inline constexpr int kLanes = kLinks * kRowWidth;
/// Lane of link i of the first arm against link j of the second (lanes j ≥ 5 pad, never active).
constexpr int lane(int i, int j) { return i * kRowWidth + j; }
constexpr std::uint64_t make_valid_lanes() {
  std::uint64_t m = 0;
  for (int i = 0; i < kLinks; ++i)
    for (int j = 0; j < kLinks; ++j) m |= std::uint64_t{1} << lane(i, j);
  return m;
}
inline constexpr std::uint64_t kValidLanes = make_valid_lanes();
/// Rows (links of the first arm) with some lane set in `lanes`.
constexpr std::uint32_t active_rows(std::uint64_t lanes) {
  std::uint32_t rows = 0;
  for (int i = 0; i < kLinks; ++i)
    rows |= static_cast<std::uint32_t>(((lanes >> (i * kRowWidth)) & 0xFF) != 0) << i;
  return rows;
}

/// The six link points of one arm at one instant, world frame, structure of arrays.
struct ArmPoints {
  static constexpr int kStored = kLinkPoints + 3;  // 6…8 repeat P5: P0…P7 and P1…P8 load as vectors
  double x[kStored];
  double y[kStored];
  double z[kStored];

  void set(int i, const Vec3& p) noexcept {
    x[i] = p.x(), y[i] = p.y(), z[i] = p.z();
    if (i == kLinkPoints - 1)
      for (int k = kLinkPoints; k < kStored; ++k) x[k] = p.x(), y[k] = p.y(), z[k] = p.z();
  }
};

/// Bounds of one move: link points P2…P5 at its mid-time (P0, P1 never move), speeds of links 1…4.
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
  double base[12] = {};             ///< base_r row-major, then base_t (for the hot path)
  bool yaw_base = false;            ///< base_r is a turn about z by base_yaw
  double base_yaw = 0;              ///< folded into θ1 when yaw_base
  double wrist_w[3] = {};           ///< wrist_to_tcp (for the hot path)
  bool tcp_on_flange_axis = false;  ///< wrist_w has no x or y part
  std::array<double, kJoints> sign{}, offset{};
  std::array<double, kLinks> radius{};

  int n_nodes = 0;           ///< 8N + 1 (home last)
  std::vector<int> compact;  ///< [node]: compact index of a usable node, or −1
  std::vector<int> node_of;  ///< [compact index]: node
  int n_compact = 0;
  std::vector<double> theta;      ///< [c·6 + j]: paper angles
  std::vector<ArmPoints> points;  ///< [c]: link points of the static arm
  std::vector<MoveBound> moves;   ///< [ca·n_compact + cb], empty when computed on the fly
  double mid_error = 0;           ///< largest rounding error of the float mid points (m)

  /// Paper angles from joint values.
  void angles(const Joints& q, double* t) const noexcept {
    for (int j = 0; j < kJoints; ++j) t[j] = q[j] * sign[j] - offset[j];
  }

  /// Per-link speed bounds (link 0 first) of a move from angles ta to tb taking τ seconds.
  void move_speeds(const double* ta, const double* tb, double tau, double* v) const noexcept;
};

/// One arm during one interval, as the narrow phase sees it.
struct ArmMotion {
  const ArmModel* arm = nullptr;
  bool moving = false;
  double start = 0, inv_tau = 0;    ///< move start time and 1/τ
  double theta0[8]{}, dtheta[8]{};  ///< angles and their change (lanes 6, 7: zero)
  double speed[kLinks]{};           ///< per-link speed bound (0 when static)
  double ref_time = 0;              ///< instant of `ref`
  ArmPoints ref{};                  ///< link points at ref_time (exact when static)
  double ref_error = 0;             ///< position error of `ref` (float storage)
};

/// The kernel entry points of one instruction-set level.
struct Kernels {
  bool (*motions_in_contact)(const ArmMotion&, const ArmMotion&, const double*, double, double);
  bool (*static_pair_contact)(const ArmPoints&, const ArmPoints&, const double*);
  void (*pair_distances)(const ArmPoints&, const ArmPoints&, double*);
  void (*points_at)(const ArmMotion&, double, ArmPoints&);
};

/// The kernels of `level` (collision_kernels.cpp).
const Kernels& kernels(SimdLevel level);

/// Speed bounds and mid points of the move qa → qb taking τ; `err`: the mid points' float error.
void compute_move_bound(const ArmModel& arm, const RobotModel& model, const Joints& qa,
                        const Joints& qb, double tau, MoveBound& mb, double& err);
/// compute_move_bound for the move between compact nodes ca and cb of `robot` (no move table).
void load_move_bound(const ArmModel& arm, const Problem& problem, int robot, int ca, int cb,
                     MoveBound& mb);

}  // namespace collision_detail

/// The check's model of a cell, built once by the CollisionChecker constructor.
struct CollisionModel {
  std::vector<collision_detail::ArmModel> arms;
  double clearance = 0;
  /// [a·R + b] for a < b: radius sums plus clearance per lane.
  std::vector<std::array<double, collision_detail::kLanes>> lane_reach;
  /// [a·R + b] for a < b: static contact of node pairs [ca·n_compact(b) + cb]; empty = on the fly.
  std::vector<std::vector<std::uint8_t>> static_contact;
  /// [a·R + b] for a < b: the robots' reach spheres are apart, so they can never touch.
  std::vector<std::uint8_t> apart;
  int n_robots = 0;
  const collision_detail::Kernels* kernels = nullptr;  ///< of the checker's SIMD level
};

}  // namespace cellsched
