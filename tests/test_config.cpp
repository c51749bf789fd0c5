// Cell config loading (MODEL.md §1, §2, §8): defaults, units, the shipped configs, and one test per
// class of bad input, each checking that the message names the file and the JSON path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/cell.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/kinematics.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTol = 1e-12;

/// Two facing PUMAs and three tasks both reach.
json good_config() { return test::two_pumas_config("test-cell"); }

class ConfigTest : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    return dir_.write(name, text);
  }

  /// Message of the InputError load_cell throws for this text; fails the test if none.
  std::string error_of_text(const std::string& text, const std::string& name = "bad.json") {
    const std::string path = write(name, text);
    try {
      load_cell_checked(path);
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << "message does not name the file: " << msg;
      return msg;
    }
    ADD_FAILURE() << "no InputError for:\n" << text;
    return {};
  }

  /// good_config() changed by `edit`, written and loaded; returns the error message.
  std::string error_of(const std::function<void(json&)>& edit) {
    json j = good_config();
    edit(j);
    return error_of_text(j.dump(2));
  }

  static void load_cell_checked(const std::string& path) { (void)io::load_cell(path); }

  test::TempDir dir_{"cellsched-config"};
};

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << (msg)

// ---------------------------------------------------------------------------------------------
// Good configs

TEST_F(ConfigTest, DefaultsAreApplied) {
  const std::string path = write("minimal_cell.json", R"({
    "robots": [{"model": "puma560"}, {"model": "kuka_kr6_r700", "base": {"xyz": [1.0, 0, 0]}}],
    "tasks": [{"xyz": [0.55, 0.1, 0.3]}, {"xyz": [0.6, -0.1, 0.35]}]
  })");
  const Cell cell = io::load_cell(path);
  EXPECT_EQ(cell.name, "minimal_cell");
  ASSERT_EQ(cell.robots.size(), 2u);
  EXPECT_EQ(cell.robots[0].name, "robot1");
  EXPECT_EQ(cell.robots[1].name, "robot2");
  ASSERT_EQ(cell.tasks.size(), 2u);
  EXPECT_EQ(cell.tasks[0].id, 1);
  EXPECT_EQ(cell.tasks[1].id, 2);
  for (const Task& t : cell.tasks) {
    EXPECT_NEAR(t.rpy.x(), std::numbers::pi, kTol);
    EXPECT_EQ(t.rpy.y(), 0.0);
    EXPECT_EQ(t.rpy.z(), 0.0);
    EXPECT_EQ(t.dwell, 0.0);
  }
  const RobotModel puma = *builtin_model("puma560");
  const Robot& r = cell.robots[0];
  EXPECT_EQ(r.model.name, "puma560");
  EXPECT_TRUE(r.model.has_puma_labels);
  EXPECT_TRUE(r.base.isApprox(Pose::Identity()));
  EXPECT_TRUE(r.model.tool.isApprox(default_tool()));
  EXPECT_NEAR(r.model.tool.translation().z(), 0.10, kTol);
  const std::array<double, kLinks> radii{0.10, 0.08, 0.07, 0.05, 0.03};
  EXPECT_EQ(r.model.link_radius, radii);
  EXPECT_EQ(r.model.joint_speed, puma.joint_speed);
  EXPECT_EQ(r.model.joint_min, puma.joint_min);
  EXPECT_EQ(r.model.joint_max, puma.joint_max);
  for (double q : r.home) EXPECT_EQ(q, 0.0);
  EXPECT_NEAR(cell.robots[1].base.translation().x(), 1.0, kTol);

  const CollisionOptions c;
  EXPECT_EQ(cell.collision.enabled, c.enabled);
  EXPECT_EQ(cell.collision.penalty, 5.0);
  EXPECT_EQ(cell.collision.clearance, 0.0);
  const ga::SearchSettings s = io::load_config(path).search;
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.preset, ga::Preset::paper);
  EXPECT_EQ(s.ga.population, 150);
  EXPECT_EQ(s.stopping.generations, 400);
  EXPECT_EQ(s.ga.crossover_rate, 0.75);
  EXPECT_EQ(s.ga.mutation_rate, 0.004);
  EXPECT_EQ(s.ga.seeding_fraction, 0.1);
  EXPECT_EQ(s.islands, 1);
  EXPECT_EQ(s.topology, ga::Topology::ring);
  EXPECT_EQ(s.threads, 0);
}

