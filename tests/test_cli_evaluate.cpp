// End-to-end: `cellsched generate` and `cellsched evaluate` run as a user would run them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/result.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using test::read_file;
using test::write_file;

class CliTest : public ::testing::Test {
 protected:
  fs::path file(const std::string& name) const { return dir_ / name; }

  /// Runs `cellsched ARGS` with stdout and stderr captured.
  test::CliResult cli(const std::string& args) const { return test::run_cli(args, dir_.path()); }

  /// A generated facing cell written to config.json.
  std::string make_config(int points, int seed) const {
    const std::string path = file("config.json").string();
    const test::CliResult r = cli("generate --points " + std::to_string(points) + " --seed " +
                                  std::to_string(seed) + " --out '" + path + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty());
    return path;
  }

  /// A hand-built schedule: robot 'left' the first half of the tasks, 'right' the rest, each in
  /// its first valid configuration, task + config only.
  static json hand_schedule(const Problem& p) {
    json robots = json::array({{{"tour", json::array()}}, {{"tour", json::array()}}});
    for (int task = 0; task < p.n_tasks(); ++task) {
      const int b = task < p.n_tasks() / 2 ? 0 : 1;
      const RobotTables& t = p.robot(b);
      robots[b]["tour"].push_back(
          {{"task", p.cell().tasks[task].id}, {"config", t.resolve[t.node(task, 0)]}});
    }
    return {{"robots", robots}};
  }

  test::TempDir dir_{"cellsched-cli"};
};

TEST_F(CliTest, GenerateIsReproducibleAndLoads) {
  const test::CliResult a = cli("generate --points 10 --seed 4");
  const test::CliResult b = cli("generate --points 10 --seed 4 --layout facing");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, cli("generate --points 10 --seed 5").out);
  const std::string path = make_config(10, 4);
  EXPECT_EQ(read_file(path), a.out) << "--out writes what stdout shows";
  const Cell cell = io::load_cell(path);
  EXPECT_EQ(cell.name, "generated-facing-N10-seed4");
  EXPECT_EQ(cell.tasks.size(), 10u);
  for (const char* layout : {"side-by-side", "mixed"}) {
    const test::CliResult r = cli(std::string("generate --points 5 --seed 1 --layout ") + layout);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(json::parse(r.out)["tasks"].size(), 5u);
  }
}

