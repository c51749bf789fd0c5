// Obstacles and the floor in cell configs (MODEL.md §3a, §8): STL reading (binary and ASCII), the
// canonical config's round trip, and one test per class of bad input, each naming the file and the
// JSON path; the `inspect` and `evaluate` commands on a cell with obstacles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/io/cell_json.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/timeline.hpp"
#include "cellsched/kinematics.hpp"
#include "cellsched/problem.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

using nlohmann::json;

/// A binary STL of the given triangles (9 floats each), with `count` in its header.
std::string binary_stl(const std::vector<float>& corners, std::uint32_t count) {
  std::string out(80, ' ');
  out.append(reinterpret_cast<const char*>(&count), 4);
  for (std::size_t t = 0; t + 9 <= corners.size(); t += 9) {
    float v[12] = {0, 0, 1};
    std::memcpy(v + 3, corners.data() + t, 9 * sizeof(float));
    out.append(reinterpret_cast<const char*>(v), sizeof v);
    out.append(2, '\0');
  }
  return out;
}

const std::vector<float> kTwoTriangles = {0, 0, 0, 0.1f, 0,    0, 0, 0.1f, 0,
                                          0, 0, 0, 0,    0.1f, 0, 0, 0,    0.1f};

class ObstacleConfigTest : public ::testing::Test {
 protected:
  /// The two-PUMA cell with one obstacle entry `o` (and the floor when given).
  std::string config_with(const json& o, const json& floor = nullptr) {
    json j = test::two_pumas_config("obstacles");
    j["obstacles"] = json::array({o});
    if (!floor.is_null()) j["floor"] = floor;
    return dir_.write("cell.json", j.dump(2));
  }
  /// The message of the InputError loading `path` throws (test failure if none).
  std::string error_of(const std::string& path) {
    try {
      io::load_cell(path);
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      return msg;
    }
    ADD_FAILURE() << "no InputError for " << path;
    return {};
  }
  std::string error_with(const json& o) { return error_of(config_with(o)); }
  test::TempDir dir_;
};

/// A box far above the cell: touches nothing.
json far_box() {
  return json::parse(
      R"({"name": "shelf", "pose": {"xyz": [0.6, 0, 2.5]}, "box": {"size": [1, 1, 0.1]}})");
}

TEST_F(ObstacleConfigTest, ReadsEveryShapeTheFloorAndRoundTrips) {
  dir_.write("part.stl", binary_stl(kTwoTriangles, 2));
  dir_.write("part_ascii.stl",
             "solid p\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
             "   vertex 0 1 0\n  endloop\n endfacet\nendsolid p\n");
  json j = test::two_pumas_config("obstacles");
  j["obstacles"] = json::parse(R"([
    {"name": "b", "pose": {"xyz": [0.6, 0, 2.5]}, "box": {"size": [0.2, 0.2, 0.2]}},
    {"name": "s", "pose": {"xyz": [0.6, 1.5, 2.5]}, "sphere": {"radius": 0.1}},
    {"name": "c", "pose": {"xyz": [0.6, -1.5, 2.5], "rpy_deg": [90, 0, 0]}, "capsule": {"radius": 0.1, "length": 0.3}},
    {"name": "y", "pose": {"xyz": [-1.5, 0, 2.5]}, "cylinder": {"radius": 0.1, "length": 0.3}},
    {"name": "m", "pose": {"xyz": [3, 0, 2.5]}, "mesh": {"file": "part.stl", "scale": 2}},
    {"name": "a", "pose": {"xyz": [3, 3, 2.5]}, "mesh": {"file": "part_ascii.stl", "scale": 0.001}, "tool_may_touch": true}
  ])");
  j["floor"] = {{"z", 0.05}};
  const std::string path = dir_.write("cell.json", j.dump(2));
  const Cell cell = io::load_cell(path);
  const Environment& env = cell.environment;
  ASSERT_EQ(env.obstacles.size(), 6u);
  EXPECT_TRUE(env.has_floor);
  EXPECT_EQ(env.floor_z, 0.05);
  EXPECT_EQ(env.count(), 7);
  EXPECT_EQ(env.name(6), "floor");
  EXPECT_EQ(env.obstacles[4].mesh->triangles().size(), 2u);
  EXPECT_NEAR(env.obstacles[4].mesh->max_corner().x(), 0.2, 1e-7);
  EXPECT_NEAR(env.obstacles[5].mesh->max_corner().y(), 0.001, 1e-9);
  EXPECT_TRUE(env.obstacles[5].tool_may_touch);
  // The canonical config reads back to the same cell.
  const json canonical = io::cell_to_json(cell);
  const std::string again = dir_.write("again.json", canonical.dump(2));
  EXPECT_EQ(io::cell_to_json(io::load_cell(again)), canonical);
}

