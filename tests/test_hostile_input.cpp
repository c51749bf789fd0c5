// Hostile input (issue 7): malformed, extreme and absurd configs, schedules and output paths, fed
// to the cellsched binary. Each must give exit code 2, a message on stderr naming the problem, and
// nothing on stdout; none may crash. Also replays the fuzzers' seed corpus and every input that
// ever crashed a fuzzer (fuzz/regressions/) through the library.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"
#include "test_support.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CELLSCHED_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define CELLSCHED_TEST_SANITIZED 1
#endif
#endif

namespace cellsched {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Bytes of nesting in the deep-nesting cases.
constexpr std::size_t kDeepNesting = 1u << 20;
/// Tasks in the huge config: just under the 16 MB file limit, so the parser sees them.
constexpr int kHugeTaskCount = 1'000'000;
#ifndef CELLSCHED_TEST_SANITIZED
/// The huge config must be refused without building its document: peak memory of the process
/// stays below this (the document of a million tasks would take several hundred MB). Not checked
/// under the sanitizers, whose shadow memory counts too.
constexpr long kHugeConfigMaxRssKb = 160 * 1024;
#endif

using test::CliResult;

/// Every command that reads a cell config, as a command line before the config's path.
const std::vector<std::string> kConfigCommands = {"inspect", "solve", "exact", "two-phase"};

/// Two facing PUMAs and three tasks both reach.
json good_config() { return test::two_pumas_config("hostile"); }

class HostileInput : public ::testing::Test {
 protected:
  /// Runs `cellsched ARGS` (a shell fragment), capturing stdout, stderr and the exit code.
  CliResult run(const std::string& args) { return test::run_cli(args, dir_.path()); }

  /// Expects exit code 2, nothing on stdout and every one of `parts` on stderr.
  CliResult expect_input_error(const std::string& args, std::initializer_list<std::string> parts) {
    CliResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << args << " wrote to stdout:\n" << r.out.substr(0, 2000);
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    for (const std::string& p : parts)
      EXPECT_NE(r.err.find(p), std::string::npos) << "missing \"" << p << "\" in:\n"
                                                  << r.err.substr(0, 2000);
    return r;
  }

  std::string write(const std::string& name, const std::string& text) {
    return dir_.write(name, text);
  }

  static std::string quote(const std::string& path) { return test::shell_quote(path); }

  /// `inspect` of good_config() changed by `edit`: expects an input error naming every part.
  void expect_config_error(const std::function<void(json&)>& edit,
                           std::initializer_list<std::string> parts) {
    json j = good_config();
    edit(j);
    const std::string path = write("bad.json", j.dump(2));
    expect_input_error("inspect " + quote(path), parts);
  }

  /// A valid schedule of configs/facing_pumas.json, as a result file.
  std::string good_schedule_file() {
    const Cell cell = io::load_cell(facing_pumas());
    const Problem problem(cell);
    Chromosome c;
    for (int p = 0; p < problem.n_tasks(); ++p) c.seq.push_back(p);
    c.cfg.assign(c.seq.size(), 0);
    c.split.assign(c.seq.size() - 2, 0);
    for (std::size_t i = 0; i < c.split.size() / 2; ++i) c.split[i] = 1;
    const Schedule s = decode(problem, c);
    const Evaluation e = BatchEvaluator(problem).evaluate(s);
    return write("schedule.json", io::result_to_json(problem, s, e, {}).dump(2));
  }

  static std::string facing_pumas() { return test::config_path("facing_pumas.json"); }