TEST_F(ConfigTest, OverridesAreConvertedToRadiansAndMetres) {
  json j = good_config();
  j["robots"][1]["joint_speed_deg_s"] = {90, 80, 120, 300, 290, 320};
  j["robots"][1]["joint_limits_deg"] = {{-170, 170}, {-50, 230},  {-230, 50},
                                        {-120, 180}, {-110, 110}, {-270, 270}};
  j["robots"][1]["tool"] = {{"xyz", {0, 0, 0.12}}, {"rpy_deg", {0, 0, 90}}};
  j["robots"][1]["link_radius_m"] = {0.2, 0.1, 0.09, 0.06, 0.04};
  j["robots"][1]["home_deg"] = {10, 20, -30, 0, 45, 0};
  j["tasks"][0]["dwell_s"] = 0.5;
  j["tasks"][0]["rpy_deg"] = {170, 5, 30};
  j["collision"] = {{"enabled", false}, {"penalty", 2.5}, {"clearance_m", 0.02}};
  j["search"] = {{"seed", 42},
                 {"population", 60},
                 {"generations", 10},
                 {"crossover_rate", 0.9},
                 {"mutation_rate", 0.01},
                 {"seeding_fraction", 0.2},
                 {"islands", 4},
                 {"migration_interval", 5},
                 {"migrants", 3},
                 {"topology", "fully_connected"},
                 {"threads", 2},
                 {"time_limit_s", 1.5},
                 {"target", 3.0},
                 {"stall_generations", 50},
                 {"preset", "paper"}};
  const io::Config config = io::parse_config(j, "inline.json");
  const Cell& cell = config.cell;
  EXPECT_EQ(cell.name, "test-cell");
  const Robot& r = cell.robots[1];
  EXPECT_NEAR(r.model.joint_speed[0], 90 * kDeg, kTol);
  EXPECT_NEAR(r.model.joint_speed[5], 320 * kDeg, kTol);
  EXPECT_NEAR(r.model.joint_min[1], -50 * kDeg, kTol);
  EXPECT_NEAR(r.model.joint_max[5], 270 * kDeg, kTol);
  EXPECT_NEAR(r.model.tool.translation().z(), 0.12, kTol);
  EXPECT_TRUE(r.model.tool.linear().isApprox(rotation_from_rpy(0, 0, std::numbers::pi / 2)));
  EXPECT_EQ(r.model.link_radius[0], 0.2);
  EXPECT_NEAR(r.home[2], -30 * kDeg, kTol);
  EXPECT_TRUE(r.base.linear().isApprox(rotation_from_rpy(0, 0, std::numbers::pi)));
  EXPECT_NEAR(r.base.translation().x(), 1.2, kTol);
  EXPECT_EQ(cell.tasks[0].dwell, 0.5);
  EXPECT_NEAR(cell.tasks[0].rpy.x(), 170 * kDeg, kTol);
  EXPECT_NEAR(cell.tasks[0].rpy.z(), 30 * kDeg, kTol);
  EXPECT_FALSE(cell.collision.enabled);
  EXPECT_EQ(cell.collision.penalty, 2.5);
  EXPECT_EQ(cell.collision.clearance, 0.02);
  const ga::SearchSettings& s = config.search;
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.ga.population, 60);
  EXPECT_EQ(s.stopping.generations, 10);
  EXPECT_EQ(s.ga.crossover_rate, 0.9);
  EXPECT_EQ(s.ga.mutation_rate, 0.01);
  EXPECT_EQ(s.ga.seeding_fraction, 0.2);
  EXPECT_EQ(s.islands, 4);
  EXPECT_EQ(s.migration_interval, 5);
  EXPECT_EQ(s.migrants, 3);
  EXPECT_EQ(s.topology, ga::Topology::fully_connected);
  EXPECT_EQ(s.threads, 2);
  EXPECT_EQ(s.stopping.time_limit_s, 1.5);
  EXPECT_EQ(s.stopping.target, 3.0);
  EXPECT_EQ(s.stopping.stall_generations, 50);
  EXPECT_EQ(s.preset, ga::Preset::paper);
}

