// Tests of the OPW kinematics (MODEL.md §1; the known answers from outside sources are in
// test_kinematics_reference.cpp): independent FK oracles (Corke's standard-DH PUMA 560 chain, the
// ROS-Industrial URDF joint chains), FK→IK→FK round trips over seeded random joints,
// configuration-index stability, Corke's PUMA labels, normalisation, singular and unreachable
// poses, and the link points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "cellsched/kinematics.hpp"

using namespace cellsched;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
/// Pose agreement demanded of every IK solution (metres, and rotation-matrix entries).
constexpr double kPoseTol = 1e-9;
/// Agreement between our FK and an independent FK oracle that uses the same exact numbers.
constexpr double kOracleTol = 1e-12;
/// Joint-space agreement between the sampled q and its recovered IK solution (radians).
constexpr double kJointTol = 1e-7;
/// Slack on joint limits that normalise_joints may use for values landing on a limit.
constexpr double kLimitSlack = 1e-9;
/// Height of Corke's PUMA 560 pedestal, 26.45 in (MODEL.md: our base frame is on the floor).
constexpr double kPumaPedestal = 26.45 * 0.0254;

const char* const kModels[] = {"puma560", "abb_irb2400", "kuka_kr6_r700"};

RobotModel model(std::string_view name) {
  auto m = builtin_model(name);
  if (!m) ADD_FAILURE() << "no built-in model " << name;
  return m.value_or(RobotModel{});
}

Joints deg(double a, double b, double c, double d, double e, double f) {
  return {a * kDeg, b * kDeg, c * kDeg, d * kDeg, e * kDeg, f * kDeg};
}

/// Angle difference wrapped into [−π, π].
double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

/// Largest joint difference modulo 2π.
double joint_distance(const Joints& a, const Joints& b) {
  double d = 0.0;
  for (int j = 0; j < kJoints; ++j) d = std::max(d, std::abs(wrap(a[j] - b[j])));
  return d;
}

/// Largest difference of translation components and rotation-matrix entries.
double pose_error(const Pose& a, const Pose& b) {
  const double dt = (a.translation() - b.translation()).cwiseAbs().maxCoeff();
  const double dr = (a.linear() - b.linear()).cwiseAbs().maxCoeff();
  return std::max(dt, dr);
}

bool all_finite(const Joints& q) {
  return std::all_of(q.begin(), q.end(), [](double x) { return std::isfinite(x); });
}

Pose pose_from(const Mat3& r, const Vec3& t) {
  Pose p = Pose::Identity();
  p.linear() = r;
  p.translation() = t;
  return p;
}

Mat3 rot_y(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }

Joints uniform_in_limits(const RobotModel& m, std::mt19937_64& rng) {
  Joints q;
  for (int j = 0; j < kJoints; ++j) {
    q[j] = std::uniform_real_distribution<double>(m.joint_min[j], m.joint_max[j])(rng);
  }
  return q;
}

Joints uniform_any(std::mt19937_64& rng) {
  Joints q;
  for (double& x : q) x = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
  return q;
}

/// Joint values q for given paper angles θ (inverse of paper_angles).
Joints joints_from_paper(const OpwParameters& p, const Joints& t) {
  Joints q;
  for (int j = 0; j < kJoints; ++j) q[j] = (t[j] + p.offsets[j]) * p.sign_corrections[j];
  return q;
}

/// Number of round-trip samples per model: CELLSCHED_RT_SAMPLES, default 100 000.
long round_trip_samples() {
  if (const char* s = std::getenv("CELLSCHED_RT_SAMPLES")) {
    char* end = nullptr;
    const long n = std::strtol(s, &end, 10);
    if (end != s && n > 0) return n;
  }
  return 100000;
}

// ---------------------------------------------------------------------------------------------
// Independent FK oracles.

/// Standard Denavit–Hartenberg link transform Rz(θ)·Tz(d)·Tx(a)·Rx(α).
Pose dh_link(double theta, double d, double a, double alpha) {
  Pose t = Pose::Identity();
  t.rotate(Eigen::AngleAxisd(theta, Vec3::UnitZ()));
  t.translate(Vec3(0, 0, d));
  t.translate(Vec3(a, 0, 0));
  t.rotate(Eigen::AngleAxisd(alpha, Vec3::UnitX()));
  return t;
}

/// Corke's standard-DH PUMA 560 (Robotics Toolbox `mdl_puma560` / `models.DH.Puma560`, table
/// printed in github.com/petercorke/robotics-toolbox-matlab/wiki/Arm-robot-examples), with the
/// base raised by the 26.45 in pedestal as MODEL.md specifies. Returns the flange (= wrist centre,
/// d6 = 0).
Pose puma_dh_fk(const Joints& q) {
  struct Row {
    double d, a, alpha;
  };
  static constexpr Row rows[kJoints] = {
      {0, 0, kPi / 2},      {0, 0.4318, 0},   {0.15005, 0.0203, -kPi / 2},
      {0.4318, 0, kPi / 2}, {0, 0, -kPi / 2}, {0, 0, 0}};
  Pose t = Pose::Identity();
  t.translate(Vec3(0, 0, kPumaPedestal));
  for (int j = 0; j < kJoints; ++j) t = t * dh_link(q[j], rows[j].d, rows[j].a, rows[j].alpha);
  return t;
}

/// One URDF revolute joint: fixed origin (no rotation in these files) then rotation about axis.
struct UrdfJoint {
  Vec3 origin;
  Vec3 axis;
};