  test::TempDir dir_{"cellsched-hostile"};
};

// ---------------------------------------------------------------------------------------------
// Broken files

TEST_F(HostileInput, EmptyFile) {
  const std::string path = write("empty.json", "");
  expect_input_error("inspect " + quote(path), {path, "syntax error"});
  expect_input_error("evaluate " + quote(facing_pumas()) + " " + quote(path),
                     {path, "syntax error"});
}

TEST_F(HostileInput, WhitespaceAndGarbage) {
  for (const std::string& text :
       {std::string("   \n\t "), std::string("\0\0\0", 3), std::string("\xEF\xBB\xBF"),
        std::string("nul"), std::string("{} {}")}) {
    const std::string path = write("garbage.json", text);
    expect_input_error("inspect " + quote(path), {path});
  }
}

TEST_F(HostileInput, TruncatedJson) {
  const std::string text = good_config().dump(2);
  const std::string path = write("truncated.json", text.substr(0, text.size() / 2));
  expect_input_error("inspect " + quote(path), {path, "line ", "syntax error"});
  // Every prefix of a config is refused with an InputError (the library, to be quick).
  for (std::size_t n = 0; n < text.size(); ++n) {
    try {
      (void)io::parse_cell_text(text.substr(0, n), "prefix.json");
      ADD_FAILURE() << "a prefix of " << n << " bytes loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("prefix.json"), std::string::npos) << e.what();
    }
  }
  const std::string schedule = test::read_file(good_schedule_file());
  const std::string cut = write("cut.json", schedule.substr(0, schedule.size() * 2 / 3));
  expect_input_error("evaluate " + quote(facing_pumas()) + " " + quote(cut), {cut, "syntax error"});
}

TEST_F(HostileInput, DeepNesting) {
  // Unbalanced, balanced, objects, and nested inside an otherwise good config: all refused by
  // depth while parsing, with the JSON path of the level that went too deep.
  const std::string open(kDeepNesting, '[');
  const std::string balanced = open + std::string(kDeepNesting, ']');
  std::string object_text;
  for (std::size_t i = 0; i < kDeepNesting / 6; ++i) object_text += "{\"a\":";
  const std::string objects = object_text + "1" + std::string(kDeepNesting / 6, '}');
  std::string config = good_config().dump();
  const std::string inside = config.insert(config.size() - 1, ",\"collision\":" + balanced);
  for (const std::string* text : {&open, &balanced, &objects, &inside}) {
    const std::string path = write("deep.json", *text);
    expect_input_error("inspect " + quote(path), {path, "nested deeper than 64 levels"});
    expect_input_error("evaluate " + quote(facing_pumas()) + " " + quote(path),
                       {path, "nested deeper than 64 levels"});
  }
  const std::string path = write("deep.json", objects);
  expect_input_error("inspect " + quote(path), {"/a/a/a/a", "nested deeper"});
}

TEST_F(HostileInput, NlohmannHandlesDeepDocumentsWithoutRecursion) {
  // What the depth limit guards against is recursion in later walks, not in nlohmann's own parser
  // and destructor, which are iterative: a megabyte of nesting parses and is destroyed safely.
  const std::string balanced = std::string(kDeepNesting, '[') + std::string(kDeepNesting, ']');
  json deep = json::parse(balanced);
  EXPECT_TRUE(deep.is_array());
  deep = nullptr;  // the destructor of the nested arrays must not overflow the stack
  EXPECT_THROW(
      {
        const json unbalanced = json::parse(std::string(kDeepNesting, '['));
        EXPECT_TRUE(unbalanced.is_discarded());
      },
      json::parse_error);
  // Nesting exactly at the limit parses; one level more is refused.
  const std::string at_limit =
      std::string(io::kMaxJsonDepth, '[') + std::string(io::kMaxJsonDepth, ']');
  EXPECT_NO_THROW((void)io::parse_json_text(at_limit, "limit.json"));
  const std::string over = "[" + at_limit + "]";
  EXPECT_THROW((void)io::parse_json_text(over, "over.json"), InputError);
}

// ---------------------------------------------------------------------------------------------
// Numbers

TEST_F(HostileInput, NumbersOutOfRange) {
  const std::string good = good_config().dump();
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  // [x, 0.0, 0.4] with x spelled `first`. Appended piece by piece: `"[" + std::string(...)` trips
  // a false -Wrestrict of g++ 12 at -O3 (GCC bug 105329).
  const auto xyz_with = [](const char* first) {
    std::string text = "[";
    text += first;
    text += ",0.0,0.4]";
    return text;
  };
  for (const char* big : {"1e400", "-1e400", "1E+999"}) {
    const std::string path = write("big.json", with("[0.6,0.0,0.4]", xyz_with(big)));
    expect_input_error("inspect " + quote(path), {path, "number overflow"});
  }
  for (const char* word : {"NaN", "nan", "Infinity", "-Infinity", "inf"}) {
    const std::string path = write("nan.json", with("[0.6,0.0,0.4]", xyz_with(word)));
    expect_input_error("inspect " + quote(path), {path, "line 1", "syntax error"});
  }
  // A task id beyond int, an integer beyond 64 bits, a fractional id.
  expect_config_error([](json& j) { j["tasks"][0]["id"] = 1e12; },
                      {"/tasks/0/id", "expected an integer in"});
  const std::string huge_int = write("int.json", with("\"id\":1", "\"id\":18446744073709551616"));
  expect_input_error("inspect " + quote(huge_int), {"/tasks/0/id"});
  expect_config_error([](json& j) { j["tasks"][0]["id"] = 1.5; }, {"/tasks/0/id", "integer"});
}

TEST_F(HostileInput, NegativeZeroAndUnderflow) {
  // −0 is zero: fine as a coordinate, refused where a positive number is required.
  const std::string good = good_config().dump();
  std::string text = good;
  text.replace(text.find("[0.6,0.0,0.4]"), 13, "[0.6,-0,0.4]");
  const CliResult ok = run("inspect " + quote(write("zero.json", text)));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  expect_config_error(
      [](json& j) { j["robots"][0]["joint_speed_deg_s"] = {-0.0, 87, 138, 306, 292, 329}; },
      {"/robots/0/joint_speed_deg_s/0", "positive"});
  expect_config_error(
      [](json& j) {
        j["robots"][1]["link_radius_m"] = {0.1, 0.08, -0.0, 0.05, 0.03};
      },
      {"/robots/1/link_radius_m/2", "positive"});
  // 1e-400 underflows to zero: a joint speed of it is refused as not positive.
  std::string tiny = good;
  const std::string left = "\"name\":\"left\"";
  tiny.replace(tiny.find(left), left.size(),
               left + ",\"joint_speed_deg_s\":[1e-400,87,138,306,292,329]");
  expect_input_error("inspect " + quote(write("tiny.json", tiny)),
                     {"/robots/0/joint_speed_deg_s/0", "positive"});
}

// ---------------------------------------------------------------------------------------------
// Sizes

TEST_F(HostileInput, HugeTaskCountIsRefusedWhileReading) {
  std::string text =
      R"({"robots":[{"model":"puma560"},{"model":"puma560","base":{"xyz":[1.2,0,0]}}],)"
      R"("tasks":[)";
  text.reserve(text.size() + 16u * kHugeTaskCount);
  for (int i = 0; i < kHugeTaskCount; ++i) text += i ? ",{\"xyz\":[1,0,0]}" : "{\"xyz\":[1,0,0]}";
  text += "]}";
  ASSERT_LT(text.size(), 16u << 20);
  const std::string path = write("huge.json", text);
  expect_input_error("inspect " + quote(path), {path, "/tasks: too many tasks", "at most 1024"});
#ifndef CELLSCHED_TEST_SANITIZED
  rusage usage{};
  ASSERT_EQ(getrusage(RUSAGE_CHILDREN, &usage), 0);
  EXPECT_LT(usage.ru_maxrss, kHugeConfigMaxRssKb) << "the config was built before it was refused";
#endif
  // A file over the size limit is refused unread.
  const std::string larger = write("larger.json", std::string((16u << 20) + 1, ' '));
  expect_input_error("inspect " + quote(larger), {larger, "too large"});
}

/// good_config() with `n` copies of its first task.
json config_with_tasks(int n) {
  json j = good_config();
  const json task = {{"xyz", j["tasks"][0]["xyz"]}};
  j["tasks"] = json::array();
  for (int i = 0; i < n; ++i) j["tasks"].push_back(task);
  return j;
}

TEST_F(HostileInput, TaskCountsAtAndOverTheLimit) {
  // 4096 tasks once passed the loader and then died in bad_alloc building 2 × 8.6 GB of move-time
  // tables (exit 1). Every command refuses it with the limit and its reason, before building.
  const std::string at_4096 = write("n4096.json", config_with_tasks(4096).dump());
  for (const std::string& command : kConfigCommands)
    expect_input_error(command + " " + quote(at_4096),
                       {at_4096, "/tasks: too many tasks", "at most 1024", "1 GiB"});
  expect_input_error("evaluate " + quote(at_4096) + " " + quote(good_schedule_file()),
                     {at_4096, "too many tasks"});
  expect_input_error("generate --seed 1 --points 4096",
                     {"number of points", "[2, 1024], got 4096"});
  expect_config_error([](json& j) { j = config_with_tasks(kMaxTasks + 1); },
                      {"/tasks", "too many tasks", "at most 1024"});
  // Exactly at the limit the config loads (the tables it implies fit in kMaxMoveTablesBytes).
  const Cell cell = io::parse_cell_text(config_with_tasks(kMaxTasks).dump(), "n1024.json");
  EXPECT_EQ(cell.tasks.size(), static_cast<std::size_t>(kMaxTasks));
  EXPECT_LE(2 * move_table_bytes(kMaxTasks), kMaxMoveTablesBytes);
  EXPECT_EQ(move_table_bytes(4096), std::size_t{8} * 4096 * 8 * 4096 * 8);  // 8.6 GB
  // A library user who builds a bigger Cell by hand gets an exception, not a bad_alloc.
  Cell bigger = cell;
  bigger.tasks.push_back(bigger.tasks.front());
  bigger.tasks.back().id = kMaxTasks + 1;
  try {
    const Problem problem(bigger);
    ADD_FAILURE() << "a Problem of " << problem.n_tasks() << " tasks was built";
  } catch (const std::length_error& e) {
    EXPECT_NE(std::string(e.what()).find("at most 1024"), std::string::npos) << e.what();
  }
  // The same through parse_cell of an already built document names the count.
  try {
    (void)io::parse_cell(config_with_tasks(5000), "built.json");
    ADD_FAILURE() << "5000 tasks accepted";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("too many tasks: 5000 (at most 1024: the move-time tables"),
        std::string::npos)
        << e.what();
  }
}

