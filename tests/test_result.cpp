// Result / schedule JSON (MODEL.md §8), atomic JSON files and the cell → config writer:
// round trips, every schedule error naming robot and visit, failures that leave nothing behind.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/cell_json.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"

namespace cellsched {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr const char* kSource = "result.json";

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

/// A generated facing cell with ids that differ from indices, a dwell, and one more task behind
/// robot 'left' that only it can reach (index 8, id 5).
Cell test_cell() {
  Cell c = generate_cell(8, 21, "facing");
  for (std::size_t i = 0; i < c.tasks.size(); ++i) c.tasks[i].id = 100 + 7 * static_cast<int>(i);
  c.tasks[2].dwell = 0.4;
  Task behind;
  behind.id = 5;
  behind.xyz = {-0.45, 0.1, 0.4};
  behind.rpy = {std::numbers::pi, 0, 0};
  c.tasks.push_back(behind);
  return c;
}
constexpr int kOnlyLeft = 8;

/// Robot 'left' takes the even task indices and task 8, robot 'right' the odd ones; 'left' uses
/// the first valid configuration, 'right' the last.
Schedule hand_schedule(const Problem& p) {
  Schedule s;
  s.tours.resize(2);
  for (int task = 0; task < p.n_tasks(); ++task) {
    const int b = (task % 2 == 0 || task == kOnlyLeft) ? 0 : 1;
    const RobotTables& t = p.robot(b);
    int config = -1;
    for (int k = 0; k < kConfigs; ++k)
      if (t.valid[t.node(task, k)] && (config < 0 || b == 1)) config = k;
    s.tours[b].visits.push_back({task, config, 0.0});
  }
  compute_times(p, s);
  return s;
}

class ResultTest : public ::testing::Test {
 protected:
  ResultTest() : problem_(test_cell()), evaluator_(problem_, false) {}

  json result_json(const Schedule& s) const {
    io::ResultInfo info;
    info.search = {{"solver", "test"}};
    return io::result_to_json(problem_, s, evaluator_.evaluate(s), info);
  }