TEST_F(ConfigTest, OpwRobotMatchesTheBuiltInPuma) {
  json j = good_config();
  j["robots"][0] = json::parse(R"({
    "name": "custom",
    "opw": {"a1": 0, "a2": 0.0203, "b": -0.15005, "c1": 0.67183, "c2": 0.4318, "c3": 0.4318,
            "c4": 0, "offsets_deg": [0, -90, 90, 0, 0, 0], "sign_corrections": [1, -1, -1, 1, -1, 1]},
    "joint_limits_deg": [[-160, 160], [-45, 225], [-225, 45], [-110, 170], [-100, 100], [-266, 266]],
    "joint_speed_deg_s": [110, 87, 138, 306, 292, 329]
  })");
  const Cell cell = io::parse_cell(j, "opw.json");
  const RobotModel& m = cell.robots[0].model;
  const RobotModel puma = *builtin_model("puma560");
  EXPECT_FALSE(m.has_puma_labels);
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_NEAR(m.opw.offsets[i], puma.opw.offsets[i], kTol);
    EXPECT_EQ(m.opw.sign_corrections[i], puma.opw.sign_corrections[i]);
    EXPECT_NEAR(m.joint_min[i], puma.joint_min[i], kTol);
    EXPECT_NEAR(m.joint_max[i], puma.joint_max[i], kTol);
    EXPECT_NEAR(m.joint_speed[i], puma.joint_speed[i], kTol);
  }
  const Joints q{0.1, -0.4, 0.3, 0.2, 0.5, -0.6};
  EXPECT_TRUE(fk_tcp(m, q).isApprox(fk_tcp(puma, q), 1e-12));
}

TEST_F(ConfigTest, EveryShippedConfigLoads) {
  const fs::path dir = fs::path(CELLSCHED_SOURCE_DIR) / "configs";
  int loaded = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    Cell cell;
    ASSERT_NO_THROW(cell = io::load_cell(entry.path().string()));
    EXPECT_GE(cell.robots.size(), static_cast<std::size_t>(kMinRobots));
    EXPECT_LE(cell.robots.size(), static_cast<std::size_t>(kMaxRobots));
    EXPECT_GE(cell.tasks.size(), 2u);
    ++loaded;
  }
  EXPECT_GE(loaded, 3);
}

TEST_F(ConfigTest, FacingPumasTasksAreReachableByBothRobots) {
  const Cell cell =
      io::load_cell((fs::path(CELLSCHED_SOURCE_DIR) / "configs" / "facing_pumas.json").string());
  EXPECT_NEAR(cell.robots[1].base.translation().x(), 1.2, kTol);
  for (const Task& t : cell.tasks) {
    for (const Robot& r : cell.robots) {
      const IkSolutions s = ik(r.model, task_in_base(r, t));
      int n = 0;
      for (bool v : s.valid) n += v ? 1 : 0;
      EXPECT_GT(n, 0) << "task " << t.id << " robot " << r.name;
    }
  }
}

/// Robots of the cell that reach task t in some valid configuration, by name.
std::set<std::string> reached_by(const Cell& cell, const Task& t) {
  std::set<std::string> out;
  for (const Robot& r : cell.robots) {
    const IkSolutions s = ik(r.model, task_in_base(r, t));
    for (bool v : s.valid)
      if (v) out.insert(r.name);
  }
  return out;
}

TEST_F(ConfigTest, Line4WeldingSharesTasksBetweenNeighboursAndHasWelderOnlyTasks) {
  const Cell cell =
      io::load_cell((fs::path(CELLSCHED_SOURCE_DIR) / "configs" / "line4_welding.json").string());
  ASSERT_EQ(cell.robots.size(), 4u);
  int welder_only = 0;
  for (const Task& t : cell.tasks) {
    const std::set<std::string> reach = reached_by(cell, t);
    EXPECT_EQ(reach.size(), 2u) << "task " << t.id << ": between two neighbours";
    if (t.allowed == 0xFF) continue;
    ++welder_only;
    for (int b = 0; b < 4; ++b) {
      if (!t.allows(b)) continue;
      EXPECT_EQ(cell.robots[b].name.rfind("welder", 0), 0u) << "task " << t.id;
      EXPECT_TRUE(reach.count(cell.robots[b].name)) << "task " << t.id;
    }
  }
  EXPECT_GE(welder_only, 4);
}

TEST_F(ConfigTest, Ring3HasSharedMiddleTasksAndTasksInFrontOfEachArm) {
  const Cell cell =
      io::load_cell((fs::path(CELLSCHED_SOURCE_DIR) / "configs" / "ring3.json").string());
  ASSERT_EQ(cell.robots.size(), 3u);
  std::map<std::string, int> own;
  int shared = 0;
  for (const Task& t : cell.tasks) {
    const std::set<std::string> reach = reached_by(cell, t);
    ASSERT_FALSE(reach.empty()) << "task " << t.id;
    if (reach.size() == 1) ++own[*reach.begin()];
    shared += reach.size() >= 2;
  }
  EXPECT_GE(shared, 4);
  for (const Robot& r : cell.robots) EXPECT_GE(own[r.name], 1) << r.name;
}

// ---------------------------------------------------------------------------------------------
// Files and syntax

