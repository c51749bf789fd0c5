// Setup of the fast collision check (MODEL.md §3), done once per Problem. Per robot: the paper
// angles θ and world link points P0…P5 of every valid node, and for every move (node pair) a bound
// V_l on the speed of any point of each link l plus the link points at the move's mid-time, in one
// 64-byte record. Per robot pair: the static contact table of every pair of nodes, and whether the
// arms' reach spheres are apart.
//
// Speed bounds (per move, per link): the velocity of a point P of the arm is Σ_j θ̇_j z_j × (P −
// o_j). In the frame turned by θ1, joint 1 moves P by θ̇1·(−y, x, 0) while joints 2 and 3 (parallel
// axes along y) move it within the x–z plane, so |v| ≤ sqrt((θ̇1·|x|)² + (θ̇1·|y| + |v23|)²) +
// |v456|, with |x| bounded over the move by the ranges of sin on the joint intervals and |v23| by
// |θ̇2|·c2 + |θ̇2 + θ̇3|·|P − elbow| (shoulder and elbow turning against each other partly cancel).
// A point of a segment moves no faster than the faster of its endpoints, so per link
// V_l = max(S_l, S_{l+1}) with S_k the bound of point P_k.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "collision_model.hpp"

namespace cellsched {

namespace collision_detail {

namespace {

constexpr double kPi = std::numbers::pi;
/// Relative inflation of the speed bounds against rounding.
constexpr double kSpeedInflation = 1.0 + 1e-9;
/// Angle intervals are widened by this much (radians) before their sin/cos ranges are taken.
constexpr double kAngleSlack = 1e-12;
/// Largest per-robot move table (bytes) that is precomputed; larger cells bound moves on the fly.
constexpr std::size_t kMaxMoveTableBytes = std::size_t{96} << 20;
/// Largest static contact table (node pairs) that is precomputed; larger ones test on the fly.
constexpr std::size_t kMaxStaticTableBytes = std::size_t{64} << 20;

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

void ArmModel::move_speeds(const double* ta, const double* tb, double tau,
                           double* v) const noexcept {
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
  // Distance of P4 from axis 2: |c2·e(θ2) + k·e(θ2 + θ3 + ψ3)| = sqrt(c2² + k² + 2·c2·k·cos(θ3 +
  // ψ3)).
  const double d24 =
      std::sqrt(std::max(0.0, c2 * c2 + k * k + 2 * c2 * k * (c2 * k >= 0 ? hi3c : lo3c)));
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
  compute_move_bound(arm, problem.cell().robots[robot].model, t.joints[a], t.joints[b], t.tau(a, b),
                     mb, err);
}

namespace {

/// The arm's OPW constants, base and tool (MODEL.md §1) in the form the kernels read them.
void set_geometry(ArmModel& arm, const Robot& robot) {
  const RobotModel& model = robot.model;
  const OpwParameters& p = model.opw;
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
  arm.yaw_base = std::abs(arm.base_r(2, 2) - 1.0) < kUpright &&
                 std::abs(arm.base_r(0, 2)) < kUpright && std::abs(arm.base_r(1, 2)) < kUpright &&
                 std::abs(arm.base_r(2, 0)) < kUpright && std::abs(arm.base_r(2, 1)) < kUpright;
  arm.base_yaw = arm.yaw_base ? std::atan2(arm.base_r(1, 0), arm.base_r(0, 0)) : 0.0;
  arm.sign = p.sign_corrections;
  arm.offset = p.offsets;
  arm.radius = model.link_radius;
}

/// Compact indices of the usable nodes (valid task nodes, home), their angles and static points.
void index_nodes(ArmModel& arm, const Robot& robot, const RobotTables& tab, int n_tasks) {
  arm.n_nodes = n_tasks * kConfigs + 1;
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
    const auto pts = link_points(robot.model, q);
    for (int i = 0; i < kLinkPoints; ++i) arm.points[c].set(i, arm.base_r * pts[i] + arm.base_t);
  }
}

/// The move record of every pair of task nodes, and the largest float error of their mid points.
void fill_move_table(ArmModel& arm, const RobotModel& model, const RobotTables& tab) {
  arm.moves.resize(static_cast<std::size_t>(arm.n_compact) * arm.n_compact);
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
}

/// Bound on the float rounding of on-the-fly mid points, from the size of the coordinates.
double on_the_fly_mid_error(const ArmModel& arm, const OpwParameters& p) {
  double extent = 0;
  for (const ArmPoints& ap : arm.points)
    for (int i = 0; i < kLinkPoints; ++i)
      extent = std::max({extent, std::abs(ap.x[i]), std::abs(ap.y[i]), std::abs(ap.z[i])});
  const double reach =
      std::abs(p.a1) + std::abs(p.b) + std::abs(p.c1) + std::abs(p.c2) + arm.k + arm.l5;
  return (extent + reach) * std::ldexp(1.0, -23);
}

/// Everything the check knows about robot r of the problem.
ArmModel make_arm(const Problem& problem, int r) {
  const Robot& robot = problem.cell().robots[r];
  const RobotTables& tab = problem.robot(r);
  ArmModel arm;
  set_geometry(arm, robot);
  index_nodes(arm, robot, tab, problem.n_tasks());
  const std::size_t n_moves = static_cast<std::size_t>(arm.n_compact) * arm.n_compact;
  if (n_moves * sizeof(MoveBound) <= kMaxMoveTableBytes) {
    fill_move_table(arm, robot.model, tab);
  } else {
    arm.mid_error = on_the_fly_mid_error(arm, robot.model.opw);
  }
  return arm;
}

/// Radius of the arm's reach sphere, centred on P1 and holding every link point of every pose.
double reach_sphere(const ArmModel& arm, Vec3& centre) {
  centre = arm.base_r * Vec3(0, 0, arm.c1) + arm.base_t;
  const double chain = std::hypot(arm.a1, arm.b) + std::abs(arm.c2) + arm.k + arm.l5;
  return std::max(std::abs(arm.c1), chain) +
         *std::max_element(arm.radius.begin(), arm.radius.end());
}

/// Marks the robot pairs whose reach spheres are apart (they can never touch).
void mark_apart(CollisionModel& m) {
  m.apart.assign(static_cast<std::size_t>(m.n_robots) * m.n_robots, 0);
  for (int a = 0; a < m.n_robots; ++a) {
    for (int b = a + 1; b < m.n_robots; ++b) {
      Vec3 ca, cb;
      const double ra = reach_sphere(m.arms[a], ca), rb = reach_sphere(m.arms[b], cb);
      m.apart[a * m.n_robots + b] = (ca - cb).norm() > ra + rb + m.clearance + kContactTolerance;
    }
  }
}

/// Radius sums plus clearance per lane, for every robot pair.
void fill_lane_reach(CollisionModel& m) {
  m.lane_reach.resize(static_cast<std::size_t>(m.n_robots) * m.n_robots);
  for (int a = 0; a < m.n_robots; ++a) {
    for (int b = a + 1; b < m.n_robots; ++b) {
      auto& reach = m.lane_reach[a * m.n_robots + b];
      for (int i = 0; i < kLinks; ++i)
        for (int j = 0; j < kRowWidth; ++j)
          reach[lane(i, j)] =
              m.arms[a].radius[i] + m.arms[b].radius[j < kLinks ? j : 0] + m.clearance;
    }
  }
}

/// Static contact of every pair of nodes, for every robot pair whose table is small enough.
void fill_static_contact(CollisionModel& m) {
  m.static_contact.resize(static_cast<std::size_t>(m.n_robots) * m.n_robots);
  for (int a = 0; a < m.n_robots; ++a) {
    for (int b = a + 1; b < m.n_robots; ++b) {
      const ArmModel& A = m.arms[a];
      const ArmModel& B = m.arms[b];
      const std::size_t cells = static_cast<std::size_t>(A.n_compact) * B.n_compact;
      if (cells > kMaxStaticTableBytes) continue;
      const double* reach = m.lane_reach[a * m.n_robots + b].data();
      auto& table = m.static_contact[a * m.n_robots + b];
      table.resize(cells);
      for (int ca = 0; ca < A.n_compact; ++ca)
        for (int cb = 0; cb < B.n_compact; ++cb)
          table[static_cast<std::size_t>(ca) * B.n_compact + cb] =
              m.kernels->static_pair_contact(A.points[ca], B.points[cb], reach);
    }
  }
}

}  // namespace

}  // namespace collision_detail

CollisionChecker::CollisionChecker(const Problem& problem)
    : CollisionChecker(problem, best_simd_level()) {}

CollisionChecker::CollisionChecker(const Problem& problem, SimdLevel level)
    : problem_(problem), model_(std::make_unique<CollisionModel>()), level_(level) {
  using namespace collision_detail;
  if (static_cast<int>(level) > static_cast<int>(best_simd_level()))
    throw std::invalid_argument(
        "CollisionChecker: this CPU does not support the requested SIMD level");
  CollisionModel& m = *model_;
  m.n_robots = problem.n_robots();
  m.clearance = problem.cell().collision.clearance;
  m.kernels = &kernels(level);
  for (int r = 0; r < m.n_robots; ++r) m.arms.push_back(make_arm(problem, r));
  mark_apart(m);
  fill_lane_reach(m);
  fill_static_contact(m);
}

CollisionChecker::~CollisionChecker() = default;

}  // namespace cellsched