  /// The message of the InputError read_schedule throws, or "no InputError".
  std::string error_of(const json& j) const {
    try {
      io::read_schedule(problem_, j, kSource);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no InputError";
  }

  int id(int task) const { return problem_.cell().tasks[task].id; }

  Problem problem_;
  BatchEvaluator evaluator_;
};

TEST_F(ResultTest, FixtureHasTheCasesTheTestsNeed) {
  ASSERT_TRUE(problem_.robot(0).reachable(kOnlyLeft));
  ASSERT_FALSE(problem_.robot(1).reachable(kOnlyLeft));
  const Schedule s = hand_schedule(problem_);
  EXPECT_EQ(s.tours[0].visits.size(), 5u);
  EXPECT_EQ(s.tours[1].visits.size(), 4u);
}

TEST_F(ResultTest, WritesEveryFieldOfTheFormat) {
  const Schedule s = hand_schedule(problem_);
  const Evaluation e = evaluator_.evaluate(s);
  io::ResultInfo info;
  info.status = "stalled";
  info.search = {{"solver", "ga"}, {"seed", 1}};
  info.history = json::array({{{"generation", 0}, {"best", 3.0}}});
  const json j = io::result_to_json(problem_, s, e, info);
  EXPECT_EQ(j["format"], "cellsched.result/1");
  EXPECT_EQ(j["status"], "stalled");
  EXPECT_EQ(j["objective"].get<double>(), e.objective);
  EXPECT_EQ(j["cycle_time_s"].get<double>(), s.cycle_time());
  EXPECT_EQ(j["collisions"], 0);
  EXPECT_EQ(j["unreachable"], 0);
  EXPECT_EQ(j["search"]["solver"], "ga");
  EXPECT_EQ(j["history"].size(), 1u);
  ASSERT_EQ(j["robots"].size(), 2u);
  for (int b = 0; b < 2; ++b) {
    const json& r = j["robots"][b];
    EXPECT_EQ(r["name"], problem_.cell().robots[b].name);
    EXPECT_EQ(r["cycle_time_s"].get<double>(), s.tours[b].cycle_time);
    EXPECT_TRUE(r["unreachable_tasks"].is_array());
    ASSERT_EQ(r["tour"].size(), s.tours[b].visits.size());
    const RobotTables& t = problem_.robot(b);
    for (std::size_t i = 0; i < s.tours[b].visits.size(); ++i) {
      const Visit& v = s.tours[b].visits[i];
      const json& jv = r["tour"][i];
      EXPECT_EQ(jv["task"], id(v.task)) << "tours name tasks by id, not index";
      EXPECT_EQ(jv["config"], v.config);
      EXPECT_EQ(jv["label"], std::string(puma_label(v.config)));
      EXPECT_EQ(jv["arrive_s"].get<double>(), v.arrive);
      for (int q = 0; q < kJoints; ++q)
        EXPECT_DOUBLE_EQ(jv["joints_deg"][q].get<double>(),
                         t.joints[t.node(v.task, v.config)][q] / kDeg);
    }
  }
  EXPECT_EQ(j["robots"][0]["tour"][0]["arrive_s"].get<double>(), 0.0);
  EXPECT_FALSE(io::result_to_json(problem_, s, e, io::ResultInfo{}).contains("history"));
}

TEST_F(ResultTest, LabelIsNullForModelsWithoutLabels) {
  const Problem mixed(generate_cell(4, 2, "mixed"));
  Schedule s;
  s.tours.resize(2);
  for (int task = 0; task < 4; ++task) {
    const int b = task % 2;
    s.tours[b].visits.push_back({task, mixed.robot(b).resolve[mixed.robot(b).node(task, 0)], 0.0});
  }
  compute_times(mixed, s);
  const BatchEvaluator ev(mixed, false);
  const json j = io::result_to_json(mixed, s, ev.evaluate(s), io::ResultInfo{});
  EXPECT_TRUE(j["robots"][0]["tour"][0]["label"].is_null());
  // And a label given for such a robot is an error.
  json bad = j;
  bad["robots"][0]["tour"][0]["label"] = "run";
  EXPECT_THROW(io::read_schedule(mixed, bad, kSource), InputError);
  EXPECT_NO_THROW(io::read_schedule(mixed, j, kSource));
}

TEST_F(ResultTest, RoundTripThroughTextGivesTheSameSchedule) {
  const Schedule s = hand_schedule(problem_);
  const json text = json::parse(result_json(s).dump(2));
  const Schedule back = io::read_schedule(problem_, text, kSource);
  ASSERT_EQ(back.tours.size(), 2u);
  for (int b = 0; b < 2; ++b) {
    ASSERT_EQ(back.tours[b].visits.size(), s.tours[b].visits.size());
    for (std::size_t i = 0; i < s.tours[b].visits.size(); ++i) {
      EXPECT_EQ(back.tours[b].visits[i].task, s.tours[b].visits[i].task);
      EXPECT_EQ(back.tours[b].visits[i].config, s.tours[b].visits[i].config);
      EXPECT_EQ(back.tours[b].visits[i].arrive, s.tours[b].visits[i].arrive);
    }
    EXPECT_EQ(back.tours[b].cycle_time, s.tours[b].cycle_time);
    EXPECT_EQ(back.tours[b].unreachable_tasks, s.tours[b].unreachable_tasks);
  }
}

TEST_F(ResultTest, TaskAndConfigSufficeAndTimesAreRecomputed) {
  const Schedule s = hand_schedule(problem_);
  json minimal = {{"robots", json::array()}};
  for (const RobotTour& tour : s.tours) {
    json visits = json::array();
    for (const Visit& v : tour.visits)
      visits.push_back({{"task", id(v.task)}, {"config", v.config}});
    minimal["robots"].push_back({{"tour", visits}});
  }
  const Schedule back = io::read_schedule(problem_, minimal, kSource);
  EXPECT_EQ(back.cycle_time(), s.cycle_time());
  EXPECT_GT(back.cycle_time(), 0.0);
  // Stale derived fields are ignored, not trusted.
  json stale = result_json(s);
  stale["cycle_time_s"] = 1.0;
  stale["robots"][0]["cycle_time_s"] = 2.0;
  stale["robots"][0]["tour"][1]["arrive_s"] = 99.0;
  EXPECT_EQ(io::read_schedule(problem_, stale, kSource).cycle_time(), s.cycle_time());
}

TEST_F(ResultTest, TaskVisitedTwiceNamesBothVisits) {
  const Schedule s = hand_schedule(problem_);
  json j = result_json(s);
  const int task = s.tours[0].visits[2].task;
  const RobotTables& right = problem_.robot(1);
  j["robots"][1]["tour"].push_back(
      {{"task", id(task)}, {"config", right.resolve[right.node(task, 0)]}});
  const std::string e = error_of(j);
  EXPECT_CONTAINS(e, "result.json: /robots/1/tour/4");
  EXPECT_CONTAINS(e, "robot 'right', visit 4");
  EXPECT_CONTAINS(e, "task " + std::to_string(id(task)) +
                         " is visited twice (first by robot 'left' at visit 2)");
}

TEST_F(ResultTest, MissingTaskIsNamed) {
  const Schedule s = hand_schedule(problem_);
  json j = result_json(s);
  const int task = s.tours[1].visits[1].task;
  j["robots"][1]["tour"].erase(1);
  const std::string e = error_of(j);
  EXPECT_CONTAINS(
      e, "result.json: /robots: task " + std::to_string(id(task)) + " is in no robot's tour");
}

TEST_F(ResultTest, UnknownTaskIdIsNamed) {
  json j = result_json(hand_schedule(problem_));
  j["robots"][0]["tour"][1]["task"] = 9999;
  const std::string e = error_of(j);
  EXPECT_CONTAINS(e, "/robots/0/tour/1/task: robot 'left', visit 1: unknown task id 9999");
}

TEST_F(ResultTest, ConfigOutsideZeroToSevenIsNamed) {
  for (int bad : {8, -1}) {
    json j = result_json(hand_schedule(problem_));
    j["robots"][1]["tour"][3]["config"] = bad;
    const std::string e = error_of(j);
    EXPECT_CONTAINS(e, "/robots/1/tour/3/config: robot 'right', visit 3");
    EXPECT_CONTAINS(e, "config " + std::to_string(bad) + " is not in 0…7");
  }
}

TEST_F(ResultTest, InvalidConfigurationIsNamedWithTheValidOnes) {
  const Schedule s = hand_schedule(problem_);
  // Find a visit whose robot has some invalid configuration at that task.
  for (int b = 0; b < 2; ++b) {
    const RobotTables& t = problem_.robot(b);
    for (std::size_t i = 0; i < s.tours[b].visits.size(); ++i) {
      const int task = s.tours[b].visits[i].task;
      for (int k = 0; k < kConfigs; ++k) {
        if (t.valid[t.node(task, k)]) continue;
        json j = result_json(s);
        j["robots"][b]["tour"][i]["config"] = k;
        j["robots"][b]["tour"][i].erase("joints_deg");
        j["robots"][b]["tour"][i].erase("label");
        const std::string e = error_of(j);
        EXPECT_CONTAINS(e, "visit " + std::to_string(i) + ": config " + std::to_string(k) +
                               " is not a valid IK configuration of robot '" +
                               problem_.cell().robots[b].name + "' at task " +
                               std::to_string(id(task)) + " (valid: ");
        return;
      }
    }
  }
  FAIL() << "the fixture has no task with an invalid configuration";
}

TEST_F(ResultTest, JointsMustMatchTheIkSolution) {
  const json good = result_json(hand_schedule(problem_));
  json close = good;
  close["robots"][0]["tour"][2]["joints_deg"][3] =
      good["robots"][0]["tour"][2]["joints_deg"][3].get<double>() + 1e-5;
  EXPECT_NO_THROW(io::read_schedule(problem_, close, kSource));
  json off = good;
  off["robots"][0]["tour"][2]["joints_deg"][3] =
      good["robots"][0]["tour"][2]["joints_deg"][3].get<double>() + 1e-3;
  const std::string e = error_of(off);
  EXPECT_CONTAINS(e, "/robots/0/tour/2/joints_deg/3: robot 'left', visit 2: joint 4 is");
  json short_joints = good;
  short_joints["robots"][0]["tour"][2]["joints_deg"].erase(5);
  EXPECT_CONTAINS(error_of(short_joints), "expected 6 numbers, got 5");
}

TEST_F(ResultTest, LabelMustMatchTheConfig) {
  json j = result_json(hand_schedule(problem_));
  const int k = j["robots"][0]["tour"][0]["config"];
  j["robots"][0]["tour"][0]["label"] = std::string(puma_label((k + 1) % kConfigs));
  EXPECT_CONTAINS(error_of(j), "/robots/0/tour/0/label: robot 'left', visit 0: label");
}

TEST_F(ResultTest, RobotCountAndNamesMustMatchTheConfig) {
  json j = result_json(hand_schedule(problem_));
  json one = j;
  one["robots"].erase(1);
  EXPECT_CONTAINS(error_of(one),
                  "result.json: /robots: expected 2 robots (as in the config), got 1");
  json renamed = j;
  renamed["robots"][1]["name"] = "left";
  EXPECT_CONTAINS(error_of(renamed),
                  "/robots/1/name: robot 'left' does not match robot 1 of the config, 'right'");
}

TEST_F(ResultTest, WrongTypesAreNamed) {
  const json good = result_json(hand_schedule(problem_));
  json a = good;
  a["robots"][0]["tour"][1]["task"] = "103";
  EXPECT_CONTAINS(
      error_of(a),
      "/robots/0/tour/1/task: robot 'left', visit 1: expected an integer, got a string");
  json b = good;
  b["robots"][1]["tour"][0]["config"] = 2.5;
  EXPECT_CONTAINS(error_of(b),
                  "/robots/1/tour/0/config: robot 'right', visit 0: expected an integer, got 2.5");
  json c = good;
  c["robots"][1]["tour"] = json::object();
  EXPECT_CONTAINS(error_of(c), "/robots/1/tour: expected an array of visits, got an object");
  json d = good;
  d["robots"][0]["tour"][0] = 7;
  EXPECT_CONTAINS(error_of(d),
                  "/robots/0/tour/0: robot 'left', visit 0: expected an object, got a number");
  json e = good;
  e["robots"] = "both";
  EXPECT_CONTAINS(error_of(e), "/robots: expected an array of robots, got a string");
  EXPECT_CONTAINS(error_of(json::array()), "result.json: /: expected an object, got an array");
  json f = good;
  f["robots"][0]["tour"][0].erase("config");
  EXPECT_CONTAINS(error_of(f), "/robots/0/tour/0: robot 'left', visit 0: missing \"config\"");
  json g = good;
  g["robots"][0]["tour"][0]["confg"] = 1;
  EXPECT_CONTAINS(error_of(g),
                  "/robots/0/tour/0/confg: robot 'left', visit 0: unknown key \"confg\"");
  json h = good;
  h["format"] = "cellsched.result/2";
  EXPECT_CONTAINS(error_of(h), "/format: expected \"cellsched.result/1\"");
  json i = good;
  i["robots"][0]["tour"][0]["arrive_s"] = "soon";
  EXPECT_CONTAINS(error_of(i),
                  "/robots/0/tour/0/arrive_s: robot 'left', visit 0: expected a number");
}

TEST_F(ResultTest, UnreachableTasksAreListedNotVisited) {
  // Give the task only 'left' reaches to 'right'.
  Schedule s = hand_schedule(problem_);
  json j = result_json(s);
  auto& left_tour = j["robots"][0]["tour"];
  for (std::size_t i = 0; i < left_tour.size(); ++i)
    if (left_tour[i]["task"] == id(kOnlyLeft)) left_tour.erase(i);

  json visited = j;
  visited["robots"][1]["tour"].push_back({{"task", id(kOnlyLeft)}, {"config", 0}});
  const std::string e = error_of(visited);
  EXPECT_CONTAINS(e,
                  "/robots/1/tour/4: robot 'right', visit 4: robot 'right' cannot reach task 5 in "
                  "any configuration");
  EXPECT_CONTAINS(e, "unreachable_tasks");

  json listed = j;
  listed["robots"][1]["unreachable_tasks"] = json::array({id(kOnlyLeft)});
  const Schedule back = io::read_schedule(problem_, listed, kSource);
  EXPECT_EQ(back.tours[1].unreachable_tasks, std::vector<int>{kOnlyLeft});
  const Evaluation ev = evaluator_.evaluate(back);
  EXPECT_EQ(ev.unreachable, 1);
  EXPECT_DOUBLE_EQ(ev.objective, std::exp(problem_.cell().collision.penalty) * ev.cycle_time);
  const json written = io::result_to_json(problem_, back, ev, io::ResultInfo{});
  EXPECT_EQ(written["unreachable"], 1);
  EXPECT_EQ(written["robots"][1]["unreachable_tasks"], json::array({5}));

  json wrongly = j;
  wrongly["robots"][0]["unreachable_tasks"] = json::array({id(kOnlyLeft)});
  EXPECT_CONTAINS(error_of(wrongly),
                  "/robots/0/unreachable_tasks/0: robot 'left': task 5 is listed as unreachable, "
                  "but robot 'left' reaches it");

  json twice = listed;
  twice["robots"][1]["unreachable_tasks"].push_back(id(kOnlyLeft));
  EXPECT_CONTAINS(error_of(twice),
                  "/robots/1/unreachable_tasks/1: robot 'right': task 5 appears twice");
}

TEST_F(ResultTest, RobotWithAnEmptyTourIsAllowed) {
  Schedule s;
  s.tours.resize(2);
  for (int task = 0; task < problem_.n_tasks(); ++task)
    s.tours[0].visits.push_back(
        {task, problem_.robot(0).resolve[problem_.robot(0).node(task, 0)], 0.0});
  compute_times(problem_, s);
  const Schedule back = io::read_schedule(problem_, result_json(s), kSource);
  EXPECT_TRUE(back.tours[1].visits.empty());
  EXPECT_EQ(back.tours[1].cycle_time, 0.0);
  EXPECT_EQ(back.cycle_time(), s.cycle_time());
}

TEST_F(ResultTest, BadStatusIsAProgrammingError) {
  io::ResultInfo info;
  info.status = "done";
  const Schedule s = hand_schedule(problem_);
  EXPECT_THROW(io::result_to_json(problem_, s, evaluator_.evaluate(s), info),
               std::invalid_argument);
  for (const char* ok : {"completed", "time_limit", "target_reached", "stalled", "interrupted"})
    EXPECT_TRUE(io::is_result_status(ok));
}

// ---- files -------------------------------------------------------------------------------------

/// A fresh empty directory under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "cellsched-test-XXXXXX").string();
    path_ = ::mkdtemp(templ.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  std::set<std::string> entries() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.insert(e.path().filename().string());
    return out;
  }