TEST_F(ConfigTest, MissingFile) {
  const std::string path = (dir_ / "does_not_exist.json").string();
  try {
    (void)io::load_cell(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(std::string(e.what()), path);
    EXPECT_HAS(std::string(e.what()), "cannot read");
  }
}

TEST_F(ConfigTest, DirectoryInsteadOfFile) {
  fs::create_directories(dir_ / "a_dir.json");
  const std::string path = (dir_ / "a_dir.json").string();
  try {
    (void)io::load_cell(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(std::string(e.what()), path);
    EXPECT_HAS(std::string(e.what()), "directory");
  }
}

TEST_F(ConfigTest, SyntaxErrorNamesLineAndColumn) {
  const std::string msg =
      error_of_text("{\n  \"robots\": [\n    {\"model\": \"puma560\",,}\n  ]\n}\n");
  EXPECT_HAS(msg, "line 3");
  EXPECT_HAS(msg, "column");
  EXPECT_HAS(msg, "syntax error");
}

TEST_F(ConfigTest, EmptyFile) { EXPECT_HAS(error_of_text(""), "syntax error"); }

TEST_F(ConfigTest, NumberOverflow) {
  json j = good_config();
  std::string text = j.dump();
  const std::string from = "0.35";
  text.replace(text.find(from), from.size(), "1e999");
  EXPECT_HAS(error_of_text(text), "1e999");
}

TEST_F(ConfigTest, DuplicateKey) {
  const std::string msg =
      error_of_text(R"({"robots": [{"model": "puma560", "model": "puma560"}]})");
  EXPECT_HAS(msg, "/robots/0/model");
  EXPECT_HAS(msg, "duplicate key");
}

TEST_F(ConfigTest, RootMustBeAnObject) {
  EXPECT_HAS(error_of_text("[1, 2]"), "expected an object, got an array");
}

// ---------------------------------------------------------------------------------------------
// Keys, types, lengths

TEST_F(ConfigTest, UnknownKeysAnywhere) {
  std::string msg = error_of([](json& j) { j["robot"] = 1; });
  EXPECT_HAS(msg, ": /robot: unknown key");
  msg = error_of([](json& j) { j["robots"][1]["speed"] = 1; });
  EXPECT_HAS(msg, "/robots/1/speed: unknown key");
  msg = error_of([](json& j) { j["robots"][0]["base"] = {{"yxz", {0, 0, 0}}}; });
  EXPECT_HAS(msg, "/robots/0/base/yxz");
  msg = error_of([](json& j) { j["robots"][0]["tool"] = {{"rpy", {0, 0, 0}}}; });
  EXPECT_HAS(msg, "/robots/0/tool/rpy");
  msg = error_of([](json& j) { j["tasks"][1]["dwell"] = 1; });
  EXPECT_HAS(msg, "/tasks/1/dwell");
  EXPECT_HAS(msg, "task id 2");
  msg = error_of([](json& j) { j["collision"] = {{"enable", true}}; });
  EXPECT_HAS(msg, "/collision/enable");
  msg = error_of([](json& j) { j["search"] = {{"populaton", 10}}; });
  EXPECT_HAS(msg, "/search/populaton");
  msg = error_of([](json& j) {
    j["robots"][0] = json::parse(R"({"opw": {"a1": 0, "a2": 0, "b": 0, "c1": 0.5, "c2": 0.4,
        "c3": 0.4, "c4": 0.1, "d": 1}, "joint_limits_deg": [[-1,1],[-1,1],[-1,1],[-1,1],[-1,1],[-1,1]],
        "joint_speed_deg_s": [1,1,1,1,1,1]})");
  });
  EXPECT_HAS(msg, "/robots/0/opw/d");
}

TEST_F(ConfigTest, WrongTypes) {
  EXPECT_HAS(error_of([](json& j) { j["robots"][0]["name"] = 5; }),
             "/robots/0/name: expected a string, got a number");
  EXPECT_HAS(error_of([](json& j) { j["robots"] = "two"; }), "/robots: expected an array");
  EXPECT_HAS(error_of([](json& j) { j["tasks"][0]["xyz"][1] = "0.2"; }),
             "/tasks/0/xyz/1: task id 1: expected a number, got a string");
  EXPECT_HAS(error_of([](json& j) { j["tasks"][2] = 7; }), "/tasks/2: expected an object");
  EXPECT_HAS(error_of([](json& j) {
               j["collision"] = {{"enabled", 1}};
             }),
             "/collision/enabled: expected true or false");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"population", 10.5}};
             }),
             "/search/population: expected an integer");
  EXPECT_HAS(error_of([](json& j) { j["tasks"][1]["id"] = 2.5; }),
             "/tasks/1/id: expected an integer");
  EXPECT_HAS(error_of([](json& j) { j["tasks"][1]["id"] = "2"; }),
             "/tasks/1/id: expected an integer");
  EXPECT_HAS(error_of([](json& j) { j["name"] = nullptr; }), "/name: expected a string, got null");
}