Pose urdf_chain(const UrdfJoint (&chain)[kJoints], const Joints& q) {
  Pose t = Pose::Identity();
  for (int j = 0; j < kJoints; ++j) {
    t.translate(chain[j].origin);
    t.rotate(Eigen::AngleAxisd(q[j], chain[j].axis));
  }
  return t;
}

/// ABB IRB 2400 joint chain of ROS-Industrial abb_irb2400_support/urdf/irb2400_macro.xacro
/// (github.com/ros-industrial/abb). Its tool0 has x along the tool axis; the OPW flange has z
/// along it, so flange = tool0 · Ry(90°).
Pose abb2400_urdf_fk(const Joints& q) {
  static const UrdfJoint chain[kJoints] = {
      {{0, 0, 0}, Vec3::UnitZ()},     {{0.1, 0, 0.615}, Vec3::UnitY()},
      {{0, 0, 0.705}, Vec3::UnitY()}, {{0.258, 0, 0.135}, Vec3::UnitX()},
      {{0.497, 0, 0}, Vec3::UnitY()}, {{0.085, 0, 0}, Vec3::UnitX()}};
  Pose t = urdf_chain(chain, q);
  t.rotate(rot_y(kPi / 2));
  return t;
}

/// KUKA KR 6 R700 sixx joint chain of ROS-Industrial kuka_kr6_support/urdf/kr6r700sixx_macro.xacro
/// (github.com/ros-industrial/kuka_experimental); its tool0 = flange · Ry(90°) is the OPW flange.
Pose kr6_urdf_fk(const Joints& q) {
  static const UrdfJoint chain[kJoints] = {
      {{0, 0, 0.4}, -Vec3::UnitZ()},  {{0.025, 0, 0}, Vec3::UnitY()},
      {{0.315, 0, 0}, Vec3::UnitY()}, {{0, 0, 0.035}, -Vec3::UnitX()},
      {{0.365, 0, 0}, Vec3::UnitY()}, {{0.080, 0, 0}, -Vec3::UnitX()}};
  Pose t = urdf_chain(chain, q);
  t.rotate(rot_y(kPi / 2));
  return t;
}

Pose oracle_fk(std::string_view name, const Joints& q) {
  if (name == "puma560") return puma_dh_fk(q);
  if (name == "abb_irb2400") return abb2400_urdf_fk(q);
  return kr6_urdf_fk(q);
}

// ---------------------------------------------------------------------------------------------
// Independent PUMA 560 IK oracle: Paul & Zhang (IJRR 5(2), 1986) as used by Corke's
// Puma560.ikine_a, re-derived here for the DH chain above. config is Corke's 3-letter label.

