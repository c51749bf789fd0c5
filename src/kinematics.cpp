#include "cellsched/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace cellsched {

namespace {

constexpr double kPi = std::numbers::pi;
/// Slack allowed on joint limits for values that land on a limit up to rounding.
constexpr double kLimitSlack = 1e-9;
/// Relative slack on the reach tests (arccos arguments, r² − b²): a pose that is reachable but
/// lands a few ulps outside by rounding (arm fully stretched, wrist centre at exactly |b| from the
/// base axis) is solved as the boundary case; the pose error this admits is ~1e-13 m.
constexpr double kReachSlack = 1e-12;
/// |sin θ5| below which the wrist is singular and θ4 = 0 (MODEL.md §1): atan2 would see only noise.
constexpr double kWristSingularSin = 1e-10;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::array<double, kJoints> deg(std::array<double, kJoints> v) {
  for (double& x : v) x *= kDegToRad;
  return v;
}

RobotModel make_model(std::string name, OpwParameters opw, std::array<double, kJoints> lo_deg,
                      std::array<double, kJoints> hi_deg, std::array<double, kJoints> speed_deg,
                      bool puma_labels) {
  RobotModel m;
  m.name = std::move(name);
  opw.offsets = deg(opw.offsets);
  m.opw = opw;
  m.joint_min = deg(lo_deg);
  m.joint_max = deg(hi_deg);
  m.joint_speed = deg(speed_deg);
  m.tool = default_tool();
  m.has_puma_labels = puma_labels;
  return m;
}

/// acos that yields NaN clearly outside [−1, 1] (a pose out of reach); arguments within
/// kReachSlack of ±1 are rounding on a reachable boundary pose and are clamped.
double acos_or_nan(double x) noexcept {
  if (!(std::abs(x) <= 1.0 + kReachSlack)) return kNaN;
  return std::acos(std::clamp(x, -1.0, 1.0));
}

/// Rotation of the wrist-centre frame (links 1–3) for θ1 and θ2 + θ3.
Mat3 r_0c(double theta1, double theta23) noexcept {
  const double s1 = std::sin(theta1), c1 = std::cos(theta1);
  const double s23 = std::sin(theta23), c23 = std::cos(theta23);
  Mat3 r;
  r << c1 * c23, -s1, c1 * s23, s1 * c23, c1, s1 * s23, -s23, 0.0, c23;
  return r;
}

/// Rotation of the spherical wrist, Rz(θ4)·Ry(θ5)·Rz(θ6).
Mat3 r_ce(double t4, double t5, double t6) noexcept {
  const double s4 = std::sin(t4), c4 = std::cos(t4);
  const double s5 = std::sin(t5), c5 = std::cos(t5);
  const double s6 = std::sin(t6), c6 = std::cos(t6);
  Mat3 r;
  r << c4 * c5 * c6 - s4 * s6, -c4 * c5 * s6 - s4 * c6, c4 * s5, s4 * c5 * c6 + c4 * s6,
      -s4 * c5 * s6 + c4 * c6, s4 * s5, -s5 * c6, s5 * s6, c5;
  return r;
}

/// Wrist centre in the base frame from the paper angles θ1…θ3.
Vec3 wrist_centre(const OpwParameters& p, double t1, double t2, double t3) noexcept {
  const double psi3 = std::atan2(p.a2, p.c3);
  const double k = std::hypot(p.a2, p.c3);
  const double cx1 = p.c2 * std::sin(t2) + k * std::sin(t2 + t3 + psi3) + p.a1;
  const double cy1 = p.b;
  const double cz1 = p.c2 * std::cos(t2) + k * std::cos(t2 + t3 + psi3);
  return {cx1 * std::cos(t1) - cy1 * std::sin(t1), cx1 * std::sin(t1) + cy1 * std::cos(t1),
          cz1 + p.c1};
}

/// Spherical-wrist angles of one arm solution, θ5 ∈ [0, π].
struct Wrist {
  double t4, t5, t6;
};

/// Wrist angles from R_ce = R_0c(θ1, θ2+θ3)ᵀ·R = Rz(θ4)·Ry(θ5)·Rz(θ6). θ4 + θ6 (or θ6 − θ4 when
/// θ5 is near π) is taken from the well-conditioned 2×2 block, so the pose is reproduced to
/// rounding even close to the singularity; at it (|sin θ5| < kWristSingularSin) θ4 = 0 and θ6
/// takes the whole sum (difference), as in opw_kinematics.
Wrist wrist_angles(const Mat3& w) noexcept {
  const double s5 = std::hypot(w(0, 2), w(1, 2));
  const double t5 = std::atan2(s5, w(2, 2));
  const double t4 = s5 < kWristSingularSin ? 0.0 : std::atan2(w(1, 2), w(0, 2));
  if (w(2, 2) >= 0.0) return {t4, t5, std::atan2(w(1, 0) - w(0, 1), w(0, 0) + w(1, 1)) - t4};
  return {t4, t5, std::atan2(w(1, 0) + w(0, 1), w(1, 1) - w(0, 0)) + t4};
}

}  // namespace

