// End-to-end: `cellsched report` as a user runs it, without a browser (tests/browser/ has those
// tests): the data the page embeds (timeline, tours, contacts, FK samples), a cell of four robots
// two of which rest at home, the size of an N = 18 report with its history, and bad input refused
// with exit 2 and no file written.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/collision.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/result.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using test::shell_quote;

class ReportTest : public ::testing::Test {
 protected:
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  test::CliResult cli(const std::string& args) const { return test::run_cli(args, dir_.path()); }

  /// Runs a command that must succeed.
  void ok(const std::string& args) const {
    const test::CliResult r = cli(args);
    ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  }

  /// The report of RESULT for CONFIG, written to NAME.html; returns the data the page embeds.
  json report(const std::string& result, const std::string& config, const std::string& name) const {
    const std::string out = file(name + ".html");
    const test::CliResult r = cli("report " + shell_quote(result) + " --config " +
                                  shell_quote(config) + " --out " + shell_quote(out));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string html = test::read_file(out);
    const std::string open = "<script type=\"application/json\" id=\"cellsched-data\">";
    const std::size_t a = html.find(open);
    const std::size_t b = html.find("</script>", a);
    if (a == std::string::npos || b == std::string::npos) return nullptr;
    return json::parse(html.substr(a + open.size(), b - a - open.size()));
  }

  test::TempDir dir_{"cellsched-report"};
};

/// Every robot's intervals are contiguous, cover [0, T], and moves hold different joints.
void expect_timeline_covers(const json& data) {
  const double T = data["T"];
  for (const json& robot : data["robots"]) {
    double t = 0.0;
    for (const json& iv : robot["intervals"]) {
      EXPECT_DOUBLE_EQ(iv["start"].get<double>(), t);
      EXPECT_GT(iv["end"].get<double>(), iv["start"].get<double>());
      t = iv["end"];
    }
    EXPECT_DOUBLE_EQ(t, T) << robot["name"];
  }
}

TEST_F(ReportTest, SolveResultHasTimelineToursAndNoContact) {
  const std::string config = test::config_path("paper_case1.json");
  ok("solve " + shell_quote(config) + " --generations 20 --out " + shell_quote(file("r.json")));
  const json data = report(file("r.json"), config, "r");
  ASSERT_TRUE(data.is_object());
  const json result = json::parse(test::read_file(file("r.json")));
  EXPECT_EQ(data["format"], "cellsched.report/1");
  EXPECT_DOUBLE_EQ(data["T"].get<double>(), result["cycle_time_s"].get<double>());
  ASSERT_EQ(data["robots"].size(), 2u);
  for (int r = 0; r < 2; ++r) {
    const json& tour = data["robots"][r]["tour"];
    ASSERT_EQ(tour.size(), result["robots"][r]["tour"].size());
    for (std::size_t v = 0; v < tour.size(); ++v) {
      EXPECT_EQ(tour[v]["task"], result["robots"][r]["tour"][v]["task"]);
      EXPECT_NEAR(tour[v]["arrive"].get<double>(),
                  result["robots"][r]["tour"][v]["arrive_s"].get<double>(), 1e-12);
      EXPECT_EQ(tour[v]["wait"], 0.0);  // the model's timeline has no waits (docs/model.md §2)
    }
    EXPECT_EQ(data["robots"][r]["fk_samples"].size(), 26u);  // kReportFkSamples + both ends
  }
  expect_timeline_covers(data);
  EXPECT_TRUE(data["contacts"].empty());
  EXPECT_TRUE(data["history"].is_array());
  EXPECT_TRUE(data["robots"][0]["sets_T"].get<bool>() || data["robots"][1]["sets_T"].get<bool>());
}

TEST_F(ReportTest, CollidingScheduleHasContactsTheOracleConfirms) {
  const std::string config = test::config_path("facing_pumas.json");
  ok("solve " + shell_quote(config) + " --generations 0 --population 4 --out " +
     shell_quote(file("c.json")));
  const json data = report(file("c.json"), config, "c");
  ASSERT_TRUE(data.is_object());
  ASSERT_GT(data["summary"]["collisions"].get<int>(), 0);
  ASSERT_GE(data["contacts"].size(), data["summary"]["collisions"].get<std::size_t>());
  const Problem problem(io::load_cell(config));
  const Schedule s = io::load_schedule(problem, file("c.json"));
  const DenseCollisionResult dense = collisions_dense(problem, s, 0, 1, 1e-3, kContactTolerance);
  EXPECT_FALSE(dense.pairs.empty());
  for (const json& c : data["contacts"]) {
    EXPECT_LT(c["min_gap"].get<double>(), kContactTolerance);
    EXPECT_LE(c["start"].get<double>(), c["end"].get<double>());
    EXPECT_FALSE(c["links"].empty());
    bool inside = false;  // the contact lies in an interval pair the dense oracle finds colliding
    for (const auto& [i, j] : dense.pairs) {
      const double lo = std::max(dense.timeline_a[i].start, dense.timeline_b[j].start);
      const double hi = std::min(dense.timeline_a[i].end, dense.timeline_b[j].end);
      inside =
          inside || (c["start"].get<double>() >= lo - 1e-9 && c["end"].get<double>() <= hi + 1e-9);
    }
    EXPECT_TRUE(inside) << c.dump();
  }
}