TEST_F(HostileInput, HugeSearchIsRefusedBeforeAllocating) {
  expect_config_error(
      [](json& j) {
        j["search"] = {{"population", 1000000}, {"islands", 4096}};
      },
      {"/search", "search is too large", "genes"});
  expect_config_error(
      [](json& j) {
        j["search"] = {{"population", 1e12}};
      },
      {"/search/population", "[2, 1000000]"});
  expect_config_error([](json& j) { j["search"] = {{"islands", 1e9}}; }, {"/search/islands"});
  expect_config_error([](json& j) { j["search"] = {{"threads", -1}}; }, {"/search/threads"});
}

/// {"robots": [{"tour": tour0}, {"tour": []}]}.
json schedule_with_tour(const json& tour0) {
  json r0 = json::object(), r1 = json::object();
  r0["tour"] = tour0;
  r1["tour"] = json::array();
  json s = json::object();
  s["robots"] = json::array({r0, r1});
  return s;
}

/// One visit {"task": task, "config": config}.
json visit(const json& task, const json& config) {
  json v = json::object();
  v["task"] = task;
  v["config"] = config;
  return v;
}

TEST_F(HostileInput, HugeScheduleArrays) {
  // A tour of a hundred thousand visits of one task, and config / task numbers beyond any range.
  json visits = json::array();
  for (int i = 0; i < 100000; ++i) visits.push_back(visit(1, 0));
  std::string path = write("long.json", schedule_with_tour(visits).dump());
  expect_input_error("evaluate " + quote(facing_pumas()) + " " + quote(path),
                     {path, "/robots/0/tour/1", "visited twice"});
  path = write("config.json", schedule_with_tour(json::array({visit(1, 1099511627776ULL)})).dump());
  expect_input_error("evaluate " + quote(facing_pumas()) + " " + quote(path),
                     {"/robots/0/tour/0/config"});
  path = write("task.json", schedule_with_tour(json::array({visit(1e300, 0)})).dump());
  expect_input_error("evaluate " + quote(facing_pumas()) + " " + quote(path),
                     {"/robots/0/tour/0/task"});
}