std::optional<Joints> puma_paul_zhang(const Pose& flange, std::string_view config) {
  constexpr double a2 = 0.4318, a3 = 0.0203, d3 = 0.15005, d4 = 0.4318;
  const bool left = config[0] == 'l', up = config[1] == 'u', flip = config[2] == 'f';
  const double px = flange.translation().x(), py = flange.translation().y();
  const double pz = flange.translation().z() - kPumaPedestal;
  Joints q{};
  const double r = std::hypot(px, py);
  if (r < std::abs(d3)) return std::nullopt;
  q[0] =
      left ? std::atan2(py, px) + kPi - std::asin(d3 / r) : std::atan2(py, px) + std::asin(d3 / r);
  double n2 = up ? 1.0 : -1.0;
  if (left) n2 = -n2;
  const double v114 = px * std::cos(q[0]) + py * std::sin(q[0]);
  const double rr = std::hypot(v114, pz);
  const double cpsi = (a2 * a2 - d4 * d4 - a3 * a3 + v114 * v114 + pz * pz) / (2.0 * a2 * rr);
  if (std::abs(cpsi) > 1.0) return std::nullopt;
  q[1] = std::atan2(pz, v114) + n2 * std::acos(cpsi);
  const double num = std::cos(q[1]) * v114 + std::sin(q[1]) * pz - a2;
  const double den = std::cos(q[1]) * pz - std::sin(q[1]) * v114;
  q[2] = std::atan2(a3, d4) - std::atan2(num, den);
  // Wrist: R36 = (A1·A2·A3)ᵀ·R = Rz(q4)·Ry(−q5)·Rz(q6); ZYZ Euler angles (φ, ϑ, ψ), ϑ ≥ 0 unless
  // flipped, and q5 = −ϑ because the PUMA's α4 is +90°.
  const Pose t13 =
      dh_link(q[0], 0, 0, kPi / 2) * dh_link(q[1], 0, a2, 0) * dh_link(q[2], d3, a3, -kPi / 2);
  const Mat3 w = t13.linear().transpose() * flange.linear();
  const double phi = flip ? std::atan2(-w(1, 2), -w(0, 2)) : std::atan2(w(1, 2), w(0, 2));
  const double sp = std::sin(phi), cp = std::cos(phi);
  const double theta = std::atan2(cp * w(0, 2) + sp * w(1, 2), w(2, 2));
  const double psi = std::atan2(-sp * w(0, 0) + cp * w(1, 0), -sp * w(0, 1) + cp * w(1, 1));
  q[3] = phi;
  q[4] = -theta;
  q[5] = psi;
  return q;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Built-in models.

TEST(BuiltinModels, NamesAndValuesFollowModelMd) {
  EXPECT_EQ(builtin_model_names(),
            (std::vector<std::string>{"puma560", "abb_irb2400", "kuka_kr6_r700"}));
  EXPECT_FALSE(builtin_model("irb6600").has_value());
  for (const char* name : kModels) {
    const auto m = builtin_model(name);
    ASSERT_TRUE(m.has_value()) << name;
    EXPECT_EQ(m->name, name);
    EXPECT_TRUE(m->tool.isApprox(default_tool()));
    for (int j = 0; j < kJoints; ++j) {
      EXPECT_LT(m->joint_min[j], m->joint_max[j]);
      EXPECT_GT(m->joint_speed[j], 0.0);
    }
  }
  const RobotModel kuka = model("kuka_kr6_r700");
  EXPECT_DOUBLE_EQ(kuka.opw.c4, 0.080);
  EXPECT_DOUBLE_EQ(kuka.opw.offsets[1], -90 * kDeg);
  EXPECT_EQ(kuka.opw.sign_corrections, (std::array<double, kJoints>{-1, 1, 1, -1, 1, -1}));
  EXPECT_DOUBLE_EQ(kuka.joint_max[2], 156 * kDeg);
  EXPECT_DOUBLE_EQ(kuka.joint_speed[5], 615 * kDeg);
  const RobotModel abb = model("abb_irb2400");
  EXPECT_DOUBLE_EQ(abb.opw.a2, -0.135);
  EXPECT_DOUBLE_EQ(abb.opw.offsets[2], -90 * kDeg);
  EXPECT_DOUBLE_EQ(abb.joint_min[5], -400 * kDeg);
  const RobotModel puma = model("puma560");
  EXPECT_TRUE(puma.has_puma_labels);
  EXPECT_FALSE(abb.has_puma_labels);
  EXPECT_DOUBLE_EQ(puma.opw.c1, 0.67183);
  EXPECT_DOUBLE_EQ(puma.opw.b, -0.15005);
  EXPECT_EQ(puma.link_radius, (std::array<double, kLinks>{0.10, 0.08, 0.07, 0.05, 0.03}));
  EXPECT_NEAR(default_tool().translation().z(), 0.10, 0.0);
  EXPECT_TRUE(default_tool().linear().isIdentity());
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics against independent chains (known answers from outside sources:
// test_kinematics_reference.cpp).

TEST(ForwardOracle, RandomJointsMatchIndependentChains) {
  std::mt19937_64 rng(20240601);
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    double worst = 0.0;
    for (int i = 0; i < 2000; ++i) {
      const Joints q = uniform_any(rng);
      worst = std::max(worst, pose_error(fk_flange(m, q), oracle_fk(name, q)));
    }
    EXPECT_LT(worst, kOracleTol) << name;
  }
}

TEST(ForwardOracle, TcpIsFlangeTimesTool) {
  RobotModel m = model("kuka_kr6_r700");
  m.tool = make_pose(Vec3(0.01, -0.02, 0.15), Vec3(0.1, -0.2, 0.3));
  const Joints q = {0.3, -1.1, 0.7, 0.4, -0.9, 2.0};
  EXPECT_LT(pose_error(fk_tcp(m, q), fk_flange(m, q) * m.tool), kOracleTol);
  EXPECT_LT(
      pose_error(fk_tcp(model("puma560"), q), fk_flange(model("puma560"), q) * default_tool()),
      kOracleTol);
}

TEST(ForwardOracle, PaperAnglesApplySignsAndOffsets) {
  const RobotModel kuka = model("kuka_kr6_r700");
  const Joints t = paper_angles(kuka.opw, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6});
  EXPECT_DOUBLE_EQ(t[0], -0.1);
  EXPECT_DOUBLE_EQ(t[1], 0.2 + kPi / 2);
  EXPECT_DOUBLE_EQ(t[3], -0.4);
  EXPECT_DOUBLE_EQ(t[5], -0.6);
}

// ---------------------------------------------------------------------------------------------
// FK → IK → FK round trips.

TEST(InverseRoundTrip, EveryValidSolutionReproducesThePoseAndQIsAmongThem) {
  const long n = round_trip_samples();
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    std::mt19937_64 rng(0xC0FFEE ^ std::hash<std::string>{}(name));
    double worst_pose = 0.0, worst_q = 0.0, worst_limit = 0.0;
    long missing = 0, bad_representative = 0;
    Joints worst_q_sample{};
    for (long i = 0; i < n; ++i) {
      const Joints q = uniform_in_limits(m, rng);
      const Pose tcp = fk_tcp(m, q);
      const IkSolutions s = ik(m, tcp);
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < kConfigs; ++k) {
        if (!s.valid[k]) continue;
        const Joints& sol = s.joints[k];
        ASSERT_TRUE(all_finite(sol)) << name << " sample " << i << " config " << k;
        ASSERT_TRUE(s.reachable[k]);
        worst_pose = std::max(worst_pose, pose_error(fk_tcp(m, sol), tcp));
        for (int j = 0; j < kJoints; ++j) {
          worst_limit = std::max({worst_limit, m.joint_min[j] - sol[j], sol[j] - m.joint_max[j]});
          // Smallest-magnitude representative inside the limits.
          for (double shift : {-2.0 * kPi, 2.0 * kPi}) {
            const double alt = sol[j] + shift;
            if (alt >= m.joint_min[j] && alt <= m.joint_max[j] &&
                std::abs(alt) < std::abs(sol[j]) - 1e-12) {
              ++bad_representative;
            }
          }
        }
        best = std::min(best, joint_distance(sol, q));
      }
      if (!(best <= kJointTol)) {
        ++missing;
      }
      if (best > worst_q) {
        worst_q = best;
        worst_q_sample = q;
      }
    }
    std::printf("%-14s %ld samples: worst pose error %.2e, worst |q - nearest solution| %.2e rad\n",
                name, n, worst_pose, worst_q);
    EXPECT_LE(worst_pose, kPoseTol) << name;
    EXPECT_LE(worst_limit, kLimitSlack) << name;
    EXPECT_EQ(bad_representative, 0) << name;
    EXPECT_EQ(missing, 0) << name << ": worst joint distance " << worst_q << " at q = ("
                          << worst_q_sample[0] << ", " << worst_q_sample[1] << ", "
                          << worst_q_sample[2] << ", " << worst_q_sample[3] << ", "
                          << worst_q_sample[4] << ", " << worst_q_sample[5] << ")";
  }
}

