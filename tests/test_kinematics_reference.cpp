// Known-answer tests of the OPW kinematics (MODEL.md §1) against outside sources, each named at
// its test: Corke's named PUMA 560 poses (FK, IK index and label), the ROS-Industrial URDF joint
// chains of the ABB IRB 2400 and the KUKA KR6 R700 sixx (tool0), opw_kinematics' KR6 R700
// regression pose, and the wrist singularity θ5 = 0, where IK follows opw_kinematics: θ4 = 0 for
// k = 0…3, θ6 takes the whole θ4 + θ6, and k + 4 is the flip (θ4 + π, −θ5, θ6 − π).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <string_view>
#include <vector>

#include "cellsched/kinematics.hpp"

using namespace cellsched;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
/// Agreement between our FK and a chain multiplied out from the same exact numbers.
constexpr double kExactTol = 1e-12;
/// Agreement with a pose printed to 4 decimals (Corke's toolbox output).
constexpr double kPrintedTol = 1e-4;
/// Agreement with the float-precision MoveIt pose quoted by opw_kinematics' tests.
constexpr double kFloatTol = 1e-5;
/// Pose agreement demanded of every IK solution (metres, and rotation-matrix entries).
constexpr double kIkPoseTol = 1e-9;
/// Joint-space agreement of a recovered IK solution with the vector it came from (radians).
constexpr double kIkJointTol = 1e-9;
/// The same at θ5 = 1e-6 rad, where θ4 and θ6 carry the arm angles' error over |sin θ5|
/// (~1e-16 / 1e-6, up to ~1e-10 / 1e-6 next to a shoulder or elbow singularity).
constexpr double kNearJointTol = 1e-4;
/// Height of Corke's PUMA 560 pedestal, 26.45 in; our base frame is on the floor (MODEL.md §1).
constexpr double kPedestal = 26.45 * 0.0254;
/// MODEL.md §1: |sin θ5| below which IK takes θ4 = 0.
constexpr double kSingularSin = 1e-10;
/// Paper θ5 of the regular wrist that fixes a joint vector's arm index (see arm_index).
constexpr double kRegularTheta5 = 0.3;

const char* const kAllModels[] = {"puma560", "abb_irb2400", "kuka_kr6_r700"};

RobotModel builtin(std::string_view name) {
  const auto m = builtin_model(name);
  if (!m) ADD_FAILURE() << "no built-in model " << name;
  return m.value_or(RobotModel{});
}

/// A joint vector given in degrees.
Joints from_deg(Joints d) {
  for (double& x : d) x *= kDeg;
  return d;
}

/// Largest per-joint difference, each taken modulo 2π.
double max_joint_gap(const Joints& a, const Joints& b) {
  double gap = 0.0;
  for (int j = 0; j < kJoints; ++j)
    gap = std::max(gap, std::abs(std::remainder(a[j] - b[j], 2 * kPi)));
  return gap;
}

