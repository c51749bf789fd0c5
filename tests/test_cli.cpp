// End-to-end tests of the cellsched binary: JSON shape of fk / ik / inspect, exit codes and the
// rule that bad input leaves stdout empty.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace cellsched {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kTol = 1e-9;

using test::CliResult;

class CliTest : public ::testing::Test {
 protected:
  /// Runs `cellsched ARGS` (a shell fragment), capturing stdout, stderr and the exit code.
  CliResult run(const std::string& args) { return test::run_cli(args, dir_.path()); }

  /// Runs and parses stdout as JSON, expecting exit code 0.
  json run_json(const std::string& args) {
    const CliResult r = run(args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    try {
      return json::parse(r.out);
    } catch (const json::exception& e) {
      ADD_FAILURE() << "stdout is not JSON for " << args << ": " << e.what() << "\n" << r.out;
      return {};
    }
  }

  std::string write(const std::string& name, const std::string& text) {
    return dir_.write(name, text);
  }

  static std::string config(const std::string& name) { return test::config_path(name); }

  /// Expects exit code 2, nothing on stdout and every `parts` on stderr.
  void expect_input_error(const std::string& args, std::initializer_list<std::string> parts) {
    const CliResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args << " wrote to stdout:\n" << r.out;
    for (const std::string& p : parts) EXPECT_NE(r.err.find(p), std::string::npos) << r.err;
  }

  test::TempDir dir_{"cellsched-cli"};
};

void expect_pose_shape(const json& pose) {
  ASSERT_TRUE(pose.contains("xyz"));
  ASSERT_TRUE(pose.contains("rotation"));
  ASSERT_EQ(pose["xyz"].size(), 3u);
  ASSERT_EQ(pose["rotation"].size(), 3u);
  for (const json& row : pose["rotation"]) ASSERT_EQ(row.size(), 3u);
}

TEST_F(CliTest, Version) {
  const CliResult r = run("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("cellsched"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(CELLSCHED_VERSION), std::string::npos) << r.out;
}

TEST_F(CliTest, HelpOnEachCommand) {
  for (const char* cmd : {"", "fk ", "ik ", "inspect "}) {
    const CliResult r = run(std::string(cmd) + "--help");
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd << r.out;
  }
}

TEST_F(CliTest, FkPumaAtZeroJoints) {
  const json j = run_json("fk --model puma560 --joints-deg 0 0 0 0 0 0");
  expect_pose_shape(j["flange"]);
  expect_pose_shape(j["tcp"]);
  const json& f = j["flange"]["xyz"];
  // Corke's PUMA 560 (with its 26.45 in pedestal) at qz: a2 + a3 forward, −d3 sideways, d1 + d4 up.
  EXPECT_NEAR(f[0].get<double>(), 0.4521, kTol);
  EXPECT_NEAR(f[1].get<double>(), -0.15005, kTol);
  EXPECT_NEAR(f[2].get<double>(), 1.10363, kTol);
  // Default tool: 0.10 m along the flange z axis, which points up here.
  EXPECT_NEAR(j["tcp"]["xyz"][2].get<double>(), 1.20363, kTol);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(j["flange"]["rotation"][r][c].get<double>(), r == c ? 1.0 : 0.0, kTol);
  ASSERT_EQ(j["points"].size(), 6u);
  for (const json& p : j["points"]) EXPECT_EQ(p.size(), 3u);
  EXPECT_NEAR(j["points"][0][2].get<double>(), 0.0, kTol);
  EXPECT_NEAR(j["points"][5][2].get<double>(), 1.20363, kTol);
}

TEST_F(CliTest, FkToolOverride) {
  const json j = run_json("fk --model puma560 --joints-deg 0 0 0 0 0 0 --tool-xyz 0 0 0.25");
  EXPECT_NEAR(j["tcp"]["xyz"][2].get<double>(), 1.10363 + 0.25, kTol);
  EXPECT_NEAR(j["flange"]["xyz"][2].get<double>(), 1.10363, kTol);
}

TEST_F(CliTest, IkShapeAndRoundTripThroughFk) {
  const json j = run_json("ik --model puma560 --xyz 0.5 -0.15 0.5 --rpy-deg 180 0 0");
  ASSERT_EQ(j["solutions"].size(), 8u);
  const char* labels[] = {"run", "rdn", "ldn", "lun", "ruf", "rdf", "ldf", "luf"};
  int valid = 0;
  for (int k = 0; k < 8; ++k) {
    const json& s = j["solutions"][k];
    EXPECT_EQ(s["config"].get<int>(), k);
    EXPECT_EQ(s["label"].get<std::string>(), labels[k]);
    ASSERT_TRUE(s["valid"].is_boolean());
    if (!s["valid"].get<bool>()) {
      EXPECT_TRUE(s["joints_deg"].is_null());
      continue;
    }
    ++valid;
    ASSERT_EQ(s["joints_deg"].size(), 6u);
    std::ostringstream fk_args;
    fk_args << "fk --model puma560 --joints-deg";
    for (const json& x : s["joints_deg"]) fk_args << ' ' << x.dump();
    const json fk = run_json(fk_args.str());
    EXPECT_NEAR(fk["tcp"]["xyz"][0].get<double>(), 0.5, 1e-9) << "config " << k;
    EXPECT_NEAR(fk["tcp"]["xyz"][1].get<double>(), -0.15, 1e-9) << "config " << k;
    EXPECT_NEAR(fk["tcp"]["xyz"][2].get<double>(), 0.5, 1e-9) << "config " << k;
    EXPECT_NEAR(fk["tcp"]["rotation"][2][2].get<double>(), -1.0, 1e-9) << "config " << k;
  }
  EXPECT_GE(valid, 1);
}

TEST_F(CliTest, IkUnlabelledModelAndOutOfReach) {
  const json j = run_json("ik --model abb_irb2400 --xyz 5 0 0 --rpy-deg 180 0 0");
  ASSERT_EQ(j["solutions"].size(), 8u);
  for (const json& s : j["solutions"]) {
    EXPECT_TRUE(s["label"].is_null());
    EXPECT_FALSE(s["valid"].get<bool>());
    EXPECT_TRUE(s["joints_deg"].is_null());
  }
}

TEST_F(CliTest, InspectJson) {
  const json j = run_json("inspect --json '" + config("facing_pumas.json") + "'");
  ASSERT_EQ(j["robots"].size(), 2u);
  ASSERT_GE(j["tasks"].size(), 2u);
  for (const json& t : j["tasks"]) {
    ASSERT_EQ(t["robots"].size(), 2u);
    EXPECT_EQ(t["xyz"].size(), 3u);
    for (const json& r : t["robots"]) {
      EXPECT_FALSE(r["valid_configs"].empty()) << "task " << t["id"] << " robot " << r["robot"];
      for (const json& c : r["valid_configs"]) {
        EXPECT_GE(c["config"].get<int>(), 0);
        EXPECT_LT(c["config"].get<int>(), 8);
        EXPECT_TRUE(c["label"].is_string());
        EXPECT_EQ(c["joints_deg"].size(), 6u);
      }
    }
  }
  for (const json& r : j["robots"])
    EXPECT_EQ(r["tasks_reachable"].get<std::size_t>(), j["tasks"].size());
  EXPECT_TRUE(j["warnings"].is_array());
  EXPECT_TRUE(j["warnings"].empty());
}

TEST_F(CliTest, InspectWarnsAboutTasksOnlyOneRobotReaches) {
  const json j = run_json("inspect --json '" + config("mixed_cell.json") + "'");
  ASSERT_FALSE(j["warnings"].empty());
  bool kuka_only = false;
  for (const json& w : j["warnings"])
    kuka_only = kuka_only || w.get<std::string>().find("kuka only") != std::string::npos;
  EXPECT_TRUE(kuka_only) << j["warnings"].dump();
  for (const json& t : j["tasks"]) EXPECT_GE(t["reachable_by"].size(), 1u);
}

TEST_F(CliTest, InspectNamesAllowedRobotsAndWhyTheOthersCannot) {
  // Task 1 allows left only; task 2 is out of left's reach and outside stiff's joint
  // limits (joint 1 held within ±1°); task 3 is out of stiff's reach.
  const std::string cfg = write("three.json", R"({"robots": [
    {"name": "left", "model": "puma560"},
    {"name": "right", "model": "puma560", "base": {"xyz": [1.2, 0, 0], "rpy_deg": [0, 0, 180]}},
    {"name": "stiff", "model": "puma560", "base": {"xyz": [0.6, -0.9, 0], "rpy_deg": [0, 0, 90]},
     "joint_limits_deg": [[-1, 1], [-45, 225], [-225, 45], [-110, 170], [-100, 100], [-266, 266]]}],
    "tasks": [{"xyz": [0.4, 0.3, 0.4], "robots": ["left"]}, {"xyz": [0.9, -0.3, 0.4]},
              {"xyz": [0.6, 0.3, 0.4]}]})");
  const json j = run_json("inspect --json '" + cfg + "'");
  ASSERT_EQ(j["tasks"].size(), 3u);
  const auto cannot = [&](int task, int robot) {
    return j["tasks"][task]["robots"][robot]["cannot"];
  };
  EXPECT_EQ(j["tasks"][0]["allowed_robots"], json({"left"}));
  EXPECT_EQ(j["tasks"][1]["allowed_robots"], json({"left", "right", "stiff"}));
  EXPECT_TRUE(cannot(0, 0).is_null());
  EXPECT_EQ(cannot(0, 1), "not_allowed");
  EXPECT_EQ(cannot(0, 2), "not_allowed");
  EXPECT_FALSE(j["tasks"][0]["robots"][1]["allowed"].get<bool>());
  EXPECT_TRUE(j["tasks"][0]["robots"][1]["valid_configs"].empty())
      << "a robot not allowed has none";
  EXPECT_EQ(cannot(1, 0), "out_of_reach");
  EXPECT_TRUE(cannot(1, 1).is_null());
  EXPECT_EQ(cannot(1, 2), "joint_limits");
  EXPECT_EQ(cannot(2, 2), "out_of_reach");
  EXPECT_EQ(j["tasks"][0]["reachable_by"], json({"left"}));
  EXPECT_EQ(j["robots"][1]["tasks_reachable"], 2) << "task 1 does not count for right";
  EXPECT_EQ(j["warnings"], json({"task 2 is reachable by robot right only"}))
      << "no warning for a task that allows one robot";
  const CliResult r = run("inspect '" + cfg + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* part :
       {"robots left\n", "right  none (not allowed: tasks[].robots does not name it)",
        "left   none (out of reach)", "stiff  none (every solution violates the joint limits)"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
}

TEST_F(CliTest, InspectTable) {
  const CliResult r = run("inspect '" + config("facing_pumas.json") + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* part : {"robots", "task 1", "summary", "warnings", "left", "right", "run"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
}

TEST_F(CliTest, BadConfigExitsTwoWithEmptyStdout) {
  const std::string bad = write("bad_cell.json", R"({
    "robots": [{"model": "puma560"}, {"model": "puma560", "base": {"xyz": [1.2, 0, 0]}}],
    "tasks": [{"xyz": [0.6, 0, 0.4]}, {"xyz": [0.6, 0]}]
  })");
  expect_input_error("inspect '" + bad + "'",
                     {bad, "/tasks/1/xyz", "task id 2", "expected 3 numbers, got 2"});
  expect_input_error("inspect --json '" + bad + "'", {bad, "/tasks/1/xyz"});
  const std::string missing = (dir_ / "nope.json").string();
  expect_input_error("inspect '" + missing + "'", {missing});
  const std::string syntax = write("syntax.json", "{\"robots\": [\n}");
  expect_input_error("inspect '" + syntax + "'", {syntax, "line 2"});
}

TEST_F(CliTest, BadArgumentsExitTwoWithEmptyStdout) {
  expect_input_error("fk --model nope --joints-deg 0 0 0 0 0 0", {"unknown model", "puma560"});
  expect_input_error("fk --model puma560 --joints-deg 0 0 0", {"joints-deg"});
  expect_input_error("fk --model puma560", {"joints-deg"});
  expect_input_error("fk --model puma560 --joints-deg 0 0 nan 0 0 0", {"--joints-deg", "finite"});
  expect_input_error("ik --model puma560 --xyz 0.5 0 0.5", {"rpy-deg"});
  expect_input_error("", {});
  expect_input_error("frobnicate", {});
  expect_input_error("inspect", {"config"});
}

}  // namespace
}  // namespace cellsched