TEST(InverseRoundTrip, RawSolutionsOverFullCircleReproduceTheFlange) {
  // Joint values outside the limits too: every real raw solution is an exact preimage.
  std::mt19937_64 rng(77);
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    double worst = 0.0;
    int real = 0;
    for (int i = 0; i < 5000; ++i) {
      const Joints q = uniform_any(rng);
      const Pose f = fk_flange(m, q);
      const auto raw = ik_flange_raw(m.opw, f);
      for (const Joints& sol : raw) {
        if (!all_finite(sol)) continue;
        ++real;
        worst = std::max(worst, pose_error(fk_flange(m, sol), f));
      }
    }
    EXPECT_LE(worst, kPoseTol) << name;
    EXPECT_GT(real, 5000 * 4) << name;  // generic poses have at least 4 real solutions
  }
}

TEST(InverseRoundTrip, CustomToolWithRotation) {
  RobotModel m = model("abb_irb2400");
  m.tool = make_pose(Vec3(0.05, 0.0, 0.2), Vec3(0.0, 0.5, 0.2));
  std::mt19937_64 rng(5);
  for (int i = 0; i < 2000; ++i) {
    const Joints q = uniform_in_limits(m, rng);
    const Pose tcp = fk_tcp(m, q);
    const IkSolutions s = ik(m, tcp);
    bool found = false;
    for (int k = 0; k < kConfigs; ++k) {
      if (!s.valid[k]) continue;
      EXPECT_LE(pose_error(fk_tcp(m, s.joints[k]), tcp), kPoseTol);
      found = found || joint_distance(s.joints[k], q) <= kJointTol;
    }
    EXPECT_TRUE(found) << "sample " << i;
  }
}

// ---------------------------------------------------------------------------------------------
// Index order.

TEST(InverseIndexOrder, SmallPerturbationsKeepEachSolutionAtItsIndex) {
  constexpr double kStep = 1e-4;        // rad on every joint of q
  constexpr double kContinuity = 0.02;  // rad: far below the gap between distinct branches
  constexpr double kMinWristSin = 0.1;  // skip near the wrist singularity, where θ4, θ6 spin fast
  constexpr double kMinBranchGap = 0.2;  // skip poses where two branches nearly meet
  std::mt19937_64 rng(4242);
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    int checked = 0;
    for (int i = 0; i < 20000 && checked < 3000; ++i) {
      const Joints q = uniform_in_limits(m, rng);
      const auto a = ik_flange_raw(m.opw, fk_flange(m, q));
      // Conditioning filter on the unperturbed pose.
      bool ok = true;
      for (int k = 0; k < kConfigs && ok; ++k) {
        if (!all_finite(a[k])) {
          ok = false;
          break;
        }
        const Joints t = paper_angles(m.opw, a[k]);
        ok = std::abs(std::sin(t[4])) > kMinWristSin;
        for (int l = 0; l < k && ok; ++l) ok = joint_distance(a[k], a[l]) > kMinBranchGap;
      }
      if (!ok) continue;
      Joints qp = q;
      for (double& x : qp) x += std::uniform_real_distribution<double>(-kStep, kStep)(rng);
      const auto b = ik_flange_raw(m.opw, fk_flange(m, qp));
      ++checked;
      for (int k = 0; k < kConfigs; ++k) {
        ASSERT_TRUE(all_finite(b[k])) << name << " sample " << i << " config " << k;
        EXPECT_LT(joint_distance(a[k], b[k]), kContinuity)
            << name << " sample " << i << " config " << k;
      }
      // The normalised, limit-checked solutions keep their index too.
      const IkSolutions sa = ik(m, fk_tcp(m, q)), sb = ik(m, fk_tcp(m, qp));
      for (int k = 0; k < kConfigs; ++k) {
        if (sa.valid[k] && sb.valid[k]) {
          EXPECT_LT(joint_distance(sa.joints[k], sb.joints[k]), kContinuity);
        }
      }
    }
    EXPECT_GT(checked, 500) << name;
  }
}