/// Largest difference of translation components and rotation-matrix entries.
double max_pose_gap(const Pose& a, const Pose& b) {
  return std::max((a.translation() - b.translation()).cwiseAbs().maxCoeff(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

Mat3 rows(double a, double b, double c, double d, double e, double f, double g, double h,
          double i) {
  Mat3 r;
  r << a, b, c, d, e, f, g, h, i;
  return r;
}

// ---------------------------------------------------------------------------------------------
// An independent FK: the URDF chain as a product of 4×4 homogeneous transforms.

using Mat4 = Eigen::Matrix4d;

/// Rotation by angle a about the unit axis u (Rodrigues: I + sin a·[u]× + (1 − cos a)·[u]×²).
Mat3 axis_rotation(const Vec3& u, double a) {
  const Mat3 k = rows(0, -u.z(), u.y(), u.z(), 0, -u.x(), -u.y(), u.x(), 0);
  return Mat3::Identity() + std::sin(a) * k + (1.0 - std::cos(a)) * k * k;
}

/// URDF `<origin rpy="r p y">`: fixed-axis roll, pitch, yaw, R = Rz(y)·Ry(p)·Rx(r).
Mat3 urdf_rpy(const Vec3& rpy) {
  return axis_rotation(Vec3::UnitZ(), rpy.z()) * axis_rotation(Vec3::UnitY(), rpy.y()) *
         axis_rotation(Vec3::UnitX(), rpy.x());
}

Mat4 homogeneous(const Mat3& r, const Vec3& t) {
  Mat4 h = Mat4::Identity();
  h.topLeftCorner<3, 3>() = r;
  h.topRightCorner<3, 1>() = t;
  return h;
}

/// One URDF joint: `<origin xyz rpy>` and, for a revolute joint, `<axis xyz>`.
struct UrdfJoint {
  Vec3 xyz, rpy;
  std::optional<Vec3> axis;  ///< none: a fixed joint
};

/// The last link in base_link: Π over the chain of origin · rotation(axis, q_j).
Mat4 urdf_fk(const std::vector<UrdfJoint>& chain, const Joints& q) {
  Mat4 t = Mat4::Identity();
  int j = 0;
  for (const UrdfJoint& joint : chain) {
    t = t * homogeneous(urdf_rpy(joint.rpy), joint.xyz);
    if (joint.axis) t = t * homogeneous(axis_rotation(*joint.axis, q[j++]), Vec3::Zero());
  }
  return t;
}

/// ROS-Industrial abb_irb2400_support, urdf/irb2400_macro.xacro (the macro that irb2400.xacro and
/// urdf/irb2400.urdf expand; github.com/ros-industrial/abb): joint_1 … joint_6, then the fixed
/// joint_6-tool0 with rpy (0, 1.57079632679, 0), i.e. π/2 to 11 digits.
const std::vector<UrdfJoint>& irb2400_chain() {
  static const std::vector<UrdfJoint> chain = {
      {{0, 0, 0}, {0, 0, 0}, Vec3(0, 0, 1)},     {{0.1, 0, 0.615}, {0, 0, 0}, Vec3(0, 1, 0)},
      {{0, 0, 0.705}, {0, 0, 0}, Vec3(0, 1, 0)}, {{0.258, 0, 0.135}, {0, 0, 0}, Vec3(1, 0, 0)},
      {{0.497, 0, 0}, {0, 0, 0}, Vec3(0, 1, 0)}, {{0.085, 0, 0}, {0, 0, 0}, Vec3(1, 0, 0)},
      {{0, 0, 0}, {0, kPi / 2, 0}, std::nullopt}};
  return chain;
}

/// ROS-Industrial kuka_kr6_support, urdf/kr6r700sixx_macro.xacro
/// (github.com/ros-industrial/kuka_experimental): joint_a1 … joint_a6, the fixed joint_a6-flange
/// (identity) and flange-tool0 with rpy (0, radians(90), 0).
const std::vector<UrdfJoint>& kr6r700sixx_chain() {
  static const std::vector<UrdfJoint> chain = {
      {{0, 0, 0.4}, {0, 0, 0}, Vec3(0, 0, -1)},  {{0.025, 0, 0}, {0, 0, 0}, Vec3(0, 1, 0)},
      {{0.315, 0, 0}, {0, 0, 0}, Vec3(0, 1, 0)}, {{0, 0, 0.035}, {0, 0, 0}, Vec3(-1, 0, 0)},
      {{0.365, 0, 0}, {0, 0, 0}, Vec3(0, 1, 0)}, {{0.080, 0, 0}, {0, 0, 0}, Vec3(-1, 0, 0)},
      {{0, 0, 0}, {0, 0, 0}, std::nullopt},      {{0, 0, 0}, {0, kPi / 2, 0}, std::nullopt}};
  return chain;
}

Pose as_pose(const Mat4& h) {
  Pose p = Pose::Identity();
  p.linear() = h.topLeftCorner<3, 3>();
  p.translation() = h.topRightCorner<3, 1>();
  return p;
}

/// The opw index of q's arm (θ1…θ3): where q with a regular wrist, θ5 = kRegularTheta5, comes
/// back among k = 0…3; away from the singularity our order is opw_kinematics' (MODEL.md §1).
std::optional<int> arm_index(const RobotModel& m, Joints q) {
  q[4] = (kRegularTheta5 + m.opw.offsets[4]) * m.opw.sign_corrections[4];
  const IkSolutions s = ik(m, fk_tcp(m, q));
  for (int k = 0; k < 4; ++k) {
    if (s.valid[k] && max_joint_gap(s.joints[k], q) < kIkJointTol) return k;
  }
  return std::nullopt;
}

/// Uniform joint values inside the model's limits, with paper θ4 = t4 and θ5 = t5.
Joints sample(const RobotModel& m, std::mt19937_64& rng, std::optional<double> t4, double t5) {
  Joints q;
  for (int j = 0; j < kJoints; ++j) {
    q[j] = std::uniform_real_distribution<double>(m.joint_min[j], m.joint_max[j])(rng);
  }
  if (t4) q[3] = (*t4 + m.opw.offsets[3]) * m.opw.sign_corrections[3];
  q[4] = (t5 + m.opw.offsets[4]) * m.opw.sign_corrections[4];
  return q;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Corke's PUMA 560.

// Corke, Robotics Toolbox for MATLAB, mdl_puma560 (github.com/petercorke/robotics-toolbox-matlab),
// named poses qz = [0 0 0 0 0 0], qr = [0 90 −90 0 0 0]°, qs = [0 0 −90 0 0 0]°. FK multiplied out
// from its DH table (a2 = d4 = 0.4318, a3 = 0.0203, d3 = 0.15005) plus the pedestal; for qz the
// toolbox wiki ("Arm robot examples") prints p560.fkine(qz) = [1 0 0 0.4521; 0 1 0 −0.15;
// 0 0 1 0.4318] without the pedestal. The label is the config whose Paul–Zhang solution (Corke's
// ikine_a) is the pose itself: for all three q1 = 0 is righty ('r'); the elbow sign n2 of
// q2 = atan2(pz, V114) + n2·acos(…) is −1 for qz (q2 = 0 < atan2(0.4318, 0.4521)) and +1 for qr
// and qs ('d', 'u'); θ5 = 0 is the singular wrist, where the ZYZ Euler step ikine_a calls
// (spatialmath-python's tr2eul, |R13|, |R23| < 10·eps) and opw_kinematics both set φ = q4 = 0
// ('n'). The index is the contract's order of the labels (MODEL.md §1).
TEST(ReferencePuma560, CorkeNamedPosesFkIndexAndLabel) {
  struct Named {
    const char* name;
    Joints q;
    Mat3 r;
    Vec3 p;
    int k;
    std::string_view label;
  };
  const Mat3 tool_along_x = rows(0, 0, 1, 0, 1, 0, -1, 0, 0);
  const Named poses[] = {
      {"qz",
       from_deg({0, 0, 0, 0, 0, 0}),
       Mat3::Identity(),
       {0.4521, -0.15005, 0.4318 + kPedestal},
       1,
       "rdn"},
      {"qr",
       from_deg({0, 90, -90, 0, 0, 0}),
       Mat3::Identity(),
       {0.0203, -0.15005, 0.8636 + kPedestal},
       0,
       "run"},
      {"qs",
       from_deg({0, 0, -90, 0, 0, 0}),
       tool_along_x,
       {0.8636, -0.15005, kPedestal - 0.0203},
       0,
       "run"},
  };
  const RobotModel puma = builtin("puma560");
  for (const Named& n : poses) {
    const Pose f = fk_flange(puma, n.q);
    EXPECT_LT((f.linear() - n.r).cwiseAbs().maxCoeff(), kExactTol) << n.name;
    EXPECT_LT((f.translation() - n.p).cwiseAbs().maxCoeff(), kExactTol) << n.name;
    const IkSolutions s = ik(puma, fk_tcp(puma, n.q));
    ASSERT_TRUE(s.valid[n.k]) << n.name;
    EXPECT_LT(max_joint_gap(s.joints[n.k], n.q), kIkJointTol) << n.name;
    EXPECT_EQ(puma_label(n.k), n.label) << n.name;
    // The flip k + 4 (θ4 + π) has q4 = ±180°, outside mdl_puma560's −110°…170°.
    EXPECT_TRUE(s.reachable[n.k + 4]) << n.name;
    EXPECT_FALSE(s.valid[n.k + 4]) << n.name;
  }
}

// Corke, RVC3-python README (github.com/petercorke/RVC3-python), "Simple scripting":
//   puma.fkine(puma.qn), qn = [0, π/4, π, 0, π/4, 0] =
//   [0 0 1 0.5963; 0 1 0 -0.1501; -1 0 0 0.6575]
// This output includes the pedestal. The current Python Puma560 source sets d1 = 0.672 m, which
// would print 0.6576; the printed 0.6575 matches a shoulder height of 0.6718 ± 0.00005 m, i.e. the
// 26.45 in = 0.67183 m pedestal that MODEL.md prescribes, so z is compared as printed.
TEST(ReferencePuma560, CorkeQnPrintedByRvc3) {
  const Pose f = fk_flange(builtin("puma560"), {0, kPi / 4, kPi, 0, kPi / 4, 0});
  EXPECT_LT((f.linear() - rows(0, 0, 1, 0, 1, 0, -1, 0, 0)).cwiseAbs().maxCoeff(), kPrintedTol);
  EXPECT_LT((f.translation() - Vec3(0.5963, -0.1501, 0.6575)).cwiseAbs().maxCoeff(), kPrintedTol);
}

// mdl_puma560's joint limits (its L(j).qlim, after Wang & Chen, IEEE Trans. RA 7(4), 1991), which
// MODEL.md §1 adopts; the Python toolbox's Puma560 uses others (±110°, ±135°, ±266° on 2, 3, 4).
TEST(ReferencePuma560, JointLimitsAreMdlPuma560s) {
  const RobotModel puma = builtin("puma560");
  const Joints lo = from_deg({-160, -45, -225, -110, -100, -266});
  const Joints hi = from_deg({160, 225, 45, 170, 100, 266});
  for (int j = 0; j < kJoints; ++j) {
    EXPECT_DOUBLE_EQ(puma.joint_min[j], lo[j]) << j;
    EXPECT_DOUBLE_EQ(puma.joint_max[j], hi[j]) << j;
  }
}

// ---------------------------------------------------------------------------------------------
// ROS-Industrial URDFs: our FK flange is their tool0.

TEST(ReferenceUrdf, Irb2400AndKr6FkMatchTheUrdfChains) {
  const Joints samples[] = {from_deg({0, 0, 0, 0, 0, 0}),
                            from_deg({10, 20, 30, 0, 0, 0}),
                            from_deg({30, -40, 50, 60, -70, 80}),
                            from_deg({-120, -60, 40, -150, 100, -300}),
                            from_deg({165, 20, -50, 170, -20, 340}),
                            from_deg({-90, 5, -10, 45, 90, 180})};
  const RobotModel abb = builtin("abb_irb2400"), kuka = builtin("kuka_kr6_r700");
  for (const Joints& q : samples) {
    EXPECT_LT(max_pose_gap(fk_flange(abb, q), as_pose(urdf_fk(irb2400_chain(), q))), kExactTol);
    EXPECT_LT(max_pose_gap(fk_flange(kuka, q), as_pose(urdf_fk(kr6r700sixx_chain(), q))),
              kExactTol);
  }
}

// The same chains multiplied out by hand. IRB 2400 at 0: wrist centre (0.1 + 0.258 + 0.497, 0,
// 0.615 + 0.705 + 0.135), tool0 0.085 further along x, tool axis +x; joint_2 = 90° turns the
// shoulder-to-tool0 vector (0.840, 0, 0.840) about +y to (0.840, 0, −0.840), tool axis −z.
// KR6 at 0: (0.025 + 0.315 + 0.365 + 0.080, 0, 0.4 + 0.035), tool axis +x; joint_a3 = 90° turns
// (0.445, 0, 0.035) about +y to (0.035, 0, −0.445), tool axis −z.
TEST(ReferenceUrdf, HandMultipliedPoses) {
  struct Case {
    const char* model;
    Joints q;
    Vec3 p, tool_axis;
  };
  const Case cases[] = {
      {"abb_irb2400", from_deg({0, 0, 0, 0, 0, 0}), {0.940, 0, 1.455}, {1, 0, 0}},
      {"abb_irb2400", from_deg({0, 90, 0, 0, 0, 0}), {0.940, 0, -0.225}, {0, 0, -1}},
      {"kuka_kr6_r700", from_deg({0, 0, 0, 0, 0, 0}), {0.785, 0, 0.435}, {1, 0, 0}},
      {"kuka_kr6_r700", from_deg({0, 0, 90, 0, 0, 0}), {0.375, 0, -0.045}, {0, 0, -1}},
  };
  for (const Case& c : cases) {
    const Pose f = fk_flange(builtin(c.model), c.q);
    EXPECT_LT((f.translation() - c.p).cwiseAbs().maxCoeff(), kExactTol) << c.model;
    EXPECT_LT((f.linear().col(2) - c.tool_axis).cwiseAbs().maxCoeff(), kExactTol) << c.model;
    EXPECT_LT((f.linear().col(1) - Vec3::UnitY()).cwiseAbs().maxCoeff(), kExactTol) << c.model;
  }
  const auto pts = link_points(builtin("abb_irb2400"), from_deg({0, 0, 0, 0, 0, 0}));
  EXPECT_LT((pts[4] - Vec3(0.855, 0.0, 1.455)).norm(), kExactTol);
}

// ---------------------------------------------------------------------------------------------
// opw_kinematics' own regression pose.

// opw_kinematics test/sign_corrections_tests.cpp (github.com/Jmeyer1292/opw_kinematics): KUKA KR6
// R700 sixx at q = 0.2 rad on every joint, pose copied there from MoveIt (float precision); its
// IK test asks every solution to reproduce that pose. We ask that q itself is among them too.
TEST(ReferenceOpw, Kr6R700AtPointTwoRadOnEveryJoint) {
  const RobotModel kuka = builtin("kuka_kr6_r700");
  const Joints q = {0.2, 0.2, 0.2, 0.2, 0.2, 0.2};
  const Pose f = fk_flange(kuka, q);
  const Mat3 r = rows(-0.5965795, 0.000371195, 0.8025539, -0.2724458, 0.9405218, -0.202958,
                      -0.7548948, -0.3397331, -0.5609949);
  EXPECT_LT((f.linear() - r).cwiseAbs().maxCoeff(), kFloatTol);
  EXPECT_LT((f.translation() - Vec3(0.7341169, -0.1520347, 0.182639)).cwiseAbs().maxCoeff(),
            kFloatTol);
  const IkSolutions s = ik(kuka, fk_tcp(kuka, q));
  int found = 0;
  for (int k = 0; k < kConfigs; ++k) {
    if (!s.valid[k]) continue;
    EXPECT_LT(max_pose_gap(fk_flange(kuka, s.joints[k]), f), kIkPoseTol) << k;
    found += max_joint_gap(s.joints[k], q) < kIkJointTol;
  }
  EXPECT_EQ(found, 1);
}

// ---------------------------------------------------------------------------------------------
// The wrist singularity θ5 = 0 (issue 18): opw_kinematics' and Corke's answers.

TEST(ReferenceWristSingularity, IssueCases) {
  struct Case {
    const char* model;
    Joints q;
    int k;
    Joints expect;
  };
  const Case cases[] = {
      {"abb_irb2400", from_deg({0, 0, 0, 0, 0, 0}), 0, from_deg({0, 0, 0, 0, 0, 0})},
      {"kuka_kr6_r700", from_deg({10, 20, 30, 0, 0, 0}), 0, from_deg({10, 20, 30, 0, 0, 0})},
      // θ4 = 40° folds into θ6: the vector comes back as q4 = 0, q6 = 40° − 40° at 'rdn'.
      {"puma560", from_deg({10, 20, 30, 40, 0, -40}), 1, from_deg({10, 20, 30, 0, 0, 0})},
  };
  for (const Case& c : cases) {
    const RobotModel m = builtin(c.model);
    const IkSolutions s = ik(m, fk_tcp(m, c.q));
    ASSERT_TRUE(s.valid[c.k]) << c.model;
    EXPECT_LT(max_joint_gap(s.joints[c.k], c.expect), kIkJointTol) << c.model;
  }
  // opw's k = 5 for the PUMA case is invalid: the flip puts q4 at ±180°, outside −110°…170°.
  const RobotModel puma = builtin("puma560");
  const auto raw = ik_flange_raw(puma.opw, fk_flange(puma, from_deg({10, 20, 30, 40, 0, -40})));
  EXPECT_NEAR(std::abs(std::remainder(raw[5][3], 2 * kPi)), kPi, kIkJointTol);
  const IkSolutions s = ik(puma, fk_tcp(puma, from_deg({10, 20, 30, 40, 0, -40})));
  EXPECT_TRUE(s.reachable[5]);
  EXPECT_FALSE(s.valid[5]);
}

// Seeded FK → IK → FK with θ4 = 0 and θ5 exactly 0 or ±1e-12: q comes back at its opw index k,
// and k + 4 is its flip.
TEST(ReferenceWristSingularity, RoundTripWithTheta4ZeroReturnsQAtItsIndex) {
  for (const char* name : kAllModels) {
    const RobotModel m = builtin(name);
    std::mt19937_64 rng(1800 + std::string_view(name).size());
    int checked = 0;
    for (int i = 0; i < 1500; ++i) {
      for (double t5 : {0.0, 1e-12, -1e-12}) {
        const Joints q = sample(m, rng, 0.0, t5);
        const auto k = arm_index(m, q);
        if (!k) continue;  // an arm at a shoulder or elbow singularity (never seen in practice)
        ++checked;
        const IkSolutions s = ik(m, fk_tcp(m, q));
        ASSERT_TRUE(s.valid[*k]) << name << " sample " << i;
        EXPECT_LT(max_joint_gap(s.joints[*k], q), kIkJointTol) << name << " sample " << i;
        const auto raw = ik_flange_raw(m.opw, fk_flange(m, q));
        const Joints a = paper_angles(m.opw, raw[*k]), b = paper_angles(m.opw, raw[*k + 4]);
        EXPECT_EQ(a[3], 0.0);
        EXPECT_NEAR(std::abs(std::remainder(b[3], 2 * kPi)), kPi, kExactTol);
        EXPECT_NEAR(b[4], -a[4], kExactTol);
        EXPECT_NEAR(std::remainder(b[5] - a[5] + kPi, 2 * kPi), 0.0, kExactTol);
      }
    }
    EXPECT_GT(checked, 4400) << name;
  }
}

// With θ4 ≠ 0 at θ5 = 0 (or ±1e-12) IK gives θ4 = 0 and θ6 ≡ θ4 + θ6, the same pose; the flip
// (θ4 = ±180°) is valid where joint 4's range holds ±180° (ABB ±200°, KUKA ±185°), not on the PUMA.
TEST(ReferenceWristSingularity, RoundTripFoldsTheta4IntoTheta6) {
  for (const char* name : kAllModels) {
    const RobotModel m = builtin(name);
    std::mt19937_64 rng(4600 + std::string_view(name).size());
    for (int i = 0; i < 1500; ++i) {
      for (double t5 : {0.0, 1e-12, -1e-12}) {
        const Joints q = sample(m, rng, std::nullopt, t5);
        const auto k = arm_index(m, q);
        if (!k) continue;
        const Pose tcp = fk_tcp(m, q);
        const IkSolutions s = ik(m, tcp);
        ASSERT_TRUE(s.valid[*k]) << name << " sample " << i;
        EXPECT_LT(max_pose_gap(fk_tcp(m, s.joints[*k]), tcp), kIkPoseTol)
            << name << " sample " << i;
        const Joints t = paper_angles(m.opw, q), a = paper_angles(m.opw, s.joints[*k]);
        for (int j = 0; j < 3; ++j)
          EXPECT_NEAR(std::remainder(a[j] - t[j], 2 * kPi), 0.0, kIkJointTol);
        EXPECT_EQ(a[3], 0.0);
        EXPECT_LT(std::abs(a[4]), kSingularSin);
        EXPECT_NEAR(std::remainder(a[5] - (t[3] + t[5]), 2 * kPi), 0.0, kIkJointTol) << name;
        EXPECT_TRUE(s.reachable[*k + 4]);
        EXPECT_EQ(s.valid[*k + 4], std::string_view(name) != "puma560") << name << " sample " << i;
      }
    }
  }
}

// Near, but not at, the singularity (θ5 = 1e-6 rad) the split is q's own: θ4 is kept (zeroing it
// would be an error of |θ4|, uniform over joint 4's range).
TEST(ReferenceWristSingularity, NearTheSingularityTheta4IsKept) {
  for (const char* name : kAllModels) {
    const RobotModel m = builtin(name);
    std::mt19937_64 rng(7700 + std::string_view(name).size());
    int checked = 0;
    double worst = 0.0;
    for (int i = 0; i < 1500; ++i) {
      const Joints q = sample(m, rng, std::nullopt, 1e-6);
      const auto k = arm_index(m, q);
      if (!k) continue;
      ++checked;
      const IkSolutions s = ik(m, fk_tcp(m, q));
      ASSERT_TRUE(s.valid[*k]) << name << " sample " << i;
      worst = std::max(worst, max_joint_gap(s.joints[*k], q));
    }
    EXPECT_LT(worst, kNearJointTol) << name;
    EXPECT_GT(checked, 1450) << name;
  }
}