// ---------------------------------------------------------------------------------------------
// Objective overflow

TEST(PenalisedObjective, SaturatesInsteadOfOverflowing) {
  // Below saturation it is Eq. 7 bit for bit.
  EXPECT_EQ(penalised_objective(5.0, 0, 12.5), 12.5);
  EXPECT_EQ(penalised_objective(5.0, 1, 12.5), std::exp(5.0) * 12.5);
  EXPECT_EQ(penalised_objective(5.0, 100, 12.5), std::exp(500.0) * 12.5);
  EXPECT_EQ(penalised_objective(0.0, 7, 12.5), 12.5);
  // exp(5·142) alone overflows a double; such counts, a huge ct, or a huge T saturate.
  ASSERT_TRUE(std::isinf(std::exp(5.0 * 142)));
  EXPECT_EQ(penalised_objective(5.0, 142, 12.5), kMaxObjective);
  EXPECT_EQ(penalised_objective(5.0, std::numeric_limits<int>::max(), 12.5), kMaxObjective);
  EXPECT_EQ(penalised_objective(1e308, 3, 12.5), kMaxObjective);
  EXPECT_EQ(penalised_objective(5.0, 0, std::numeric_limits<double>::infinity()), kMaxObjective);
  EXPECT_EQ(penalised_objective(5.0, 1, 1e299), kMaxObjective);
  // T = 0 with penalties saturates (it would otherwise beat every real schedule), never 0·∞.
  EXPECT_EQ(penalised_objective(5.0, 1000, 0.0), kMaxObjective);
  EXPECT_EQ(penalised_objective(5.0, 1, 0.0), kMaxObjective);
  EXPECT_EQ(penalised_objective(5.0, 0, 0.0), 0.0);
  EXPECT_EQ(penalised_objective(0.0, 3, 0.0), 0.0);  // ct = 0: penalties count for nothing
  // Monotone in the penalty count, finite everywhere: ordering by E stays sound.
  double previous = 0.0;
  for (int k = 0; k < 400; ++k) {
    const double e = penalised_objective(5.0, k, 12.5);
    EXPECT_TRUE(std::isfinite(e)) << k;
    EXPECT_GE(e, previous) << k;
    previous = e;
  }
  // Sums of a million saturated objectives (population means) stay finite.
  EXPECT_TRUE(std::isfinite(kMaxObjective * 1e6));
}

