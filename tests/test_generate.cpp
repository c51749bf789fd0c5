// Generated cells (include/cellsched/generate.hpp): reproducible, every task reachable by both
// robots, layouts as documented, bad arguments rejected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include "cellsched/error.hpp"
#include "cellsched/generate.hpp"

namespace cellsched {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

int valid_count(const Robot& r, const Task& t) {
  const IkSolutions s = ik(r.model, task_in_base(r, t));
  int n = 0;
  for (bool v : s.valid) n += v;
  return n;
}

/// Angle between the TCP z axis and straight down.
double tilt_deg(const Task& t) {
  const Vec3 axis = t.pose().linear().col(2);
  return std::acos(std::clamp(-axis.z(), -1.0, 1.0)) / kDeg;
}

void expect_same_cell(const Cell& a, const Cell& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.robots.size(), b.robots.size());
  for (std::size_t i = 0; i < a.robots.size(); ++i) {
    EXPECT_EQ(a.robots[i].name, b.robots[i].name);
    EXPECT_EQ(a.robots[i].model.name, b.robots[i].model.name);
    EXPECT_TRUE(a.robots[i].base.matrix() == b.robots[i].base.matrix());
  }
  ASSERT_EQ(a.tasks.size(), b.tasks.size());
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    EXPECT_EQ(a.tasks[i].id, b.tasks[i].id);
    EXPECT_TRUE(a.tasks[i].xyz == b.tasks[i].xyz) << "task " << i;
    EXPECT_TRUE(a.tasks[i].rpy == b.tasks[i].rpy) << "task " << i;
    EXPECT_EQ(a.tasks[i].dwell, b.tasks[i].dwell);
  }
}

TEST(Generate, SameSeedGivesTheSameCell) {
  for (const std::string& layout : generate_layouts())
    expect_same_cell(generate_cell(40, 3, layout), generate_cell(40, 3, layout));
}

TEST(Generate, DifferentSeedsGiveDifferentTasks) {
  const Cell a = generate_cell(10, 1, "facing");
  const Cell b = generate_cell(10, 2, "facing");
  int same = 0;
  for (std::size_t i = 0; i < a.tasks.size(); ++i) same += a.tasks[i].xyz == b.tasks[i].xyz;
  EXPECT_EQ(same, 0);
}

TEST(Generate, SmallerCellIsAPrefixOfALargerOne) {
  // Tasks are drawn one after the other from one stream.
  const Cell small = generate_cell(5, 11, "side-by-side");
  const Cell large = generate_cell(20, 11, "side-by-side");
  for (std::size_t i = 0; i < small.tasks.size(); ++i) {
    EXPECT_TRUE(small.tasks[i].xyz == large.tasks[i].xyz);
    EXPECT_TRUE(small.tasks[i].rpy == large.tasks[i].rpy);
  }
}

TEST(Generate, KnownFirstTasksPinTheStream) {
  // Regression pin: the generator uses std::mt19937_64 (output fixed by the standard) with its own
  // integer mapping, so these values must be the same with every compiler and standard library.
  // A change here changes every generated benchmark cell.
  const Cell c = generate_cell(2, 1, "facing");
  const Cell again = generate_cell(2, 1, "facing");
  for (int i = 0; i < 2; ++i) {
    for (int a = 0; a < 3; ++a) {
      const double units = c.tasks[i].xyz[a] * 1e4;
      EXPECT_NEAR(units, std::round(units), 1e-9) << "positions lie on the 0.1 mm grid";
      const double hundredths = c.tasks[i].rpy[a] / kDeg * 100.0;
      EXPECT_NEAR(hundredths, std::round(hundredths), 1e-6) << "angles lie on the 0.01° grid";
    }
  }
  EXPECT_TRUE(c.tasks[0].xyz == again.tasks[0].xyz);
  EXPECT_EQ(c.tasks[0].xyz, Vec3(0.5593, -0.1698, 0.4085));
  EXPECT_EQ(c.tasks[0].rpy, Vec3(208.63, -1.21, -155.91) * kDeg);
  EXPECT_EQ(c.tasks[1].xyz, Vec3(0.4609, 0.2733, 0.346));
  EXPECT_EQ(c.tasks[1].rpy, Vec3(185.57, -18.35, -84.37) * kDeg);
}

TEST(Generate, EveryTaskIsReachableByBothRobots) {
  for (const std::string& layout : generate_layouts()) {
    for (std::uint64_t seed : {1u, 2u, 3u, 99u}) {
      const Cell c = generate_cell(150, seed, layout);
      ASSERT_EQ(c.robots.size(), 2u);
      for (const Task& t : c.tasks)
        for (const Robot& r : c.robots)
          EXPECT_GE(valid_count(r, t), 1)
              << layout << " seed " << seed << " task " << t.id << " robot " << r.name;
    }
  }
}