TEST(InverseIndexOrder, WristFlipIsIndexPlusFour) {
  std::mt19937_64 rng(99);
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    for (int i = 0; i < 500; ++i) {
      const auto raw = ik_flange_raw(m.opw, fk_flange(m, uniform_in_limits(m, rng)));
      for (int k = 0; k < 4; ++k) {
        if (!all_finite(raw[k])) continue;
        const Joints a = paper_angles(m.opw, raw[k]), b = paper_angles(m.opw, raw[k + 4]);
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(wrap(a[j] - b[j]), 0.0, 1e-12);
        EXPECT_NEAR(wrap(b[3] - a[3] - kPi), 0.0, 1e-12);
        EXPECT_NEAR(wrap(b[4] + a[4]), 0.0, 1e-12);
        EXPECT_NEAR(wrap(b[5] - a[5] + kPi), 0.0, 1e-12);
        EXPECT_GE(a[4], 0.0);  // the unflipped wrist has θ5 ∈ [0, π]
      }
      // Indices 0, 1 share one shoulder solution, 2, 3 the other.
      if (all_finite(raw[0]) && all_finite(raw[1])) {
        EXPECT_NEAR(wrap(raw[0][0] - raw[1][0]), 0.0, 1e-12);
      }
      if (all_finite(raw[2]) && all_finite(raw[3])) {
        EXPECT_NEAR(wrap(raw[2][0] - raw[3][0]), 0.0, 1e-12);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// PUMA labels.

TEST(PumaLabels, ContractOrder) {
  const char* expected[kConfigs] = {"run", "rdn", "ldn", "lun", "ruf", "rdf", "ldf", "luf"};
  for (int k = 0; k < kConfigs; ++k) EXPECT_EQ(puma_label(k), expected[k]);
  EXPECT_TRUE(puma_label(-1).empty());
  EXPECT_TRUE(puma_label(8).empty());
}

// For each index k, the solution must be the one Corke's Paul–Zhang solver returns for label k.
TEST(PumaLabels, MatchCorkePaulZhangSolutions) {
  const RobotModel puma = model("puma560");
  std::mt19937_64 rng(560);
  int compared = 0;
  for (int i = 0; i < 3000; ++i) {
    const Joints q = uniform_in_limits(puma, rng);
    const Pose f = fk_flange(puma, q);
    const auto raw = ik_flange_raw(puma.opw, f);
    for (int k = 0; k < kConfigs; ++k) {
      const auto oracle = puma_paul_zhang(f, puma_label(k));
      ASSERT_EQ(oracle.has_value(), all_finite(raw[k])) << "sample " << i << " " << puma_label(k);
      if (!oracle) continue;
      // The oracle itself must reach the pose (checks the oracle, via the DH chain).
      ASSERT_LT(pose_error(puma_dh_fk(*oracle), f), 1e-8) << "oracle " << puma_label(k);
      const Joints t = paper_angles(puma.opw, raw[k]);
      if (std::abs(std::sin(t[4])) < 1e-6) continue;  // θ4, θ6 split arbitrary at the singularity
      EXPECT_LT(joint_distance(raw[k], *oracle), 1e-8)
          << "sample " << i << " config " << k << " " << puma_label(k);
      ++compared;
    }
  }
  EXPECT_GT(compared, 3000 * 4);
}

TEST(PumaLabels, SemanticsOnSamplePoses) {
  const RobotModel puma = model("puma560");
  // The geometric meaning of each letter, checked on Corke's nominal pose qn.
  const Pose f = fk_flange(puma, {0, kPi / 4, kPi, 0, kPi / 4, 0});
  const auto raw = ik_flange_raw(puma.opw, f);
  for (const Joints& q : raw) ASSERT_TRUE(all_finite(q));
  // Shoulder: r* and l* differ in q1 by roughly π − 2·asin(d3/r) (lefty/righty).
  for (int k : {0, 1, 4, 5}) {
    for (int l : {2, 3, 6, 7})
      EXPECT_GT(std::abs(wrap(raw[k][0] - raw[l][0])), 1.0) << k << " " << l;
  }
  // 'run' vs 'lun': same elbow and wrist letters, different shoulder.
  EXPECT_GT(std::abs(wrap(raw[0][0] - raw[3][0])), 1.0);
  // Elbow up: the elbow P3 lies above the line from shoulder P2 to wrist centre P4.
  for (int k = 0; k < kConfigs; ++k) {
    const auto p = link_points(puma, raw[k]);
    const Vec3 s = p[2], e = p[3], w = p[4];
    const double t = (e - s).dot(w - s) / (w - s).squaredNorm();
    const double above = e.z() - (s + t * (w - s)).z();
    const bool up = puma_label(k)[1] == 'u';
    EXPECT_EQ(above > 0.0, up) << puma_label(k);
  }
  // Wrist: unflipped 'n' has q5 ≤ 0 (Corke: ϑ ≥ 0 with q5 = −ϑ), flipped 'f' has q5 ≥ 0.
  for (int k = 0; k < kConfigs; ++k) {
    if (puma_label(k)[2] == 'n') {
      EXPECT_LE(raw[k][4], 0.0) << puma_label(k);
    } else {
      EXPECT_GE(raw[k][4], 0.0) << puma_label(k);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Normalisation.

TEST(NormaliseJoints, HandPickedCases) {
  const RobotModel puma = model("puma560");
  auto norm = [&](Joints q) {
    const bool ok = normalise_joints(puma, q);
    return std::pair{ok, q};
  };
  {  // already inside, in [−π, π): unchanged
    const auto [ok, q] = norm(deg(10, 20, -30, 40, -50, 60));
    ASSERT_TRUE(ok);
    const Joints e = deg(10, 20, -30, 40, -50, 60);
    for (int j = 0; j < kJoints; ++j) EXPECT_NEAR(q[j], e[j], 1e-15);
  }
  {  // 370° → 10°; q2 200° stays (−160° is outside −45…225); q3 −200° stays (160° outside);
     // q6 200° → −160° (both fit ±266°, smaller magnitude wins); q4 −190° → 170°.
    const auto [ok, q] = norm(deg(370, 200, -200, -190, 0, 200));
    ASSERT_TRUE(ok);
    const Joints e = deg(10, 200, -200, 170, 0, -160);
    for (int j = 0; j < kJoints; ++j) EXPECT_NEAR(q[j], e[j], 1e-12) << j;
  }
  {  // q6 = 620° → 260°: −100° fits ±266° and is smaller
    const auto [ok, q] = norm(deg(0, 0, 0, 0, 0, 620));
    ASSERT_TRUE(ok);
    EXPECT_NEAR(q[5], -100 * kDeg, 1e-12);
  }
  EXPECT_FALSE(norm(deg(170, 0, 0, 0, 0, 0)).first);  // q1 ±160°: 170° and −190° both outside
  EXPECT_FALSE(norm(deg(0, 0, 0, 0, 101, 0)).first);  // q5 ±100°
  EXPECT_FALSE(norm(deg(0, 0, 90, 0, 0, 0)).first);   // q3 −225…45: 90° and −270° outside
  EXPECT_FALSE(norm(deg(0, -100, 0, 0, 0, 0)).first);  // q2 −45…225: −100°, 260° outside
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(norm({0, 0, 0, nan, 0, 0}).first);
  EXPECT_FALSE(norm({0, 0, 0, 0, 0, inf}).first);
  EXPECT_FALSE(norm({-inf, 0, 0, 0, 0, 0}).first);
  {  // exactly on a limit is inside
    const auto [ok, q] = norm(deg(160, -45, 45, 170, -100, 266));
    ASSERT_TRUE(ok);
    EXPECT_NEAR(q[0], 160 * kDeg, 1e-12);
    EXPECT_NEAR(q[5], -94 * kDeg, 1e-12);  // 266° ≡ −94°, smaller magnitude
  }
  {  // ±180° with limits ±180° (ABB q1): the [−π, π) representative −π is preferred
    Joints q = {kPi, 0, 0, 0, 0, 0};
    ASSERT_TRUE(normalise_joints(model("abb_irb2400"), q));
    EXPECT_DOUBLE_EQ(q[0], -kPi);
  }
}

TEST(NormaliseJoints, MatchesBruteForceOverRepresentatives) {
  std::mt19937_64 rng(31337);
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    for (int i = 0; i < 20000; ++i) {
      Joints q;
      for (double& x : q) x = std::uniform_real_distribution<double>(-12.0, 12.0)(rng);
      // Brute force per joint: representatives q + 2πn inside the limits, smallest magnitude.
      bool expect_ok = true;
      Joints expect{};
      for (int j = 0; j < kJoints; ++j) {
        double best = std::numeric_limits<double>::quiet_NaN();
        for (int n = -6; n <= 6; ++n) {
          const double c = q[j] + 2.0 * kPi * n;
          if (c >= m.joint_min[j] && c <= m.joint_max[j] && !(std::abs(c) >= std::abs(best)))
            best = c;
        }
        if (std::isnan(best)) expect_ok = false;
        expect[j] = best;
      }
      Joints got = q;
      const bool ok = normalise_joints(m, got);
      ASSERT_EQ(ok, expect_ok) << name << " sample " << i;
      if (!ok) continue;
      for (int j = 0; j < kJoints; ++j) {
        EXPECT_NEAR(got[j], expect[j], 1e-12) << name << " joint " << j;
        EXPECT_GE(got[j], m.joint_min[j] - kLimitSlack);
        EXPECT_LE(got[j], m.joint_max[j] + kLimitSlack);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Singular and unreachable poses.

TEST(InverseSingular, WristSingularityTheta5Zero) {
  std::mt19937_64 rng(55);
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    for (int i = 0; i < 2000; ++i) {
      Joints q = uniform_in_limits(m, rng);
      q[4] = 0.0;  // θ5 = 0 for all three models (offset 0)
      if (i % 2) {
        q[3] = 0.0;
        q[5] = 0.0;
      }
      const Pose tcp = fk_tcp(m, q);
      const IkSolutions s = ik(m, tcp);
      int valid = 0;
      for (int k = 0; k < kConfigs; ++k) {
        if (s.reachable[k]) {
          EXPECT_TRUE(all_finite(s.joints[k]));
        }
        if (!s.valid[k]) continue;
        ++valid;
        ASSERT_TRUE(all_finite(s.joints[k]));
        EXPECT_LE(pose_error(fk_tcp(m, s.joints[k]), tcp), kPoseTol) << name << " config " << k;
      }
      EXPECT_GT(valid, 0) << name << " sample " << i;
    }
  }
}

TEST(InverseSingular, WristFoldedTheta5Pi) {
  // θ5 = π is outside every model's limits but the raw solutions must still be exact.
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    Joints t = {0.3, 0.2, -0.4, 0.7, kPi, -0.5};
    const Joints q = joints_from_paper(m.opw, t);
    const Pose f = fk_flange(m, q);
    for (const Joints& sol : ik_flange_raw(m.opw, f)) {
      if (all_finite(sol)) {
        EXPECT_LE(pose_error(fk_flange(m, sol), f), kPoseTol) << name;
      }
    }
  }
}

TEST(InverseSingular, OutOfReachHasNoSolutionAndNoNaNLeak) {
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    for (const Vec3& p :
         {Vec3(5, 0, 0), Vec3(0, 5, 1), Vec3(-3, 3, 3), Vec3(0, 0, 5), Vec3(0, 0, -5)}) {
      for (const Vec3& rpy : {Vec3(kPi, 0, 0), Vec3(0.3, -0.2, 1.0)}) {
        const IkSolutions s = ik(m, make_pose(p, rpy));
        for (int k = 0; k < kConfigs; ++k) {
          EXPECT_FALSE(s.valid[k]) << name;
          EXPECT_FALSE(s.reachable[k]) << name;
        }
      }
    }
    // Non-finite input pose: nothing valid.
    Pose bad = Pose::Identity();
    bad.translation() = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 1);
    const IkSolutions s = ik(m, bad);
    for (int k = 0; k < kConfigs; ++k) EXPECT_FALSE(s.valid[k]);
  }
}

TEST(InverseSingular, PosesNearTheReachBoundaryNeverLeakNaN) {
  // Sweep radially through the workspace boundary: valid solutions are always finite and exact.
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    for (double r = 0.0; r < 2.0; r += 0.0021) {
      for (double z : {-0.3, 0.2, 0.8, 1.4}) {
        const Pose tcp = make_pose(Vec3(r, 0.1, z), Vec3(kPi, 0, 0));
        const IkSolutions s = ik(m, tcp);
        for (int k = 0; k < kConfigs; ++k) {
          if (!s.valid[k]) continue;
          ASSERT_TRUE(all_finite(s.joints[k]));
          EXPECT_LE(pose_error(fk_tcp(m, s.joints[k]), tcp), kPoseTol)
              << name << " r " << r << " z " << z;
        }
      }
    }
  }
}

TEST(InverseSingular, WristCentreOnBaseAxis) {
  // ABB and KUKA (b = 0): the wrist centre on the z axis (shoulder singularity), θ1 arbitrary.
  for (const char* name : {"abb_irb2400", "kuka_kr6_r700"}) {
    const RobotModel m = model(name);
    // Paper angles with cx1 = a1 + c2·sin θ2 + k·sin(θ2 + θ3 + ψ3) = 0: pick θ2, solve θ3.
    const OpwParameters& p = m.opw;
    const double k = std::hypot(p.a2, p.c3), psi3 = std::atan2(p.a2, p.c3);
    for (double t2 : {0.2, 0.35, -0.1}) {
      const double t3 = std::asin(-(p.a1 + p.c2 * std::sin(t2)) / k) - t2 - psi3;
      const Joints q = joints_from_paper(p, {0.4, t2, t3, 0.3, 0.8, -0.2});
      const Pose f = fk_flange(m, q);
      const Vec3 wc = f.translation() - p.c4 * f.linear().col(2);
      ASSERT_LT(std::hypot(wc.x(), wc.y()), 1e-12);
      int real = 0;
      for (const Joints& sol : ik_flange_raw(p, f)) {
        if (!all_finite(sol)) continue;
        ++real;
        EXPECT_LE(pose_error(fk_flange(m, sol), f), kPoseTol) << name;
      }
      EXPECT_GT(real, 0) << name;
      const IkSolutions s = ik(m, f * m.tool);
      for (int c = 0; c < kConfigs; ++c) {
        if (s.valid[c]) {
          EXPECT_TRUE(all_finite(s.joints[c]));
        }
      }
    }
  }
  // PUMA (b ≠ 0): a wrist centre on the z axis is closer than |b| to it, so out of reach.
  const RobotModel puma = model("puma560");
  const Pose f = pose_from(Mat3::Identity(), Vec3(0, 0, 1.2));
  for (const Joints& sol : ik_flange_raw(puma.opw, f)) EXPECT_FALSE(all_finite(sol));
  const IkSolutions s = ik(puma, f * puma.tool);
  for (int c = 0; c < kConfigs; ++c) EXPECT_FALSE(s.valid[c]);
}

TEST(InverseSingular, PumaWristCentreExactlyAtShoulderOffset) {
  // cx1 = 0: the wrist centre lies at exactly |b| from the z axis (the two shoulder solutions
  // meet). Reachable, so rounding must not turn sqrt(r² − b²) into NaN.
  const RobotModel puma = model("puma560");
  const OpwParameters& p = puma.opw;
  const double k = std::hypot(p.a2, p.c3), psi3 = std::atan2(p.a2, p.c3);
  int with_solution = 0;
  for (double t1 = -2.5; t1 < 2.5; t1 += 0.1) {
    for (double t2 : {0.3, 0.5, -0.2}) {
      const double t3 = std::asin(-(p.a1 + p.c2 * std::sin(t2)) / k) - t2 - psi3;
      const Joints q = joints_from_paper(p, {t1, t2, t3, 0.3, 0.8, -0.2});
      const Pose f = fk_flange(puma, q);
      int real = 0;
      for (const Joints& sol : ik_flange_raw(p, f)) {
        if (!all_finite(sol)) continue;
        ++real;
        EXPECT_LE(pose_error(fk_flange(puma, sol), f), kPoseTol);
      }
      with_solution += real > 0;
    }
  }
  EXPECT_EQ(with_solution, 50 * 3);
}

TEST(InverseSingular, ElbowFullyStretched) {
  // θ3 = −ψ3: upper arm and forearm in line, the two elbow solutions meet. Reachable, so the
  // arccos argument must not be lost to rounding just beyond ±1.
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    const OpwParameters& p = m.opw;
    const double psi3 = std::atan2(p.a2, p.c3);
    int with_solution = 0, cases = 0;
    for (double t1 = -2.0; t1 < 2.0; t1 += 0.25) {
      for (double t2 = -1.0; t2 < 1.0; t2 += 0.1) {
        ++cases;
        const Joints q = joints_from_paper(p, {t1, t2, -psi3, 0.4, 0.9, 0.1});
        const Pose f = fk_flange(m, q);
        int real = 0;
        for (const Joints& sol : ik_flange_raw(p, f)) {
          if (!all_finite(sol)) continue;
          ++real;
          EXPECT_LE(pose_error(fk_flange(m, sol), f), kPoseTol) << name;
        }
        with_solution += real > 0;
      }
    }
    EXPECT_EQ(with_solution, cases) << name;
  }
}

TEST(InverseSingular, NamedPumaPosesAreSolved) {
  const RobotModel puma = model("puma560");
  for (const Joints& q :
       {Joints{0, 0, 0, 0, 0, 0}, Joints{0, kPi / 2, -kPi / 2, 0, 0, 0},
        Joints{0, 0, -kPi / 2, 0, 0, 0}, Joints{0, kPi / 4, kPi, 0, kPi / 4, 0}}) {
    const Pose tcp = fk_tcp(puma, q);
    const IkSolutions s = ik(puma, tcp);
    bool found = false;
    for (int k = 0; k < kConfigs; ++k) {
      if (!s.valid[k]) continue;
      EXPECT_LE(pose_error(fk_tcp(puma, s.joints[k]), tcp), kPoseTol);
      found = found || joint_distance(s.joints[k], q) < 1e-7;
    }
    // At θ5 = 0 (qz, qr, qs) too: q4 = 0 there, the split IK uses (MODEL.md §1).
    EXPECT_TRUE(found);
  }
}

// ---------------------------------------------------------------------------------------------
// Link points.

TEST(LinkPoints, ContractGeometry) {
  std::mt19937_64 rng(8);
  for (const char* name : kModels) {
    const RobotModel m = model(name);
    const OpwParameters& p = m.opw;
    for (int i = 0; i < 2000; ++i) {
      const Joints q = uniform_any(rng);
      const auto pts = link_points(m, q);
      const Pose flange = fk_flange(m, q);
      EXPECT_LT(pts[0].norm(), kOracleTol);
      EXPECT_LT((pts[1] - Vec3(0, 0, p.c1)).norm(), kOracleTol);
      EXPECT_NEAR((pts[2] - pts[1]).norm(), std::hypot(p.a1, p.b), kOracleTol);
      EXPECT_NEAR(pts[2].z(), p.c1, kOracleTol);
      EXPECT_NEAR((pts[3] - pts[2]).norm(), p.c2, kOracleTol);
      EXPECT_NEAR((pts[4] - pts[3]).norm(), std::hypot(p.a2, p.c3), kOracleTol);
      EXPECT_LT((pts[4] - (flange.translation() - p.c4 * flange.linear().col(2))).norm(),
                kOracleTol);
      EXPECT_LT((pts[5] - fk_tcp(m, q).translation()).norm(), kOracleTol);
      // MODEL.md formulas for P2 and P3 in terms of the paper angles.
      const Joints t = paper_angles(p, q);
      const Eigen::AngleAxisd rz(t[0], Vec3::UnitZ());
      EXPECT_LT((pts[2] - (rz * Vec3(p.a1, p.b, 0) + Vec3(0, 0, p.c1))).norm(), kOracleTol);
      EXPECT_LT((pts[3] - (rz * Vec3(p.a1 + p.c2 * std::sin(t[1]), p.b, 0) +
                           Vec3(0, 0, p.c1 + p.c2 * std::cos(t[1]))))
                    .norm(),
                kOracleTol);
    }
  }
  // The PUMA's wrist centre is its flange (c4 = 0); with a custom tool P5 follows the tool.
  RobotModel puma = model("puma560");
  puma.tool = make_pose(Vec3(0.02, 0.0, 0.3), Vec3(0.0, 0.0, 0.0));
  const Joints q = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const auto pts = link_points(puma, q);
  EXPECT_LT((pts[4] - fk_flange(puma, q).translation()).norm(), kOracleTol);
  EXPECT_LT((pts[5] - fk_tcp(puma, q).translation()).norm(), kOracleTol);
}

// ---------------------------------------------------------------------------------------------
// Move time (Eq. 2, 3).

TEST(MoveTime, SlowestJointDecides) {
  const RobotModel puma = model("puma560");
  const Joints a = deg(0, 0, 0, 0, 0, 0);
  EXPECT_DOUBLE_EQ(move_time(puma, a, a), 0.0);
  // 87°/s on joint 2: 87° takes 1 s; 110° on joint 1 at 110°/s also 1 s; 306° on joint 4 at 306°/s.
  EXPECT_NEAR(move_time(puma, a, deg(55, 87, 0, 0, 0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(move_time(puma, a, deg(0, 0, -276, 0, 0, 0)), 2.0, 1e-12);
  EXPECT_NEAR(move_time(puma, deg(10, 0, 0, 0, 0, 0), a), 10.0 / 110.0, 1e-12);
  const Joints b = deg(30, -20, 40, 100, -50, 200);
  EXPECT_DOUBLE_EQ(move_time(puma, a, b), move_time(puma, b, a));
}
