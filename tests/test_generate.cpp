// Generated cells (include/cellsched/generate.hpp): reproducible, every task reachable by both
// robots (two-robot layouts) or by a robot allowed to do it (line and ring, M = 2…8), layouts as
// documented, bad arguments rejected.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include "cellsched/error.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/cell_json.hpp"
#include "cellsched/io/config.hpp"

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

/// The layouts of exactly two robots.
const std::vector<std::string> kTwoRobotLayouts = {"facing", "side-by-side", "mixed"};

TEST(Generate, EveryTaskIsReachableByBothRobots) {
  for (const std::string& layout : kTwoRobotLayouts) {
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
  EXPECT_NE(layout.find("facing, side-by-side, mixed, line, ring"), std::string::npos) << layout;
  EXPECT_NO_THROW(generate_cell(2, 0, "mixed"));
  const auto spec_error = [&](const GenerateSpec& spec) {
    return message([&] { generate_cell(10, 1, spec); });
  };
  EXPECT_NE(spec_error({"line", 1, 0.0}).find("--robots must be in [2, 8], got 1"),
            std::string::npos);
  EXPECT_NE(spec_error({"ring", 9, 0.0}).find("got 9"), std::string::npos);
  EXPECT_NE(spec_error({"facing", 3, 0.0}).find("layout \"facing\" has two robots"),
            std::string::npos);
  for (double share : {-0.1, 1.5, std::nan("")})
    EXPECT_NE(spec_error({"line", 3, share}).find("--eligibility must be a share in [0, 1]"),
              std::string::npos)
        << share;
}

// ---- M robots: line and ring --------------------------------------------------------------------

/// The canonical config of a generated cell, as `generate` writes it.
std::string config_text(int n, std::uint64_t seed, const GenerateSpec& spec) {
  return io::cell_to_json(generate_cell(n, seed, spec)).dump(2);
}

/// Some valid configuration of a robot the task allows.
bool reachable_by_an_allowed_robot(const Cell& c, const Task& t) {
  for (std::size_t b = 0; b < c.robots.size(); ++b)
    if (t.allows(static_cast<int>(b)) && valid_count(c.robots[b], t) > 0) return true;
  return false;
}

TEST(GenerateMRobots, SameSeedSameBytesAndTheConfigLoadsBackToThem) {
  for (const char* layout : {"line", "ring"}) {
    for (int m = kMinRobots; m <= kMaxRobots; ++m) {
      for (double share : {0.0, 0.5}) {
        SCOPED_TRACE(std::string(layout) + " M=" + std::to_string(m) + " share " +
                     std::to_string(share));
        const GenerateSpec spec{layout, m, share};
        const std::string text = config_text(16, 5, spec);
        EXPECT_EQ(text, config_text(16, 5, spec));
        EXPECT_NE(text, config_text(16, 6, spec));
        // Loads (bases apart, every task reachable by an allowed robot) and reads back exactly.
        const Cell back = io::parse_cell_text(text, "generated.json");
        EXPECT_EQ(io::cell_to_json(back).dump(2), text);
        const Cell c = generate_cell(16, 5, spec);
        ASSERT_EQ(back.robots.size(), static_cast<std::size_t>(m));
        for (int b = 0; b < m; ++b)
          EXPECT_TRUE(back.robots[b].base.matrix() == c.robots[b].base.matrix()) << "robot " << b;
      }
    }
  }
}

TEST(GenerateMRobots, EveryTaskIsReachableByAnAllowedRobot) {
  for (const char* layout : {"line", "ring"}) {
    for (int m = kMinRobots; m <= kMaxRobots; ++m) {
      for (double share : {0.0, 0.3, 1.0}) {
        const Cell c = generate_cell(60, 11, GenerateSpec{layout, m, share});
        ASSERT_EQ(c.robots.size(), static_cast<std::size_t>(m));
        EXPECT_EQ(c.name, std::string("generated-") + layout + "-M" + std::to_string(m) +
                              "-N60-seed11" +
                              (share == 0.0   ? ""
                               : share == 1.0 ? "-eligibility1"
                                              : "-eligibility0.3"));
        for (const Task& t : c.tasks)
          EXPECT_TRUE(reachable_by_an_allowed_robot(c, t))
              << layout << " M=" << m << " task " << t.id;
      }
    }
  }
}

TEST(GenerateMRobots, LineTasksLieBetweenNeighboursBothReach) {
  for (int m = kMinRobots; m <= kMaxRobots; ++m) {
    const Cell c = generate_cell(40, 2, GenerateSpec{"line", m, 0.0});
    for (int b = 0; b < m; ++b) {
      EXPECT_NEAR(c.robots[b].base.translation().x(), (b - (m - 1) / 2.0) * 1.0, 1e-12);
      EXPECT_TRUE(c.robots[b].base.linear().col(0).isApprox(Vec3(0, 1, 0), 1e-12)) << "faces +y";
    }
    for (const Task& t : c.tasks) {
      bool neighbours = false;
      for (int b = 0; b + 1 < m; ++b)
        neighbours =
            neighbours || (valid_count(c.robots[b], t) > 0 && valid_count(c.robots[b + 1], t) > 0);
      EXPECT_TRUE(neighbours) << "M=" << m << " task " << t.id;
    }
  }
}

TEST(GenerateMRobots, RingArmsFaceTheCentreWithTasksInFrontAndShared) {
  for (int m = kMinRobots; m <= kMaxRobots; ++m) {
    const Cell c = generate_cell(80, 4, GenerateSpec{"ring", m, 0.0});
    for (const Robot& r : c.robots) {
      const Vec3 in = -r.base.translation().normalized();
      EXPECT_TRUE(r.base.linear().col(0).isApprox(in, 1e-3)) << r.name << " faces the centre";
    }
    int shared = 0;
    for (const Task& t : c.tasks) {
      int reached = 0;
      for (const Robot& r : c.robots) reached += valid_count(r, t) > 0;
      shared += reached >= 2;
    }
    EXPECT_GE(shared, 20) << "M=" << m << ": about half the tasks lie in the shared middle";
  }
}

TEST(GenerateMRobots, KnownFirstTasksPinTheStream) {
  // Regression pin, as for the two-robot layouts: a change here changes every generated M cell.
  const Cell line = generate_cell(2, 1, GenerateSpec{"line", 3, 0.0});
  EXPECT_EQ(line.tasks[0].xyz, Vec3(-0.4864, 0.5021, 0.2355));
  EXPECT_EQ(line.tasks[1].xyz, Vec3(0.5548, 0.2692, 0.4971));
  EXPECT_EQ(line.tasks[1].rpy, Vec3(180.74, 22.52, 138.33) * kDeg);
  const Cell ring = generate_cell(2, 1, GenerateSpec{"ring", 5, 0.0});
  EXPECT_EQ(ring.tasks[0].xyz, Vec3(-0.1294, 0.3074, 0.2355));
  EXPECT_EQ(ring.tasks[1].xyz, Vec3(0.3753, 0.0053, 0.3532));
  EXPECT_EQ(ring.tasks[1].rpy, Vec3(172.19, -10.81, 45.67) * kDeg);
  EXPECT_EQ(ring.robots[1].base.translation(), Vec3(-0.2208, -0.6796, 0));
}

TEST(GenerateMRobots, EligibilityMakesAShareRobotSpecificAndMovesNoTask) {
  const Cell plain = generate_cell(20, 9, GenerateSpec{"line", 4, 0.0});
  const Cell specific = generate_cell(20, 9, GenerateSpec{"line", 4, 0.25});
  ASSERT_EQ(plain.tasks.size(), specific.tasks.size());
  int restricted = 0;
  for (std::size_t i = 0; i < plain.tasks.size(); ++i) {
    EXPECT_TRUE(plain.tasks[i].xyz == specific.tasks[i].xyz);
    EXPECT_TRUE(plain.tasks[i].rpy == specific.tasks[i].rpy);
    EXPECT_EQ(plain.tasks[i].allowed, 0xFF);
    const int allowed = std::popcount(static_cast<unsigned>(specific.tasks[i].allowed));
    if (allowed == 8) continue;
    EXPECT_EQ(allowed, 1) << "task " << i;
    ++restricted;
  }
  EXPECT_EQ(restricted, 5) << "round(0.25 · 20)";
  const std::string text = io::cell_to_json(specific).dump();
  EXPECT_NE(text.find("\"robots\":[\"arm"), std::string::npos) << "tasks[].robots is written";
}

TEST(GenerateObstacles, TableAndPostsLeaveEveryTaskReachableAndRoundTrip) {
  for (const char* layout : {"facing", "side-by-side", "ring"}) {
    GenerateSpec spec{layout, std::string(layout) == "ring" ? 4 : 2, 0.0, 6};
    const Cell plain = generate_cell(12, 5, GenerateSpec{spec.layout, spec.robots, 0.0, 0});
    const Cell cell = generate_cell(12, 5, spec);
    ASSERT_FALSE(cell.environment.obstacles.empty()) << layout;
    EXPECT_EQ(cell.environment.obstacles[0].name, "table");
    EXPECT_LE(cell.environment.obstacles.size(), 6u);
    EXPECT_NE(cell.name.find("-obstacles6"), std::string::npos);
    // Robots and tasks are those of K = 0 (own stream), and the config reader accepts the cell:
    // every task reachable past the obstacles, no base column in one.
    const std::string text = io::cell_to_json(cell).dump(2);
    const nlohmann::json plain_json = io::cell_to_json(plain);
    const nlohmann::json cell_json = nlohmann::json::parse(text);
    EXPECT_EQ(plain_json["tasks"], cell_json["tasks"]);
    EXPECT_EQ(plain_json["robots"], cell_json["robots"]);
    const Cell back = io::parse_cell_text(text, "generated.json");
    EXPECT_EQ(io::cell_to_json(back).dump(2), text) << layout;
    EXPECT_EQ(io::cell_to_json(generate_cell(12, 5, spec)).dump(2), text);
  }
  EXPECT_THROW(generate_cell(5, 1, GenerateSpec{"facing", 2, 0.0, 65}), InputError);
}

}  // namespace
}  // namespace cellsched