TEST(Generate, ToolsPointDownWithinTheTiltLimitAndYawVaries) {
  for (const std::string& layout : generate_layouts()) {
    const Cell c = generate_cell(300, 5, layout);
    double max_tilt = 0.0, min_yaw = 1e9, max_yaw = -1e9;
    for (const Task& t : c.tasks) {
      max_tilt = std::max(max_tilt, tilt_deg(t));
      min_yaw = std::min(min_yaw, t.rpy.z() / kDeg);
      max_yaw = std::max(max_yaw, t.rpy.z() / kDeg);
    }
    EXPECT_LE(max_tilt, kGenerateMaxTiltDeg + 1e-9) << layout;
    EXPECT_GT(max_tilt, 20.0) << layout << ": tilts should use most of the cone";
    EXPECT_LT(min_yaw, -150.0) << layout;
    EXPECT_GT(max_yaw, 150.0) << layout;
  }
}

TEST(Generate, FacingLayout) {
  const Cell c = generate_cell(12, 3, "facing");
  EXPECT_EQ(c.name, "generated-facing-N12-seed3");
  ASSERT_EQ(c.tasks.size(), 12u);
  for (const Robot& r : c.robots) EXPECT_EQ(r.model.name, "puma560");
  EXPECT_TRUE(c.robots[0].base.isApprox(Pose::Identity(), 1e-15));
  EXPECT_TRUE(c.robots[1].base.translation().isApprox(Vec3(1.2, 0, 0), 1e-15));
  // Robot 1 faces robot 0: its x axis points along −x.
  EXPECT_TRUE(c.robots[1].base.linear().col(0).isApprox(Vec3(-1, 0, 0), 1e-12));
  for (std::size_t i = 0; i < c.tasks.size(); ++i) {
    const Task& t = c.tasks[i];
    EXPECT_EQ(t.id, static_cast<int>(i) + 1);
    EXPECT_EQ(t.dwell, 0.0);
    EXPECT_GE(t.xyz.x(), 0.35);
    EXPECT_LE(t.xyz.x(), 0.85);
    EXPECT_GE(t.xyz.y(), -0.5);
    EXPECT_LE(t.xyz.y(), 0.5);
    EXPECT_GE(t.xyz.z(), 0.2);
    EXPECT_LE(t.xyz.z(), 0.7);
  }
  const Cell defaults;
  EXPECT_EQ(c.collision.penalty, defaults.collision.penalty);
  EXPECT_TRUE(c.collision.enabled);
}

TEST(Generate, SideBySideLayout) {
  const Cell c = generate_cell(30, 4, "side-by-side");
  EXPECT_EQ(c.name, "generated-side-by-side-N30-seed4");
  for (const Robot& r : c.robots) {
    EXPECT_EQ(r.model.name, "puma560");
    EXPECT_TRUE(r.base.linear().isApprox(Mat3::Identity(), 1e-15)) << "both face +x";
  }
  const Vec3 gap = c.robots[0].base.translation() - c.robots[1].base.translation();
  EXPECT_NEAR(gap.norm(), 1.0, 1e-15);
  EXPECT_NEAR(gap.y(), 1.0, 1e-15);
  for (const Task& t : c.tasks) EXPECT_GT(t.xyz.x(), 0.0) << "tasks lie in front of the robots";
}

TEST(Generate, MixedLayout) {
  const Cell c = generate_cell(30, 4, "mixed");
  EXPECT_EQ(c.robots[0].model.name, "abb_irb2400");
  EXPECT_EQ(c.robots[1].model.name, "kuka_kr6_r700");
  EXPECT_FALSE(c.robots[0].model.has_puma_labels);
}

TEST(Generate, BadArgumentsAreInputErrors) {
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  EXPECT_NE(message([] { generate_cell(1, 1, "facing"); }).find("[2, 1024], got 1"),
            std::string::npos);
  EXPECT_NE(message([] { generate_cell(-5, 1, "facing"); }).find("got -5"), std::string::npos);
  EXPECT_NE(message([] { generate_cell(1025, 1, "facing"); }).find("got 1025"), std::string::npos);
  const std::string layout = message([] { generate_cell(10, 1, "circle"); });
  EXPECT_NE(layout.find("unknown layout \"circle\""), std::string::npos) << layout;
  EXPECT_NE(layout.find("facing, side-by-side, mixed"), std::string::npos) << layout;
  EXPECT_NO_THROW(generate_cell(2, 0, "mixed"));
}

}  // namespace
}  // namespace cellsched