TEST_F(ConfigTest, WrongLengths) {
  EXPECT_HAS(error_of([](json& j) {
               j["tasks"][2]["xyz"] = {0.6, 0.1};
             }),
             "/tasks/2/xyz: task id 3: expected 3 numbers, got 2");
  EXPECT_HAS(error_of([](json& j) {
               j["tasks"][0]["rpy_deg"] = {180, 0, 0, 0};
             }),
             "/tasks/0/rpy_deg: task id 1: expected 3 numbers, got 4");
  EXPECT_HAS(error_of([](json& j) {
               j["robots"][0]["home_deg"] = {0, 0, 0};
             }),
             "/robots/0/home_deg: expected 6 numbers, got 3");
  EXPECT_HAS(error_of([](json& j) { j["robots"][1]["joint_speed_deg_s"] = {1, 2, 3, 4, 5, 6, 7}; }),
             "/robots/1/joint_speed_deg_s: expected 6 numbers, got 7");
  EXPECT_HAS(error_of([](json& j) {
               j["robots"][1]["link_radius_m"] = {0.1, 0.1};
             }),
             "/robots/1/link_radius_m: expected 5 numbers, got 2");
  EXPECT_HAS(error_of([](json& j) {
               j["robots"][0]["joint_limits_deg"] = {{-1, 1}};
             }),
             "/robots/0/joint_limits_deg: expected 6 [min, max] pairs, got 1");
  EXPECT_HAS(
      error_of([](json& j) {
        j["robots"][0]["joint_limits_deg"] = {{-9, 9}, {-9, 9}, {-9}, {-9, 9}, {-9, 9}, {-9, 9}};
      }),
      "/robots/0/joint_limits_deg/2: expected 2 numbers, got 1");
  EXPECT_HAS(error_of([](json& j) {
               j["robots"][0]["tool"] = {{"xyz", {0, 0.1}}};
             }),
             "/robots/0/tool/xyz: expected 3 numbers, got 2");
  EXPECT_HAS(error_of([](json& j) {
               j["robots"][0]["base"] = {{"xyz", 0}};
             }),
             "/robots/0/base/xyz: expected an array of 3 numbers, got a number");
}