Pose default_tool() noexcept {
  Pose t = Pose::Identity();
  t.translation() = Vec3(0, 0, 0.10);
  return t;
}

std::optional<RobotModel> builtin_model(std::string_view name) {
  if (name == "puma560") {
    return make_model("puma560",
                      {0.0,
                       0.0203,
                       -0.15005,
                       0.67183,
                       0.4318,
                       0.4318,
                       0.0,
                       {0, -90, 90, 0, 0, 0},
                       {1, -1, -1, 1, -1, 1}},
                      {-160, -45, -225, -110, -100, -266}, {160, 225, 45, 170, 100, 266},
                      {110, 87, 138, 306, 292, 329}, true);
  }
  if (name == "abb_irb2400") {
    return make_model(
        "abb_irb2400",
        {0.100, -0.135, 0.0, 0.615, 0.705, 0.755, 0.085, {0, 0, -90, 0, 0, 0}, {1, 1, 1, 1, 1, 1}},
        {-180, -100, -60, -200, -120, -400}, {180, 110, 65, 200, 120, 400},
        {150, 150, 150, 360, 360, 450}, false);
  }
  if (name == "kuka_kr6_r700") {
    return make_model("kuka_kr6_r700",
                      {0.025,
                       -0.035,
                       0.0,
                       0.400,
                       0.315,
                       0.365,
                       0.080,
                       {0, -90, 0, 0, 0, 0},
                       {-1, 1, 1, -1, 1, -1}},
                      {-170, -190, -120, -185, -120, -350}, {170, 45, 156, 185, 120, 350},
                      {360, 300, 360, 381, 388, 615}, false);
  }
  return std::nullopt;
}

std::vector<std::string> builtin_model_names() {
  return {"puma560", "abb_irb2400", "kuka_kr6_r700"};
}

std::string_view puma_label(int k) noexcept {
  static constexpr std::string_view labels[kConfigs] = {"run", "rdn", "ldn", "lun",
                                                        "ruf", "rdf", "ldf", "luf"};
  return (k >= 0 && k < kConfigs) ? labels[k] : std::string_view{};
}

Joints paper_angles(const OpwParameters& p, const Joints& q) noexcept {
  Joints t;
  for (int j = 0; j < kJoints; ++j) t[j] = q[j] * p.sign_corrections[j] - p.offsets[j];
  return t;
}

Pose fk_flange(const RobotModel& m, const Joints& q) noexcept {
  const OpwParameters& p = m.opw;
  const Joints t = paper_angles(p, q);
  const Mat3 r = r_0c(t[0], t[1] + t[2]) * r_ce(t[3], t[4], t[5]);
  Pose pose = Pose::Identity();
  pose.linear() = r;
  pose.translation() = wrist_centre(p, t[0], t[1], t[2]) + p.c4 * r.col(2);
  return pose;
}

Pose fk_tcp(const RobotModel& m, const Joints& q) noexcept { return fk_flange(m, q) * m.tool; }

std::array<Vec3, kLinkPoints> link_points(const RobotModel& m, const Joints& q) noexcept {
  const OpwParameters& p = m.opw;
  const Joints t = paper_angles(p, q);
  const double s1 = std::sin(t[0]), c1 = std::cos(t[0]);
  auto rz = [&](double x, double y) { return Vec3(c1 * x - s1 * y, s1 * x + c1 * y, 0.0); };
  std::array<Vec3, kLinkPoints> pts;
  pts[0] = Vec3::Zero();
  pts[1] = Vec3(0, 0, p.c1);
  pts[2] = rz(p.a1, p.b) + pts[1];
  pts[3] = rz(p.a1 + p.c2 * std::sin(t[1]), p.b) + Vec3(0, 0, p.c1 + p.c2 * std::cos(t[1]));
  const Mat3 r = r_0c(t[0], t[1] + t[2]) * r_ce(t[3], t[4], t[5]);
  pts[4] = wrist_centre(p, t[0], t[1], t[2]);
  const Pose tcp = [&] {
    Pose f = Pose::Identity();
    f.linear() = r;
    f.translation() = pts[4] + p.c4 * r.col(2);
    return f * m.tool;
  }();
  pts[5] = tcp.translation();
  return pts;
}