TEST_F(CliTest, GenerateRejectsBadArguments) {
  for (const char* args : {"generate --points 1 --seed 1", "generate --points 5000 --seed 1",
                           "generate --points 5 --seed 1 --layout circle", "generate --points 5"}) {
    const test::CliResult r = cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  EXPECT_CONTAINS(cli("generate --points 1 --seed 1").err, "[2, 1024], got 1");
  EXPECT_CONTAINS(cli("generate --points 5 --seed 1 --layout circle").err, "unknown layout");
  for (const char* args :
       {"generate --points 5 --seed 1 --robots 3",
        "generate --points 5 --seed 1 --layout line "
        "--robots 9",
        "generate --points 5 --seed 1 --layout ring --robots 3 --eligibility 1.5"}) {
    const test::CliResult r = cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  EXPECT_CONTAINS(cli("generate --points 5 --seed 1 --robots 3").err,
                  "layout \"facing\" has two robots, got --robots 3");
  EXPECT_CONTAINS(cli("generate --points 5 --seed 1 --layout line --robots 9").err,
                  "--robots must be in [2, 8], got 9");
}

TEST_F(CliTest, GenerateMRobotsWithRobotSpecificTasks) {
  const std::string args =
      "generate --points 12 --seed 3 --layout line --robots 4 --eligibility 0.5";
  const test::CliResult a = cli(args);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, cli(args).out) << "the same seed gives the same bytes";
  const std::string path = file("line4.json").string();
  write_file(path, a.out);
  const Cell cell = io::load_cell(path);
  EXPECT_EQ(cell.robots.size(), 4u);
  EXPECT_EQ(cell.name, "generated-line-M4-N12-seed3-eligibility0.5");
  int specific = 0;
  const json config = json::parse(a.out);
  for (const json& t : config["tasks"]) specific += t.contains("robots");
  EXPECT_EQ(specific, 6);
}

TEST_F(CliTest, EvaluateRecomputesEveryDerivedField) {
  const std::string config = make_config(10, 7);
  const Problem problem(io::load_cell(config));
  const json schedule = hand_schedule(problem);
  write_file(file("schedule.json"), schedule.dump(2));

  const test::CliResult r =
      cli("evaluate '" + config + "' '" + file("schedule.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json result = json::parse(r.out);
  EXPECT_EQ(result["format"], "cellsched.result/1");
  EXPECT_EQ(result["status"], "completed");
  EXPECT_EQ(result["search"]["solver"], "evaluate");

  // The same numbers as the library gives in this process.
  const Schedule s = io::read_schedule(problem, schedule, "schedule.json");
  const BatchEvaluator evaluator(problem);
  const Evaluation e = evaluator.evaluate(s);
  EXPECT_EQ(result["cycle_time_s"].get<double>(), s.cycle_time());
  EXPECT_EQ(result["collisions"].get<int>(), e.collisions);
  EXPECT_EQ(result["unreachable"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(result["objective"].get<double>(),
                   std::exp(problem.cell().collision.penalty * e.collisions) * s.cycle_time());
  ASSERT_EQ(result["robots"].size(), 2u);
  EXPECT_EQ(result["robots"][0]["name"], "left");
  EXPECT_EQ(result["robots"][0]["tour"].size(), 5u);
  EXPECT_EQ(result["robots"][1]["tour"][0]["task"], 6);
  EXPECT_EQ(result["robots"][1]["tour"][0]["arrive_s"].get<double>(), 0.0);
  EXPECT_GT(result["robots"][1]["tour"][1]["arrive_s"].get<double>(), 0.0);
  EXPECT_TRUE(result["robots"][0]["tour"][0]["label"].is_string());
  EXPECT_EQ(result["robots"][0]["tour"][0]["joints_deg"].size(), 6u);

  // A result is itself a valid schedule: evaluating it again changes nothing.
  const fs::path out = file("result.json");
  const test::CliResult again = cli("evaluate '" + config + "' '" + file("schedule.json").string() +
                                    "' --out '" + out.string() + "'");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(again.out.empty());
  EXPECT_EQ(read_file(out), r.out);
  const test::CliResult twice = cli("evaluate '" + config + "' '" + out.string() + "'");
  ASSERT_EQ(twice.exit_code, 0) << twice.err;
  EXPECT_EQ(twice.out, r.out);
}

TEST_F(CliTest, EvaluateRejectsATaskVisitedTwice) {
  const std::string config = make_config(10, 7);
  const Problem problem(io::load_cell(config));
  json schedule = hand_schedule(problem);
  schedule["robots"][1]["tour"].push_back(schedule["robots"][1]["tour"][2]);
  write_file(file("twice.json"), schedule.dump(2));
  const fs::path out = file("result.json");
  const test::CliResult r = cli("evaluate '" + config + "' '" + file("twice.json").string() +
                                "' --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_CONTAINS(r.err,
                  "twice.json: /robots/1/tour/5/task: robot 'right', visit 5: task 8 is visited "
                  "twice (first by robot 'right' at visit 2)");
  EXPECT_FALSE(fs::exists(out)) << "nothing is written on error";
  const test::CliResult to_stdout =
      cli("evaluate '" + config + "' '" + file("twice.json").string() + "'");
  EXPECT_EQ(to_stdout.exit_code, 2);
  EXPECT_TRUE(to_stdout.out.empty());
}

TEST_F(CliTest, EvaluateReportsBadFiles) {
  const std::string config = make_config(6, 2);
  write_file(file("broken.json"), "{\"robots\": [\n  {\"tour\": [}\n]}");
  const test::CliResult syntax =
      cli("evaluate '" + config + "' '" + file("broken.json").string() + "'");
  EXPECT_EQ(syntax.exit_code, 2);
  EXPECT_TRUE(syntax.out.empty());
  EXPECT_CONTAINS(syntax.err, "broken.json: line 2, column");

  const test::CliResult missing =
      cli("evaluate '" + config + "' '" + file("nope.json").string() + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_CONTAINS(missing.err, "nope.json: cannot read the file");

  const Problem problem(io::load_cell(config));
  write_file(file("schedule.json"), hand_schedule(problem).dump());
  const std::string bad_out = file("no-such-dir/result.json").string();
  const test::CliResult unwritable = cli(
      "evaluate '" + config + "' '" + file("schedule.json").string() + "' --out '" + bad_out + "'");
  EXPECT_EQ(unwritable.exit_code, 2);
  EXPECT_TRUE(unwritable.out.empty());
  EXPECT_CONTAINS(unwritable.err, bad_out + ": cannot write the file");
}

}  // namespace
}  // namespace cellsched