TEST_F(ConfigTest, NonFiniteNumbers) {
  json j = good_config();
  j["tasks"][1]["xyz"][2] = std::numeric_limits<double>::quiet_NaN();
  try {
    (void)io::parse_cell(j, "nan.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_HAS(msg, "nan.json: /tasks/1/xyz/2: task id 2: expected a finite number");
  }
  j = good_config();
  j["robots"][0]["joint_speed_deg_s"] = {1, 1, std::numeric_limits<double>::infinity(), 1, 1, 1};
  try {
    (void)io::parse_cell(j, "inf.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(std::string(e.what()), "inf.json: /robots/0/joint_speed_deg_s/2: expected a finite");
  }
}

TEST_F(ConfigTest, MissingRequiredKeys) {
  EXPECT_HAS(error_of([](json& j) { j.erase("robots"); }), ": /: missing \"robots\"");
  EXPECT_HAS(error_of([](json& j) { j.erase("tasks"); }), ": /: missing \"tasks\"");
  EXPECT_HAS(error_of([](json& j) { j["tasks"][1].erase("xyz"); }),
             "/tasks/1: task id 2: missing \"xyz\"");
  EXPECT_HAS(error_of([](json& j) { j["robots"][1].erase("model"); }),
             "/robots/1: missing \"model\"");
}

// ---------------------------------------------------------------------------------------------
// Values

TEST_F(ConfigTest, RobotCountMustBeTwoToEight) {
  EXPECT_HAS(error_of([](json& j) {
               for (int i = 2; i < 9; ++i) j["robots"].push_back(j["robots"][0]);
             }),
             "/robots: expected 2 to 8 robots, got 9");
  EXPECT_HAS(error_of([](json& j) { j["robots"].erase(1); }),
             "/robots: expected 2 to 8 robots, got 1");
}

TEST_F(ConfigTest, DuplicateRobotNames) {
  EXPECT_HAS(error_of([](json& j) { j["robots"][1]["name"] = "left"; }),
             "/robots/1/name: duplicate robot name \"left\"");
}

TEST_F(ConfigTest, DuplicateTaskIds) {
  const std::string msg = error_of([](json& j) { j["tasks"][2]["id"] = 1; });
  EXPECT_HAS(msg, "/tasks/2/id: task id 1: duplicate task id (also /tasks/0)");
  // A default id (2 for the second task) collides with an explicit one.
  EXPECT_HAS(error_of([](json& j) {
               j["tasks"][1].erase("id");
               j["tasks"][2]["id"] = 2;
             }),
             "/tasks/2/id: task id 2: duplicate");
}

TEST_F(ConfigTest, FewerThanTwoTasks) {
  EXPECT_HAS(error_of([](json& j) { j["tasks"] = json::array({j["tasks"][0]}); }),
             "/tasks: expected at least 2 tasks, got 1");
  EXPECT_HAS(error_of([](json& j) { j["tasks"] = json::array(); }),
             "/tasks: expected at least 2 tasks, got 0");
}

TEST_F(ConfigTest, TooManyTasksRejectedEarly) {
  json j = good_config();
  json tasks = json::array();
  for (int i = 0; i < 5000; ++i) tasks.push_back({{"xyz", {0.6, 0.0, 0.4}}, {"bogus", i}});
  j["tasks"] = tasks;
  try {
    (void)io::parse_cell(j, "huge.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    // The count is checked before any task is read, so the bogus keys are not what it reports.
    EXPECT_HAS(std::string(e.what()),
               "huge.json: /tasks: too many tasks: 5000 (at most 1024: the move-time tables");
  }
}

TEST_F(ConfigTest, UnknownModelListsKnownOnes) {
  const std::string msg = error_of([](json& j) { j["robots"][1]["model"] = "puma600"; });
  EXPECT_HAS(msg, "/robots/1/model: unknown model \"puma600\"");
  EXPECT_HAS(msg, "puma560");
  EXPECT_HAS(msg, "abb_irb2400");
  EXPECT_HAS(msg, "kuka_kr6_r700");
}

TEST_F(ConfigTest, ModelAndOpwTogether) {
  EXPECT_HAS(error_of([](json& j) { j["robots"][0]["opw"] = json::object(); }),
             "/robots/0: give either \"model\" or \"opw\"");
}

TEST_F(ConfigTest, OpwNeedsLimitsAndSpeeds) {
  const auto opw = json::parse(R"({"a1": 0, "a2": 0.02, "b": -0.15, "c1": 0.67, "c2": 0.43,
                                   "c3": 0.43, "c4": 0})");
  EXPECT_HAS(error_of([&](json& j) {
               j["robots"][0] = {{"opw", opw}};
             }),
             "/robots/0: a robot given by \"opw\" needs \"joint_limits_deg\"");
  EXPECT_HAS(error_of([&](json& j) {
               j["robots"][0] = {
                   {"opw", opw},
                   {"joint_limits_deg", {{-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}}}};
             }),
             "needs \"joint_speed_deg_s\"");
  EXPECT_HAS(error_of([&](json& j) {
               json bad = opw;
               bad.erase("c2");
               j["robots"][0] = {
                   {"opw", bad},
                   {"joint_limits_deg", {{-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}}},
                   {"joint_speed_deg_s", {1, 1, 1, 1, 1, 1}}};
             }),
             "/robots/0/opw: missing \"c2\"");
  EXPECT_HAS(error_of([&](json& j) {
               json bad = opw;
               bad["sign_corrections"] = {1, 1, 0.5, 1, 1, 1};
               j["robots"][0] = {
                   {"opw", bad},
                   {"joint_limits_deg", {{-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}}},
                   {"joint_speed_deg_s", {1, 1, 1, 1, 1, 1}}};
             }),
             "/robots/0/opw/sign_corrections/2: a sign correction must be 1 or -1");
}

TEST_F(ConfigTest, NonPositiveSpeeds) {
  EXPECT_HAS(error_of([](json& j) { j["robots"][0]["joint_speed_deg_s"] = {1, 1, 0, 1, 1, 1}; }),
             "/robots/0/joint_speed_deg_s/2: joint speeds must be positive, got 0");
  EXPECT_HAS(error_of([](json& j) { j["robots"][1]["joint_speed_deg_s"] = {1, 1, 1, 1, 1, -5}; }),
             "/robots/1/joint_speed_deg_s/5: joint speeds must be positive, got -5");
}

TEST_F(ConfigTest, InvertedLimits) {
  EXPECT_HAS(error_of([](json& j) {
               j["robots"][1]["joint_limits_deg"] = {{-160, 160}, {-45, 225},  {-225, 45},
                                                     {170, -110}, {-100, 100}, {-266, 266}};
             }),
             "/robots/1/joint_limits_deg/3: inverted joint limits: min 170 > max -110");
}

TEST_F(ConfigTest, HomeOutsideLimits) {
  EXPECT_HAS(error_of([](json& j) { j["robots"][0]["home_deg"] = {0, 0, 0, 0, 120, 0}; }),
             "/robots/0/home_deg/4: home joint 5 at 120 deg is outside its limits [-100, 100]");
}

TEST_F(ConfigTest, NegativeDwell) {
  EXPECT_HAS(error_of([](json& j) { j["tasks"][1]["dwell_s"] = -0.1; }),
             "/tasks/1/dwell_s: task id 2: dwell time must be ≥ 0, got -0.1");
}

TEST_F(ConfigTest, NonPositiveRadius) {
  EXPECT_HAS(error_of([](json& j) {
               j["robots"][0]["link_radius_m"] = {0.1, 0.1, 0.1, 0.1, 0};
             }),
             "/robots/0/link_radius_m/4: link radii must be positive, got 0");
}

TEST_F(ConfigTest, CollisionAndSearchRanges) {
  EXPECT_HAS(error_of([](json& j) { j["collision"] = {{"penalty", -1}}; }), "/collision/penalty");
  EXPECT_HAS(error_of([](json& j) {
               j["collision"] = {{"clearance_m", -0.01}};
             }),
             "/collision/clearance_m");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"population", 1}};
             }),
             "/search/population: expected an integer in [2,");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"crossover_rate", 1.5}};
             }),
             "/search/crossover_rate: expected a number in [0, 1], got 1.5");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"mutation_rate", -0.1}};
             }),
             "/search/mutation_rate");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"seeding_fraction", 2}};
             }),
             "/search/seeding_fraction");
  EXPECT_HAS(error_of([](json& j) { j["search"] = {{"islands", 0}}; }), "/search/islands");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"migration_interval", 0}};
             }),
             "/search/migration_interval");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"population", 10}, {"migrants", 11}, {"islands", 2}};
             }),
             "/search/migrants: 11 exceed the population of an island (10)");
  // Without migration the migrants count is not bounded by the population.
  EXPECT_NO_THROW(io::parse_config(
      [] {
        json j = good_config();
        j["search"] = {{"population", 10}, {"migrants", 11}, {"topology", "none"}, {"islands", 2}};
        return j;
      }(),
      "no-migration.json"));
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"preset", "fast"}};
             }),
             "/search/preset: unknown preset \"fast\" (known: paper, memetic)");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"island_presets", {"paper", "greedy"}}};
             }),
             "/search/island_presets/1: unknown preset \"greedy\"");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"topology", "star"}};
             }),
             "/search/topology: unknown topology \"star\"");
  EXPECT_HAS(error_of([](json& j) { j["search"] = {{"threads", -1}}; }), "/search/threads");
  EXPECT_HAS(error_of([](json& j) { j["search"] = {{"seed", -3}}; }), "/search/seed");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"time_limit_s", -1}};
             }),
             "/search/time_limit_s");
  EXPECT_HAS(error_of([](json& j) { j["search"] = {{"target", -1}}; }), "/search/target");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"stall_generations", -1}};
             }),
             "/search/stall_generations");
  EXPECT_HAS(error_of([](json& j) { j["search"] = {{"generations", -1}}; }), "/search/generations");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"island_presets", json::array()}};
             }),
             "/search/island_presets: expected at least one preset name");
  EXPECT_HAS(error_of([](json& j) {
               j["search"] = {{"island_presets", {"paper", 3}}};
             }),
             "/search/island_presets/1: expected a string");
}