TEST_F(HostileInput, HugePenaltyGivesANumberNotNull) {
  // Task 4 stands behind robot left, beyond robot right's reach; a schedule that gives it to
  // right pays the penalty once, and e^1000 overflows.
  json j = good_config();
  j["tasks"].push_back({{"id", 4}, {"xyz", {-0.5, 0.0, 0.4}}});
  j["collision"] = {{"penalty", 1000}};
  const std::string config = write("penalty.json", j.dump());
  const Problem problem(io::load_cell(config));
  ASSERT_FALSE(problem.robot(1).reachable(3));
  ASSERT_TRUE(problem.robot(0).reachable(3));
  Chromosome c;
  c.seq = {0, 1, 2, 3};
  c.cfg = {0, 0, 0, 0};
  c.split = {1, 0};  // N1 = 2: left takes tasks 1, 2; right takes 3, 4
  const Schedule s = decode(problem, c);
  const Evaluation e = BatchEvaluator(problem).evaluate(s);
  ASSERT_EQ(e.unreachable, 1);
  EXPECT_EQ(e.objective, kMaxObjective);
  const std::string schedule = write("s.json", io::result_to_json(problem, s, e, {}).dump());
  const CliResult r = run("evaluate " + quote(config) + " " + quote(schedule));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json out = json::parse(r.out);
  ASSERT_TRUE(out["objective"].is_number()) << out["objective"];
  EXPECT_EQ(out["objective"].get<double>(), kMaxObjective);
}