 private:
  fs::path path_;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string write_error(const std::string& path) {
  try {
    io::write_json_atomically(path, json{{"a", 1}});
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(Files, AtomicWriteLeavesOnlyTheTarget) {
  TempDir dir;
  const fs::path target = dir.path() / "out.json";
  const json first = {{"format", "x"}, {"n", 1}};
  io::write_json_atomically(target.string(), first);
  EXPECT_EQ(io::read_json_file(target.string()), first);
  EXPECT_EQ(slurp(target), first.dump(2) + "\n");
  const json second = {{"n", json::array({1, 2, 3})}};
  io::write_json_atomically(target.string(), second);
  EXPECT_EQ(io::read_json_file(target.string()), second);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"out.json"});
}

TEST(Files, InvalidUtf8IsReplacedNotThrown) {
  TempDir dir;
  const fs::path target = dir.path() / "out.json";
  io::write_json_atomically(target.string(), json{{"name", std::string("caf\xE9")}});
  EXPECT_EQ(io::read_json_file(target.string())["name"], "caf\xEF\xBF\xBD");
}

TEST(Files, WriteIntoAMissingDirectoryFailsAndCreatesNothing) {
  TempDir dir;
  const std::string path = (dir.path() / "missing" / "out.json").string();
  const std::string e = write_error(path);
  EXPECT_CONTAINS(e, path + ": cannot write the file");
  EXPECT_CONTAINS(e, "does not exist");
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Files, WriteOverADirectoryFailsAndLeavesNoTemporaryFile) {
  TempDir dir;
  fs::create_directory(dir.path() / "out.json");
  const std::string path = (dir.path() / "out.json").string();
  EXPECT_CONTAINS(write_error(path), path + ": cannot write the file: it is a directory");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"out.json"});
  EXPECT_TRUE(fs::is_empty(dir.path() / "out.json"));
}