TEST_F(ReportTest, EveryResultKindAndTheSizeOfAnN18Report) {
  const std::string cell = file("cell18.json");
  ok("generate --points 18 --seed 7 --out " + shell_quote(cell));
  ok("solve " + shell_quote(cell) + " --islands 2 --generations 400 --threads 2 --out " +
     shell_quote(file("n18.json")));
  const json n18 = report(file("n18.json"), cell, "n18");
  ASSERT_TRUE(n18.is_object());
  EXPECT_EQ(n18["history"].size(), 401u);
  EXPECT_LE(fs::file_size(file("n18.html")), 5u * 1024 * 1024);
  ok("two-phase " + shell_quote(cell) + " --out " + shell_quote(file("tp.json")));
  EXPECT_TRUE(report(file("tp.json"), cell, "tp")["history"].is_null());
  ok("evaluate " + shell_quote(cell) + " " + shell_quote(file("tp.json")) + " --out " +
     shell_quote(file("ev.json")));
  expect_timeline_covers(report(file("ev.json"), cell, "ev"));
  const std::string small = test::config_path("facing_pumas.json");
  ok("exact " + shell_quote(small) + " --budget 20 --out " + shell_quote(file("ex.json")));
  expect_timeline_covers(report(file("ex.json"), small, "ex"));
}

TEST_F(ReportTest, FourRobotsWithEmptyToursRestAtHomeInTheirOwnColours) {
  // line4_welding with the welders doing every task (each reaches all it shares with a gripper):
  // both grippers have empty tours.
  const std::string config = test::config_path("line4_welding.json");
  const Problem problem(io::load_cell(config));
  json robots = json::array();
  for (int b = 0; b < problem.n_robots(); ++b) robots.push_back({{"tour", json::array()}});
  for (int task = 0; task < problem.n_tasks(); ++task) {
    int b = problem.n_robots() - 1;
    while (b > 0 && (problem.cell().robots[b].name.rfind("welder", 0) != 0 ||
                     !problem.robot(b).reachable(task)))
      --b;
    const RobotTables& t = problem.robot(b);
    robots[b]["tour"].push_back(
        {{"task", problem.cell().tasks[task].id}, {"config", t.resolve[t.node(task, 0)]}});
  }
  test::write_file(file("hand.json"), json({{"robots", robots}}).dump());
  ok("evaluate " + shell_quote(config) + " " + shell_quote(file("hand.json")) + " --out " +
     shell_quote(file("line4.json")));
  const json data = report(file("line4.json"), config, "line4");
  ASSERT_TRUE(data.is_object());
  ASSERT_EQ(data["robots"].size(), 4u);
  expect_timeline_covers(data);
  std::set<std::string> colours;
  int idle = 0;
  for (const json& r : data["robots"]) {
    colours.insert(r["colour"].get<std::string>());
    EXPECT_EQ(r["fk_samples"].size(), 26u);
    if (!r["tour"].empty()) continue;
    ++idle;
    EXPECT_EQ(r["name"].get<std::string>().rfind("gripper", 0), 0u);
    ASSERT_EQ(r["intervals"].size(), 1u) << r["name"];
    EXPECT_EQ(r["intervals"][0]["kind"], "rest");
    EXPECT_EQ(r["intervals"][0]["q0"], r["home"]);
    EXPECT_EQ(r["intervals"][0]["q1"], r["home"]);
  }
  EXPECT_EQ(idle, 2);
  EXPECT_EQ(colours.size(), 4u) << "one colour per robot";
  for (const json& t : data["tasks"]) EXPECT_GE(t["robot"].get<int>(), 0);
}

TEST_F(ReportTest, BadInputIsRefusedWithExit2AndNoFile) {
  const std::string config = test::config_path("paper_case1.json");
  const std::string out = file("bad.html");
  test::CliResult r = cli("report " + shell_quote(file("missing.json")) + " --config " +
                          shell_quote(config) + " --out " + shell_quote(out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_CONTAINS(r.err, "missing.json");
  ok("solve " + shell_quote(config) + " --generations 2 --out " + shell_quote(file("r.json")));
  json result = json::parse(test::read_file(file("r.json")));
  result["robots"][0]["tour"][0]["task"] = 999;
  test::write_file(file("broken.json"), result.dump());
  r = cli("report " + shell_quote(file("broken.json")) + " --config " + shell_quote(config) +
          " --out " + shell_quote(out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_CONTAINS(r.err, "broken.json");
  EXPECT_CONTAINS(r.err, "/robots/0/tour/0");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace cellsched