TEST_F(ObstacleConfigTest, RefusesShapesThatAreUnknownDoubledMissingOrNotPositive) {
  json o = far_box();
  o["cone"] = {{"radius", 1}};
  EXPECT_CONTAINS(error_with(o), "/obstacles/0/cone: unknown key \"cone\"");
  o = far_box();
  o["sphere"] = {{"radius", 1}};
  EXPECT_CONTAINS(error_with(o), "/obstacles/0: give exactly one shape, got box and sphere");
  o = far_box();
  o.erase("box");
  EXPECT_CONTAINS(error_with(o), "/obstacles/0: missing a shape");
  o = far_box();
  o["box"]["size"][1] = 0;
  EXPECT_CONTAINS(error_with(o), "/obstacles/0/box/size/1: expected a positive number");
  o = far_box();
  o.erase("box");
  o["cylinder"] = {{"radius", -1}, {"length", 1}};
  EXPECT_CONTAINS(error_with(o), "/obstacles/0/cylinder/radius: expected a positive number");
}

TEST_F(ObstacleConfigTest, RefusesDuplicateNames) {
  json j = test::two_pumas_config("obstacles");
  j["obstacles"] = json::array({far_box(), far_box()});
  const std::string path = dir_.write("cell.json", j.dump(2));
  EXPECT_CONTAINS(error_of(path), "/obstacles/1/name: duplicate obstacle name \"shelf\"");
}

TEST_F(ObstacleConfigTest, RefusesBadStlFiles) {
  json o = far_box();
  o.erase("box");
  o["mesh"] = {{"file", "part.stl"}};
  const auto error_for = [&](const std::string& bytes) {
    dir_.write("part.stl", bytes);
    return error_with(o);
  };
  const std::string at = "/obstacles/0/mesh/file: STL file ";
  EXPECT_CONTAINS(error_with(o), at);  // missing
  EXPECT_CONTAINS(error_with(o), "cannot be opened");
  EXPECT_CONTAINS(error_for(""), "empty file");
  std::string cut = binary_stl(kTwoTriangles, 2);
  cut.resize(cut.size() - 10);
  EXPECT_CONTAINS(error_for(cut), "truncated: 2 triangles need 184 bytes");
  std::vector<float> nan = kTwoTriangles;
  nan[13] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_CONTAINS(error_for(binary_stl(nan, 2)), "triangle 1 has a vertex that is not a finite");
  EXPECT_CONTAINS(error_for(binary_stl({}, 1000001)), "1000001 triangles, at most 1000000");
  EXPECT_CONTAINS(error_for("solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1"),
                  "triangle 0: expected three numbers");
  EXPECT_CONTAINS(error_for("solid x\n vertex 0 0 0\n vertex 1 0 0\n vertex 0 nan 0\n"),
                  "triangle 0 has a vertex that is not a finite");
  EXPECT_CONTAINS(error_for("solid x\nendsolid x\n"), "no triangles");
}

TEST_F(ObstacleConfigTest, RefusesColumnsInObstaclesAndBlockedTasks) {
  json o = json::parse(
      R"({"name": "post", "pose": {"xyz": [0, 0, 0.3]}, "cylinder": {"radius": 0.05, "length": 0.4}})");
  EXPECT_CONTAINS(error_with(o),
                  "the base column of robot left is inside or touching obstacle post");
  // A sphere around task 1's point blocks every configuration of both robots there.
  o = json::parse(
      R"({"name": "ball", "pose": {"xyz": [0.6, 0, 0.4]}, "sphere": {"radius": 0.04}})");
  const std::string msg = error_with(o);
  EXPECT_CONTAINS(msg, "/tasks/0: task id 1: no robot can reach this task");
  EXPECT_CONTAINS(msg, "blocked by an obstacle (ball)");
  // The same ball as the workpiece the tool may touch is fine.
  o["tool_may_touch"] = true;
  EXPECT_NO_THROW(io::load_cell(config_with(o)));
}