TEST_F(ConfigTest, MemeticPresetSetsItsDefaultsAndGivenFieldsWin) {
  json j = good_config();
  j["search"] = {
      {"population", 40}, {"preset", "memetic"}, {"island_presets", {"paper", "memetic"}}};
  const ga::SearchSettings s = io::parse_config(j, "memetic.json").search;
  EXPECT_EQ(s.preset, ga::Preset::memetic);
  EXPECT_EQ(s.ga.population, 40) << "given in the config";
  EXPECT_EQ(s.stopping.generations, 150) << "the memetic default";
  EXPECT_EQ(s.ga.crossover_rate, 1.0);
  EXPECT_EQ(s.island_presets, (std::vector<ga::Preset>{ga::Preset::paper, ga::Preset::memetic}));
}

TEST_F(ConfigTest, TaskNoRobotCanReach) {
  const std::string msg = error_of([](json& j) { j["tasks"][1]["xyz"] = {3.0, 3.0, 0.5}; });
  EXPECT_HAS(msg, "/tasks/1: task id 2: no robot can reach this task in any configuration");
  EXPECT_HAS(msg, "robot left: out of reach");
  EXPECT_HAS(msg, "robot right: out of reach");
}

TEST_F(ConfigTest, TaskBlockedByJointLimitsOnly) {
  // In reach of both arms, but limits pinned near zero forbid every solution.
  const std::string msg = error_of([](json& j) {
    const json tight = {{-1, 1}, {-1, 1}, {-1, 1}, {-1, 1}, {-1, 1}, {-1, 1}};
    j["robots"][0]["joint_limits_deg"] = tight;
    j["robots"][1]["joint_limits_deg"] = tight;
  });
  EXPECT_HAS(msg, "/tasks/0: task id 1: no robot can reach");
  EXPECT_HAS(msg, "every solution violates the joint limits");
}