TEST(Files, WriteBelowARegularFileFails) {
  TempDir dir;
  std::ofstream(dir.path() / "file") << "x";
  const std::string path = (dir.path() / "file" / "out.json").string();
  EXPECT_CONTAINS(write_error(path), "is not a directory");
  EXPECT_EQ(slurp(dir.path() / "file"), "x");
}

TEST(Files, WriteIntoAnUnwritableDirectoryFailsCleanly) {
  // /proc refuses new files even to root.
  EXPECT_CONTAINS(
      write_error("/proc/cellsched-test.json"),
      "/proc/cellsched-test.json: cannot write the file: cannot create a file in /proc");
  if (::geteuid() == 0) return;  // permissions do not stop root; the /proc case above covers it
  TempDir dir;
  const fs::path target = dir.path() / "out.json";
  std::ofstream(target) << "old";
  fs::permissions(dir.path(), fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_CONTAINS(write_error(target.string()), target.string() + ": cannot write the file");
  fs::permissions(dir.path(), fs::perms::owner_all);
  EXPECT_EQ(slurp(target), "old") << "the old file is left untouched";
  EXPECT_EQ(dir.entries(), std::set<std::string>{"out.json"});
}

TEST(Files, CheckingAnOutputPathRemovesOnlyStaleTemporaryFilesOfThatPath) {
  // A writer killed mid-write (kill -9) leaves ".<name>.tmp.<pid>.<n>" beside the target.
  long pid_max = 4194304;
  std::ifstream("/proc/sys/kernel/pid_max") >> pid_max;
  const std::string dead = std::to_string(pid_max + 1);  // no process can have it
  const std::string own = std::to_string(::getpid());
  TempDir dir;
  const auto make = [&](const std::string& name, bool old) {
    const fs::path p = dir.path() / name;
    std::ofstream(p) << "{\"partial\": ";
    if (old) fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::hours(1));
  };
  make("out.json", true);
  make(".out.json.tmp." + dead + ".0", true);    // stale: removed
  make(".out.json.tmp." + dead + ".7", true);    // stale: removed
  make(".out.json.tmp." + dead + ".1", false);   // too recent: kept
  make(".out.json.tmp." + own + ".5", true);     // this process: kept
  make(".out.json.tmp.1.0", true);               // pid 1 runs: kept
  make(".other.json.tmp." + dead + ".0", true);  // another target: kept
  make(".out.json.tmp.x" + dead + ".0", true);   // not our pattern: kept
  make(".out.json.tmp." + dead, true);           // not our pattern: kept
  io::check_output_path((dir.path() / "out.json").string());
  EXPECT_EQ(dir.entries(),
            (std::set<std::string>{"out.json", ".out.json.tmp." + dead + ".1",
                                   ".out.json.tmp." + own + ".5", ".out.json.tmp.1.0",
                                   ".other.json.tmp." + dead + ".0",
                                   ".out.json.tmp.x" + dead + ".0", ".out.json.tmp." + dead}));
  EXPECT_EQ(slurp(dir.path() / "out.json"), "{\"partial\": ") << "the target itself is untouched";
}