TEST_F(ObstacleConfigTest, InspectShowsBlockedConfigurationsAndResultsCountObstacles) {
  // A small ball at the elbow of robot left's first configuration at task 1 blocks it there;
  // robot right still reaches the task.
  const Cell plain = io::load_cell(dir_.write("plain.json", test::two_pumas_config("p").dump()));
  const Problem before(plain);
  int k = 0;
  while (!before.robot(0).valid[k]) ++k;
  const Vec3 elbow =
      plain.robots[0].base * link_points(plain.robots[0].model, before.robot(0).joints[k])[3];
  json ball = {{"name", "ball"},
               {"pose", {{"xyz", {elbow.x(), elbow.y(), elbow.z()}}}},
               {"sphere", {{"radius", 0.02}}}};
  const std::string path = config_with(ball, {{"z", 0.0}});
  const Problem problem(io::load_cell(path));
  EXPECT_EQ(problem.robot(0).blocked_by[k], 0);
  EXPECT_FALSE(problem.robot(0).valid[k]);
  const test::CliResult inspect = test::run_cli("inspect " + test::shell_quote(path), dir_.path());
  EXPECT_EQ(inspect.exit_code, 0) << inspect.err;
  EXPECT_CONTAINS(inspect.out, "blocked by ball");
  const std::string out = (dir_ / "result.json").string();
  const test::CliResult solve =
      test::run_cli("solve " + test::shell_quote(path) +
                        " --generations 3 --population 10 --quiet --out " + test::shell_quote(out),
                    dir_.path());
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const json result = json::parse(test::read_file(out));
  ASSERT_TRUE(result.contains("obstacle_collisions"));
  ASSERT_TRUE(result.contains("contacts"));
  EXPECT_EQ(result["contacts"].size(), result["collisions"].get<std::size_t>() +
                                           result["obstacle_collisions"].get<std::size_t>());
  const test::CliResult eval = test::run_cli(
      "evaluate " + test::shell_quote(path) + " " + test::shell_quote(out), dir_.path());
  EXPECT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(json::parse(eval.out)["contacts"], result["contacts"]);
}

TEST_F(ObstacleConfigTest, ContactsNameTheObstacleAndAnInstantOfContact) {
  // A low wall across y = 0 under task 1 (z 0.25…0.36): robot left's tool passes through it on the
  // way between tasks 2 and 3 (y = ±0.25, z = 0.35).
  const std::string path = config_with(json::parse(
      R"({"name": "wall", "pose": {"xyz": [0.6, 0, 0.305]}, "box": {"size": [0.3, 0.02, 0.11]}})"));
  const Problem problem(io::load_cell(path));
  Schedule s;
  s.tours.resize(2);
  const auto visit = [&](int robot, int task) {
    int k = 0;
    while (!problem.robot(robot).valid[problem.robot(robot).node(task, k)]) ++k;
    s.tours[robot].visits.push_back({task, k, 0.0});
  };
  visit(0, 1);
  visit(0, 2);
  visit(1, 0);
  compute_times(problem, s);
  const Evaluation e = BatchEvaluator(problem).evaluate(s);
  ASSERT_GT(e.obstacle_collisions, 0);
  const json r = io::result_to_json(problem, s, e, io::ResultInfo{});
  ASSERT_EQ(r["contacts"].size(), static_cast<std::size_t>(e.collisions + e.obstacle_collisions));
  const std::vector<Timeline> tl = build_timelines(problem, s);
  for (const json& c : r["contacts"]) {
    if (c["obstacle"].is_null()) continue;
    EXPECT_EQ(c["obstacle"], "wall");
    EXPECT_EQ(c["robots"], json::array({"left"}));
    const TimelineInterval& iv = tl[0][c["intervals"][0].get<std::size_t>()];
    const double t = c["t_s"].get<double>();
    EXPECT_GE(t, iv.start);
    EXPECT_LE(t, iv.end);
    const auto p = world_link_points_at(problem, 0, iv, t);
    EXPECT_LT(problem.cell().environment.arm_gap(0, p, problem.cell().robots[0].model.link_radius),
              1e-3);
  }
}

TEST_F(ObstacleConfigTest, BadObstacleIsExitCode2WithOneMessage) {
  json o = far_box();
  o["box"]["size"] = {1, 1};
  const test::CliResult r =
      test::run_cli("inspect " + test::shell_quote(config_with(o)), dir_.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_CONTAINS(r.err, "/obstacles/0/box/size: expected 3 edge lengths, got 2");
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace cellsched