// ---------------------------------------------------------------------------------------------
// Geometry that cannot be served

TEST_F(HostileInput, TaskAtTheBaseOrigin) {
  expect_config_error(
      [](json& j) {
        j["tasks"][1]["xyz"] = {0, 0, 0};
      },
      {"/tasks/1", "task id 2", "inside the base column of robot left"});
  expect_config_error(
      [](json& j) {
        j["tasks"][0]["xyz"] = {1.2, 0.05, 0.3};
      },
      {"/tasks/0", "task id 1", "inside the base column of robot right"});
  // On top of the column (inside its rounded end at the shoulder height c1 = 0.672 m).
  expect_config_error(
      [](json& j) {
        j["tasks"][2]["xyz"] = {0, 0, 0.70};
      },
      {"/tasks/2", "inside the base column of robot left"});
}

TEST_F(HostileInput, ZeroJointSpeeds) {
  expect_config_error([](json& j) { j["robots"][0]["joint_speed_deg_s"] = {0, 0, 0, 0, 0, 0}; },
                      {"/robots/0/joint_speed_deg_s/0", "joint speeds must be positive, got 0"});
  expect_config_error(
      [](json& j) { j["robots"][1]["joint_speed_deg_s"] = {110, 87, 138, 306, 292, 0}; },
      {"/robots/1/joint_speed_deg_s/5", "positive"});
  expect_config_error(
      [](json& j) {
        j["robots"][0] = {
            {"name", "left"},
            {"opw",
             {{"a1", 0},
              {"a2", 0.0203},
              {"b", -0.15005},
              {"c1", 0.67183},
              {"c2", 0.4318},
              {"c3", 0.4318},
              {"c4", 0}}},
            {"joint_limits_deg",
             {{-160, 160}, {-45, 225}, {-225, 45}, {-110, 170}, {-100, 100}, {-266, 266}}},
            {"joint_speed_deg_s", {110, 87, 0, 306, 292, 329}}};
      },
      {"/robots/0/joint_speed_deg_s/2", "positive"});
}

TEST_F(HostileInput, SpeedsAndDwellsThatWouldMakeTheCycleTimeInfinite) {
  // A subnormal joint speed made τ = Δq/ω infinite, and two dwells of 1e308 s summed to ∞: T and
  // E were written as JSON null. Both are refused with the bound and the reason.
  expect_config_error(
      [](json& j) { j["robots"][0]["joint_speed_deg_s"] = {110, 87, 138, 306, 292, 1e-310}; },
      {"/robots/0/joint_speed_deg_s/5", "too slow", "at least 1e-06 deg/s"});
  expect_config_error(
      [](json& j) { j["robots"][1]["joint_speed_deg_s"] = {1e-7, 87, 138, 306, 292, 329}; },
      {"/robots/1/joint_speed_deg_s/0", "too slow"});
  expect_config_error(
      [](json& j) {
        j["tasks"][0]["dwell_s"] = 1e308;
        j["tasks"][1]["dwell_s"] = 1e308;
      },
      {"/tasks/0/dwell_s", "task id 1", "too long", "at most 1000000 s"});
  // At the bounds the cell loads and its cycle time is finite.
  json j = good_config();
  j["robots"][0]["joint_speed_deg_s"] = {1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6};
  for (json& task : j["tasks"]) task["dwell_s"] = 1e6;
  const Problem problem(io::parse_cell_text(j.dump(), "slow.json"));
  Chromosome c;
  c.seq = {0, 1, 2};
  c.cfg = {0, 0, 0};
  c.split = {1};  // left takes two tasks: one slow move each way
  const Evaluation e = BatchEvaluator(problem, false).evaluate(c);
  EXPECT_TRUE(std::isfinite(e.cycle_time)) << e.cycle_time;
  EXPECT_GT(e.cycle_time, 2e6);
}