std::array<Joints, kConfigs> ik_flange_raw(const OpwParameters& p, const Pose& flange) noexcept {
  std::array<Joints, kConfigs> out;
  const Mat3 r = flange.linear();
  const Vec3 c = flange.translation() - p.c4 * r.col(2);  // wrist centre

  // Distance of the wrist centre from the base axis, less the shoulder offset b; a value a few
  // ulps below zero is a reachable pose with the two shoulder solutions coinciding.
  const double b2 = p.b * p.b;
  double r2_b2 = c.x() * c.x() + c.y() * c.y() - b2;
  if (r2_b2 < 0.0 && r2_b2 >= -kReachSlack * b2) r2_b2 = 0.0;
  const double nx1 = std::sqrt(r2_b2) - p.a1;
  const double tmp1 = std::atan2(c.y(), c.x());
  const double tmp2 = std::atan2(p.b, nx1 + p.a1);
  const double theta1_i = tmp1 - tmp2;
  const double theta1_ii = tmp1 + tmp2 - kPi;

  const double dz = c.z() - p.c1;
  const double s1_2 = nx1 * nx1 + dz * dz;
  const double tmp4 = nx1 + 2.0 * p.a1;
  const double s2_2 = tmp4 * tmp4 + dz * dz;
  const double kappa_2 = p.a2 * p.a2 + p.c3 * p.c3;
  const double c2_2 = p.c2 * p.c2;

  const double tmp9 = 2.0 * p.c2 * std::sqrt(kappa_2);
  const double tmp10 = std::atan2(p.a2, p.c3);  // ψ3
  const double tmp11 = acos_or_nan((s1_2 - c2_2 - kappa_2) / tmp9);
  const double tmp12 = acos_or_nan((s2_2 - c2_2 - kappa_2) / tmp9);
  const double theta3[4] = {tmp11 - tmp10, -tmp11 - tmp10, tmp12 - tmp10, -tmp12 - tmp10};
  const double theta1[4] = {theta1_i, theta1_i, theta1_ii, theta1_ii};

  // θ2 from θ3 rather than from a second arccos (Brandstötter et al.'s tmp13/tmp15): in the arm
  // plane the wrist centre is the vector v(θ3) = (k·sin(θ3 + ψ3), c2 + k·cos(θ3 + ψ3)) (x, z)
  // rotated by θ2, so θ2 = ∠(target) − ∠v with ∠(x, z) = atan2(x, z). This pairs each θ3 with the
  // same θ2 as the paper (mod 2π), and near the stretched-arm singularity, where arccos loses half
  // the digits, the error left in θ3 only changes |v| to second order, so the pose stays exact.
  // The target is (nx1, dz) for θ1_i and (−(nx1 + 2·a1), dz) for θ1_ii.
  const double k_len = std::sqrt(kappa_2);
  const double target_i = std::atan2(nx1, dz);
  const double target_ii = std::atan2(-tmp4, dz);
  double theta2[4];
  for (int i = 0; i < 4; ++i) {
    const double a = theta3[i] + tmp10;
    const double v_angle = std::atan2(k_len * std::sin(a), p.c2 + k_len * std::cos(a));
    theta2[i] = (i < 2 ? target_i : target_ii) - v_angle;
  }

  for (int i = 0; i < 4; ++i) {
    const Wrist w = wrist_angles(r_0c(theta1[i], theta2[i] + theta3[i]).transpose() * r);
    out[i] = {theta1[i], theta2[i], theta3[i], w.t4, w.t5, w.t6};
    // k + 4: the same arm with the wrist flipped, as in opw_kinematics.
    out[i + 4] = {theta1[i], theta2[i], theta3[i], w.t4 + kPi, -w.t5, w.t6 - kPi};
  }
  for (Joints& q : out) {
    for (int j = 0; j < kJoints; ++j) q[j] = (q[j] + p.offsets[j]) * p.sign_corrections[j];
  }
  return out;
}

bool normalise_joints(const RobotModel& m, Joints& q) noexcept {
  for (int j = 0; j < kJoints; ++j) {
    if (!std::isfinite(q[j])) return false;
    const double lo = m.joint_min[j] - kLimitSlack, hi = m.joint_max[j] + kLimitSlack;
    double v = q[j] - 2.0 * kPi * std::floor((q[j] + kPi) / (2.0 * kPi));  // [−π, π)
    if (v >= kPi) v -= 2.0 * kPi;
    double best = kNaN;
    for (int turns : {0, 1, -1, 2, -2, 3, -3}) {
      const double cand = v + turns * 2.0 * kPi;
      if (cand >= lo && cand <= hi && !(std::abs(cand) >= std::abs(best))) best = cand;
    }
    if (std::isnan(best)) return false;
    q[j] = best;
  }
  return true;
}

IkSolutions ik(const RobotModel& m, const Pose& tcp) noexcept {
  IkSolutions s;
  const auto raw = ik_flange_raw(m.opw, tcp * m.tool.inverse());
  for (int k = 0; k < kConfigs; ++k) {
    Joints q = raw[k];
    bool real = true;
    for (double x : q) real = real && std::isfinite(x);
    s.reachable[k] = real;
    s.valid[k] = real && normalise_joints(m, q);
    s.joints[k] = s.valid[k] ? q : raw[k];
  }
  return s;
}

double move_time(const RobotModel& m, const Joints& a, const Joints& b) noexcept {
  double t = 0.0;
  for (int j = 0; j < kJoints; ++j) t = std::max(t, std::abs(b[j] - a[j]) / m.joint_speed[j]);
  return t;
}

}  // namespace cellsched