std::string read_error(const std::string& path) {
  try {
    io::read_json_file(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(Files, ReadErrorsNameThePathAndPlace) {
  TempDir dir;
  const std::string missing = (dir.path() / "nope.json").string();
  EXPECT_CONTAINS(read_error(missing), missing + ": cannot read the file");
  EXPECT_CONTAINS(read_error(dir.path().string()), ": cannot read the file: it is a directory");
  const fs::path syntax = dir.path() / "bad.json";
  std::ofstream(syntax) << "{\n  \"a\": 1,\n  \"b\": ]\n}\n";
  EXPECT_CONTAINS(read_error(syntax.string()),
                  syntax.string() + ": line 3, column 8: JSON syntax error");
  const fs::path dup = dir.path() / "dup.json";
  std::ofstream(dup) << R"({"robots": [{"tour": [], "tour": []}]})";
  EXPECT_CONTAINS(read_error(dup.string()),
                  dup.string() + ": /robots/0/tour: duplicate key \"tour\"");
}

// ---- cell → config -----------------------------------------------------------------------------

Cell reload(const Cell& c) {
  return io::parse_cell(json::parse(io::cell_to_json(c).dump(2)), "generated.json");
}

TEST(CellJson, GeneratedConfigLoadsBackBitForBit) {
  for (const std::string& layout : generate_layouts()) {
    const Cell c = generate_cell(25, 8, layout);
    const Cell back = reload(c);
    EXPECT_EQ(back.name, c.name);
    ASSERT_EQ(back.robots.size(), 2u);
    for (int b = 0; b < 2; ++b) {
      const Robot& r = c.robots[b];
      const Robot& rb = back.robots[b];
      EXPECT_EQ(rb.name, r.name);
      EXPECT_EQ(rb.model.name, r.model.name);
      EXPECT_TRUE(rb.base.matrix() == r.base.matrix()) << layout << " robot " << b;
      EXPECT_TRUE(rb.model.tool.matrix() == r.model.tool.matrix());
      EXPECT_EQ(rb.model.joint_min, r.model.joint_min);
      EXPECT_EQ(rb.model.joint_max, r.model.joint_max);
      EXPECT_EQ(rb.model.joint_speed, r.model.joint_speed);
      EXPECT_EQ(rb.model.link_radius, r.model.link_radius);
      EXPECT_EQ(rb.model.has_puma_labels, r.model.has_puma_labels);
      EXPECT_EQ(rb.home, r.home);
    }
    ASSERT_EQ(back.tasks.size(), c.tasks.size());
    for (std::size_t i = 0; i < c.tasks.size(); ++i) {
      EXPECT_EQ(back.tasks[i].id, c.tasks[i].id);
      EXPECT_TRUE(back.tasks[i].xyz == c.tasks[i].xyz) << layout << " task " << i;
      EXPECT_TRUE(back.tasks[i].rpy == c.tasks[i].rpy) << layout << " task " << i;
      EXPECT_EQ(back.tasks[i].dwell, c.tasks[i].dwell);
    }
    // The same cell means the same problem: identical IK tables and move times.
    const Problem p(c), pb(back);
    for (int b = 0; b < 2; ++b) {
      EXPECT_EQ(pb.robot(b).valid, p.robot(b).valid) << layout;
      for (std::size_t node = 0; node < p.robot(b).valid.size(); ++node)
        if (p.robot(b).valid[node]) {
          EXPECT_EQ(pb.robot(b).joints[node], p.robot(b).joints[node]);
        }
      EXPECT_EQ(pb.robot(b).move_time, p.robot(b).move_time) << layout;
    }
  }
}

TEST(CellJson, BuiltinRobotsCarryOnlyTheirOverrides) {
  const json j = io::cell_to_json(generate_cell(3, 1, "facing"));
  const json& robot = j["robots"][1];
  EXPECT_EQ(robot["model"], "puma560");
  EXPECT_EQ(robot["base"]["rpy_deg"], json::array({0, 0, 180}));
  for (const char* key :
       {"opw", "joint_limits_deg", "joint_speed_deg_s", "tool", "link_radius_m", "home_deg"})
    EXPECT_FALSE(robot.contains(key)) << key;
  EXPECT_EQ(j["tasks"][0]["id"], 1);
  EXPECT_TRUE(j["tasks"][0].contains("rpy_deg"));
  EXPECT_TRUE(j["tasks"][0].contains("dwell_s"));
  EXPECT_TRUE(j["collision"].contains("clearance_m"));
  EXPECT_FALSE(j.contains("search")) << "a cell has no search settings";
  EXPECT_EQ(io::config_to_json(generate_cell(3, 1, "facing"), {})["search"]["population"], 150);
}

TEST(CellJson, OverridesAndOptionsRoundTrip) {
  Cell c = generate_cell(6, 2, "facing");
  Robot& right = c.robots[1];
  right.model.joint_speed[2] = 100 * kDeg;
  right.model.joint_max[0] = 150 * kDeg;
  right.model.tool = make_pose({0.01, 0, 0.12}, {0, 0.1, 0});
  right.model.link_radius[4] = 0.04;
  right.home = {0, 10 * kDeg, -20 * kDeg, 0, 0, 0};
  right.base = make_pose({1.2, 0.05, 0.01}, Vec3(0.5, -1.0, 170.25) * kDeg);
  // An opw robot: kinematics differ from every built-in model.
  Robot& left = c.robots[0];
  left.model.opw.c3 = 0.45;
  c.tasks[1].dwell = 0.75;
  c.tasks[2].id = 42;
  c.collision = {false, 3.5, 0.01};
  ga::SearchSettings search;
  search.seed = 123456789012345ULL;
  search.islands = 4;
  search.topology = ga::Topology::fully_connected;
  search.stopping.time_limit_s = 2.5;
  search.stopping.stall_generations = 30;
  search.island_presets = {ga::Preset::memetic, ga::Preset::paper};
  const json j = io::config_to_json(c, search);
  EXPECT_TRUE(j["robots"][0].contains("opw"));
  EXPECT_FALSE(j["robots"][0].contains("model"));
  EXPECT_TRUE(j["robots"][0].contains("joint_limits_deg"));
  EXPECT_EQ(j["robots"][1]["joint_speed_deg_s"][2], 100.0);
  EXPECT_EQ(j["robots"][1]["home_deg"], json::array({0, 10, -20, 0, 0, 0}));

  const io::Config config = io::parse_config(json::parse(j.dump(2)), "generated.json");
  const Cell& back = config.cell;
  for (int b = 0; b < 2; ++b) {
    const RobotModel& m = c.robots[b].model;
    const RobotModel& mb = back.robots[b].model;
    EXPECT_EQ(mb.opw.c3, m.opw.c3);
    EXPECT_EQ(mb.opw.offsets, m.opw.offsets);
    EXPECT_EQ(mb.opw.sign_corrections, m.opw.sign_corrections);
    EXPECT_EQ(mb.joint_min, m.joint_min);
    EXPECT_EQ(mb.joint_max, m.joint_max);
    EXPECT_EQ(mb.joint_speed, m.joint_speed);
    EXPECT_EQ(mb.link_radius, m.link_radius);
    EXPECT_TRUE(mb.tool.isApprox(m.tool, 1e-12));
    EXPECT_TRUE(back.robots[b].base.isApprox(c.robots[b].base, 1e-12));
    EXPECT_EQ(back.robots[b].home, c.robots[b].home);
  }
  EXPECT_EQ(back.tasks[1].dwell, 0.75);
  EXPECT_EQ(back.tasks[2].id, 42);
  EXPECT_EQ(back.collision.enabled, false);
  EXPECT_EQ(back.collision.penalty, 3.5);
  EXPECT_EQ(back.collision.clearance, 0.01);
  EXPECT_EQ(config.search.seed, 123456789012345ULL);
  EXPECT_EQ(config.search.islands, 4);
  EXPECT_EQ(config.search.topology, ga::Topology::fully_connected);
  EXPECT_EQ(config.search.stopping.time_limit_s, 2.5);
  EXPECT_EQ(config.search.stopping.stall_generations, 30);
  EXPECT_EQ(config.search.island_presets, search.island_presets);
}

TEST(CellJson, ExactDegreesInvertsTheReadersConversion) {
  for (double deg : {0.0, 30.0, -155.91, 180.0, 0.01, 266.0, 1e-7, 123.456789})
    EXPECT_EQ(io::exact_degrees(deg * kDeg), deg);
  // Any angle comes back to the same radians where some double does (deg·(π/180) skips some
  // doubles), and to the nearest one otherwise.
  int exact = 0;
  constexpr int kSamples = 2000;
  for (int i = 0; i < kSamples; ++i) {
    const double rad = std::sin(i * 12.9898) * 4.0;
    const double back = io::exact_degrees(rad) * kDeg;
    exact += back == rad;
    EXPECT_LE(std::abs(back - rad), std::abs(rad) * std::numeric_limits<double>::epsilon()) << rad;
  }
  EXPECT_GT(exact, kSamples * 8 / 10);
}

}  // namespace
}  // namespace cellsched