TEST_F(ConfigTest, TaskReachableByOneRobotIsAccepted) {
  json j = good_config();
  j["tasks"][2]["xyz"] = {-0.3, 0.2, 0.4};  // behind the left arm, 1.5 m from the right one
  const Cell cell = io::parse_cell(j, "one.json");
  const IkSolutions right = ik(cell.robots[1].model, task_in_base(cell.robots[1], cell.tasks[2]));
  for (bool v : right.valid) EXPECT_FALSE(v);
}

/// Keys the loader accepts at `edit`'s spot, read from its "unknown key" message.
std::set<std::string> allowed_keys(const std::string& msg) {
  const std::string open = "(allowed: ";
  const auto a = msg.find(open);
  const auto b = msg.find(')', a);
  std::set<std::string> keys;
  if (a == std::string::npos || b == std::string::npos) return keys;
  std::stringstream list(msg.substr(a + open.size(), b - a - open.size()));
  for (std::string k; std::getline(list, k, ',');) keys.insert(k.substr(k.find_first_not_of(' ')));
  return keys;
}

std::set<std::string> schema_keys(const json& properties) {
  std::set<std::string> keys;
  for (const auto& [k, _] : properties.items()) keys.insert(k);
  return keys;
}

TEST_F(ConfigTest, SchemaListsExactlyTheKeysTheLoaderAccepts) {
  std::ifstream in(fs::path(CELLSCHED_SOURCE_DIR) / "configs" / "schema" / "cell.schema.json");
  const json schema = json::parse(in);
  EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(schema["properties"]["robots"]["minItems"], kMinRobots);
  EXPECT_EQ(schema["properties"]["robots"]["maxItems"], kMaxRobots);
  const json& defs = schema["$defs"];
  const json opw_robot = {
      {"opw", {{"zzz", 1}}},
      {"joint_limits_deg", {{-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}, {-9, 9}}},
      {"joint_speed_deg_s", {1, 1, 1, 1, 1, 1}}};
  struct Section {
    const char* name;
    const json& schema_object;
    std::function<void(json&)> add_unknown;
  };
  const std::vector<Section> sections = {
      {"root", schema, [](json& j) { j["zzz"] = 1; }},
      {"robot", defs["robot"], [](json& j) { j["robots"][0]["zzz"] = 1; }},
      {"pose", defs["pose"],
       [](json& j) {
         j["robots"][0]["base"] = {{"zzz", 1}};
       }},
      {"opw", defs["opw"], [&](json& j) { j["robots"][0] = opw_robot; }},
      {"task", defs["task"], [](json& j) { j["tasks"][0]["zzz"] = 1; }},
      {"collision", schema["properties"]["collision"],
       [](json& j) {
         j["collision"] = {{"zzz", 1}};
       }},
      {"search", schema["properties"]["search"],
       [](json& j) {
         j["search"] = {{"zzz", 1}};
       }},
  };
  for (const Section& sec : sections) {
    SCOPED_TRACE(sec.name);
    EXPECT_EQ(sec.schema_object["additionalProperties"], false);
    const std::string msg = error_of(sec.add_unknown);
    EXPECT_HAS(msg, "unknown key \"zzz\"");
    EXPECT_EQ(allowed_keys(msg), schema_keys(sec.schema_object["properties"]));
  }
}

TEST_F(ConfigTest, PointerEscapesSpecialKeys) {
  EXPECT_HAS(error_of([](json& j) { j["a/b~c"] = 1; }), "/a~1b~0c: unknown key");
}

}  // namespace
}  // namespace cellsched