TEST_F(HostileInput, BothRobotsAtTheSameBase) {
  expect_config_error(
      [](json& j) {
        j["robots"][1]["base"] = {{"xyz", {0, 0, 0}}};
      },
      {"/robots/1/base", "robots left and right stand too close", "overlapping"});
  // Columns of radius 0.1 m whose axes are 0.15 m apart overlap too.
  expect_config_error(
      [](json& j) {
        j["robots"][1]["base"] = {{"xyz", {0.15, 0, 0}}};
      },
      {"robots left and right", "overlapping"});
  // 0.25 m apart leaves a 0.05 m gap: refused with a 0.1 m clearance, accepted without.
  expect_config_error(
      [](json& j) {
        j["robots"][1]["base"] = {{"xyz", {0, 0.25, 0}}};
        j["collision"] = {{"clearance_m", 0.1}};
      },
      {"robots left and right", "0.05 m apart", "clearance 0.1 m"});
  json j = good_config();
  j["robots"][1]["base"] = {{"xyz", {0, 0.25, 0}}};
  j["collision"] = {{"clearance_m", 0.1}, {"enabled", false}};
  const CliResult r = run("inspect " + quote(write("apart.json", j.dump())));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// ---------------------------------------------------------------------------------------------
// Text

TEST_F(HostileInput, NonUtf8Names) {
  const std::string good = good_config().dump();
  for (const std::string& bad : {std::string("\xFF"), std::string("\xC0\xAF"),
                                 std::string("\xED\xA0\x80"), std::string("caf\xE9")}) {
    std::string text = good;
    text.replace(text.find("\"left\""), 6, "\"" + bad + "\"");
    const std::string path = write("latin1.json", text);
    expect_input_error("inspect " + quote(path), {path, "syntax error", "UTF-8"});
  }
  // A lone surrogate escape is not a character either.
  std::string text = good;
  text.replace(text.find("\"left\""), 6, "\"\\ud800\"");
  expect_input_error("inspect " + quote(write("surrogate.json", text)),
                     {"syntax error", "surrogate"});
  // A NUL escaped in a name is allowed by JSON and harmless.
  text = good;
  text.replace(text.find("\"left\""), 6, "\"le\\u0000ft\"");
  EXPECT_EQ(run("inspect " + quote(write("nul.json", text))).exit_code, 0);
}

TEST_F(HostileInput, NonUtf8FileNameBecomesAValidCellName) {
  // Without "name", the cell is named after the file; a Latin-1 file name must not make the JSON
  // output fail.
  json j = good_config();
  j.erase("name");
  const std::string path = write("caf\xE9.json", j.dump());
  const CliResult r = run("inspect --json " + quote(path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json out = json::parse(r.out);
  EXPECT_EQ(out["cell"].get<std::string>(), "caf\xEF\xBF\xBD");
  // Non-UTF-8 bytes in a schedule file are refused like those in a config.
  const std::string schedule = write("s.json", "{\"robots\": [{\"name\": \"\xFF\"}]}");
  expect_input_error("evaluate " + quote(facing_pumas()) + " " + quote(schedule),
                     {schedule, "UTF-8"});
}

// ---------------------------------------------------------------------------------------------
// Paths

TEST_F(HostileInput, DirectoryAsConfigOrSchedule) {
  const std::string dir = dir_.path().string();
  for (const std::string& command : kConfigCommands)
    expect_input_error(command + " " + quote(dir), {dir, "it is a directory"});
  expect_input_error("evaluate " + quote(dir) + " " + quote(good_schedule_file()),
                     {dir, "it is a directory"});
  expect_input_error("evaluate " + quote(facing_pumas()) + " " + quote(dir),
                     {dir, "it is a directory"});
  expect_input_error("solve " + quote(facing_pumas()) + " --seed-from " + quote(dir),
                     {dir, "it is a directory"});
  expect_input_error("inspect /dev/null", {"/dev/null", "not a regular file"});
  expect_input_error("inspect ''", {"cannot read"});
}

TEST_F(HostileInput, UnwritableOut) {
  const std::string schedule = good_schedule_file();
  const std::string config = write("small.json", good_config().dump());
  // Every command that takes --out (and solve's --history), each with a search small enough that
  // a command which checked its output only at the end would still end quickly.
  const std::vector<std::string> commands = {
      "generate --points 4 --seed 1",
      "evaluate " + quote(facing_pumas()) + " " + quote(schedule),
      "solve " + quote(config) + " --generations 2 --population 8 --quiet",
      "exact " + quote(config) + " --budget 5",
      "two-phase " + quote(config),
  };
  const std::string missing_dir = (dir_ / "no" / "such" / "dir" / "out.json").string();
  const std::string existing_file = write("existing.json", "{}");
  const std::string below_file = existing_file + "/out.json";
  const std::vector<std::string> outs = {"/proc/x/y",
                                         "/proc/cellsched.json",
                                         missing_dir,
                                         dir_.path().string(),
                                         "/dev/null/x",
                                         below_file,
                                         "."};
  for (const std::string& command : commands) {
    for (const std::string& out : outs)
      expect_input_error(command + " --out " + quote(out), {out, "cannot write"});
  }
  const std::string result = (dir_ / "result.json").string();
  for (const std::string& out : outs) {
    expect_input_error("solve " + quote(config) + " --generations 2 --population 8 --quiet --out " +
                           quote(result) + " --history " + quote(out),
                       {out, "cannot write"});
  }
  // Nothing written and nothing half-written left behind: the scratch directory holds only the
  // files this test made.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_.path()))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"existing.json", "schedule.json", "small.json"}));
  EXPECT_EQ(test::read_file(existing_file), "{}");
  // The good paths work, so the failures above are about the paths.
  for (const std::string& command : commands) {
    const CliResult r = run(command + " --out " + quote(result));
    EXPECT_EQ(r.exit_code, 0) << command << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << command;
    EXPECT_TRUE(fs::is_regular_file(result)) << command;
    fs::remove(result);
  }
}

// ---------------------------------------------------------------------------------------------
// Fuzzer inputs: the seed corpus and every input that once crashed a fuzzer.

std::vector<fs::path> files_under(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path());
  return out;
}

TEST(FuzzInputs, ConfigsAreLoadedOrRefusedWithInputError) {
  const fs::path root(CELLSCHED_SOURCE_DIR);
  std::size_t n = 0;
  for (const fs::path& dir :
       {root / "fuzz" / "corpus" / "config", root / "fuzz" / "regressions" / "config"}) {
    for (const fs::path& p : files_under(dir)) {
      ++n;
      try {
        (void)io::parse_cell_text(test::read_file(p), p.string());
      } catch (const InputError&) {
      }  // any other exception fails the test
    }
  }
  EXPECT_GT(n, 0u) << "no seed configs under fuzz/corpus/config";
}

TEST(FuzzInputs, SchedulesAreReadOrRefusedWithInputError) {
  const fs::path root(CELLSCHED_SOURCE_DIR);
  std::vector<std::unique_ptr<Problem>> problems;
  for (const char* name : {"facing_pumas.json", "mixed_cell.json"})
    problems.push_back(
        std::make_unique<Problem>(io::load_cell((root / "configs" / name).string())));
  std::size_t n = 0, accepted = 0;
  for (const fs::path& dir :
       {root / "fuzz" / "corpus" / "schedule", root / "fuzz" / "regressions" / "schedule"}) {
    for (const fs::path& p : files_under(dir)) {
      ++n;
      json j;
      try {
        j = io::parse_json_text(test::read_file(p), p.string());
      } catch (const InputError&) {
        continue;
      }
      for (const auto& problem : problems) {
        try {
          const Schedule s = io::read_schedule(*problem, j, p.string());
          (void)BatchEvaluator(*problem).evaluate(s);
          ++accepted;
        } catch (const InputError&) {
        }
      }
    }
  }
  EXPECT_GT(n, 0u) << "no seed schedules under fuzz/corpus/schedule";
  EXPECT_GT(accepted, 0u) << "no seed schedule is valid for either cell";
}

}  // namespace
}  // namespace cellsched
