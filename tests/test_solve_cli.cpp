// End-to-end: `cellsched solve` as a user runs it — the paper's cells, determinism over thread
// counts, stopping rules, interruption by signals, seeding and bad input.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellsched/io/config.hpp"
#include "cellsched/kinematics.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using test::config_path;
using test::read_file;

using test::shell_quote;

/// The result without the fields that legitimately depend on the machine: thread count and
/// wall-clock figures.
std::string without_timing(json j) {
  j["search"].erase("threads");
  j["search"].erase("wall_time_s");
  j["search"].erase("members_per_s");
  return j.dump();
}

class SolveCli : public ::testing::Test {
 protected:
  fs::path file(const std::string& name) const { return dir_ / name; }

  test::CliResult cli(const std::string& args) const { return test::run_cli(args, dir_.path()); }

  /// Runs solve and returns its result JSON (from --out), expecting success.
  json solve(const std::string& args, const std::string& name = "result.json") const {
    const fs::path out = file(name);
    const test::CliResult r = cli("solve " + args + " --out '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty());
    return json::parse(read_file(out));
  }

  /// Spawns solve in the background with stderr to a file; waits until it reports progress,
  /// sends `sig`, and returns the exit code (or −1 if it did not exit normally).
  int solve_and_signal(const std::string& config, const fs::path& out, int sig) const {
    const fs::path err = file("signal.stderr");
    fs::remove(err);  // no progress lines of an earlier run
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 2);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::execl(CELLSCHED_CLI, CELLSCHED_CLI, "solve", config.c_str(), "--out", out.c_str(),
              "--generations", "100000000", "--population", "40", "--migration-interval", "2",
              "--threads", "1", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Wait for the second progress line: the search is running and the handler is installed.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    for (;;) {
      const std::string text = read_file(err);
      std::size_t lines = 0;
      for (std::size_t at = text.find("gen "); at != std::string::npos;
           at = text.find("gen ", at + 1))
        ++lines;
      if (lines >= 2 || std::chrono::steady_clock::now() > deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  test::TempDir dir_{"cellsched-solve"};
};

TEST(PaperCells, EveryTaskIsReachableByBothRobots) {
  for (const char* name : {"paper_case1.json", "paper_case2.json", "paper_case3.json"}) {
    const Cell cell = io::load_cell(config_path(name));
    ASSERT_EQ(cell.robots.size(), 2u) << name;
    for (const Robot& r : cell.robots) {
      EXPECT_EQ(r.model.name, "puma560") << name;
      for (const Task& t : cell.tasks) {
        const IkSolutions s = ik(r.model, task_in_base(r, t));
        int valid = 0;
        for (bool v : s.valid) valid += v;
        EXPECT_GE(valid, 1) << name << ": task " << t.id << ", robot " << r.name;
      }
    }
    EXPECT_NE(cell.name.find("paper publishes no coordinates"), std::string::npos) << name;
  }
  EXPECT_EQ(io::load_cell(config_path("paper_case1.json")).tasks.size(), 8u);
  EXPECT_EQ(io::load_cell(config_path("paper_case2.json")).tasks.size(), 12u);
  EXPECT_EQ(io::load_cell(config_path("paper_case3.json")).tasks.size(), 11u);
}

TEST_F(SolveCli, PaperPresetOnCaseTwoIsConfirmedByEvaluate) {
  const std::string config = config_path("paper_case2.json");
  for (const char* islands : {"1", "4"}) {
    const json r = solve(shell_quote(config) + " --preset paper --islands " + islands);
    EXPECT_EQ(r["format"], "cellsched.result/1");
    EXPECT_EQ(r["status"], "completed");
    EXPECT_EQ(r["search"]["solver"], "ga");
    EXPECT_EQ(r["search"]["preset"], "paper");
    EXPECT_EQ(r["search"]["population"], 150);
    EXPECT_EQ(r["search"]["generations"], 400);
    EXPECT_EQ(r["search"]["islands"], std::stoi(islands));
    EXPECT_EQ(r["history"].size(), 401u);
    EXPECT_EQ(r["history"][400]["island_best"].size(),
              static_cast<std::size_t>(std::stoi(islands)));
    EXPECT_EQ(r["search"]["evaluations"].get<long>() + r["search"]["cache_hits"].get<long>(),
              std::stol(islands) * 150 * 401);
    const test::CliResult check =
        cli("evaluate '" + config + "' '" + file("result.json").string() + "'");
    ASSERT_EQ(check.exit_code, 0) << check.err;
    const json e = json::parse(check.out);
    EXPECT_EQ(e["objective"], r["objective"]);
    EXPECT_EQ(e["collisions"], r["collisions"]);
    EXPECT_EQ(e["collisions"], 0) << "the paper preset finds a collision-free schedule";
    EXPECT_EQ(e["unreachable"], 0);
  }
}

TEST_F(SolveCli, ByteIdenticalForOneTwoAndEightThreads) {
  const std::string args = shell_quote(config_path("paper_case3.json")) +
                           " --islands 3 --population 30 --generations 24 --migration-interval 5 "
                           "--migrants 4 --seed 9 --quiet --threads ";
  const json one = solve(args + "1", "one.json");
  const json two = solve(args + "2", "two.json");
  const json eight = solve(args + "8", "eight.json");
  EXPECT_EQ(without_timing(one), without_timing(two));
  EXPECT_EQ(without_timing(one), without_timing(eight));
  EXPECT_EQ(one["search"]["threads"], 1);
  // A different seed searches differently.
  const json other = solve(shell_quote(config_path("paper_case3.json")) +
                               " --islands 3 --population 30 --generations 24 --seed 10 --quiet",
                           "other.json");
  EXPECT_NE(one["history"][0]["mean"], other["history"][0]["mean"]);
}

TEST_F(SolveCli, MemeticAndMixedPresetsByteIdenticalForOneTwoAndEightThreads) {
  for (const std::string presets :
       {"--preset memetic --certify-share 0",
        "--preset memetic --certify-share 0 --island-presets paper,memetic"}) {
    const std::string args = shell_quote(config_path("paper_case3.json")) + " " + presets +
                             " --islands 3 --population 10 --generations 6 --migration-interval 3 "
                             "--migrants 3 --seed 4 --quiet --threads ";
    const json one = solve(args + "1", "m_one.json");
    const json two = solve(args + "2", "m_two.json");
    const json eight = solve(args + "8", "m_eight.json");
    EXPECT_EQ(without_timing(one), without_timing(two)) << presets;
    EXPECT_EQ(without_timing(one), without_timing(eight)) << presets;
    EXPECT_EQ(one["search"]["preset"], "memetic");
    EXPECT_GT(one["search"]["local_search"]["accepted"].get<long long>(), 0);
  }
  const json mixed =
      solve(shell_quote(config_path("paper_case1.json")) +
                " --island-presets paper,memetic --islands 2 --population 10 --migrants 3 "
                "--generations 3 --quiet",
            "mixed.json");
  EXPECT_EQ(mixed["search"]["island_presets"], json({"paper", "memetic"}));
}

TEST_F(SolveCli, MemeticFromTheConfigAndWithEveryStoppingRule) {
  json cell = json::parse(read_file(config_path("paper_case1.json")));
  // certify_share 0: the GA itself, not exact's certification first (MODEL.md §6a).
  cell["search"] = {{"preset", "memetic"}, {"generations", 5}, {"certify_share", 0}};
  const fs::path config = file("memetic_cell.json");
  std::ofstream(config) << cell.dump();
  const json r = solve(shell_quote(config.string()) + " --quiet", "from_config.json");
  EXPECT_EQ(r["search"]["preset"], "memetic");
  EXPECT_EQ(r["search"]["population"], 25) << "the preset's default population";
  EXPECT_EQ(r["search"]["generations"], 5) << "a field given in the config wins over the preset";
  // Stopping rules and seeding work as for the paper preset.
  const json target = solve(shell_quote(config_path("paper_case1.json")) +
                                " --preset memetic --certify-share 0 --target 100 --quiet",
                            "target.json");
  EXPECT_EQ(target["status"], "target_reached");
  const json timed = solve(shell_quote(config_path("paper_case1.json")) +
                               " --preset memetic --certify-share 0 --generations 100000000 "
                               "--time-limit 0.3 --quiet",
                           "timed.json");
  EXPECT_EQ(timed["status"], "time_limit");
  const json stalled = solve(shell_quote(config_path("paper_case1.json")) +
                                 " --preset memetic --certify-share 0 --stall 2 --quiet",
                             "stalled.json");
  EXPECT_EQ(stalled["status"], "stalled");
  const fs::path csv = file("memetic_history.csv");
  const json seeded = solve(shell_quote(config_path("paper_case1.json")) + " --preset memetic " +
                                "--certify-share 0 --generations 2 --quiet --seed-from " +
                                shell_quote(file("stalled.json").string()) + " --history " +
                                shell_quote(csv.string()),
                            "seeded.json");
  EXPECT_LE(seeded["objective"].get<double>(), stalled["objective"].get<double>() + 1e-12);
  EXPECT_TRUE(fs::exists(csv));
}

TEST_F(SolveCli, MemeticCertifiesASmallCellFirstAndSkipsTheGa) {
  // paper_case1 is within exact's limits: the memetic preset's certification first (model.md
  // §6a) certifies its optimum, and no generation runs.
  const std::string config = shell_quote(config_path("paper_case1.json"));
  const json one = solve(config + " --preset memetic --threads 1 --quiet", "cert1.json");
  const json two = solve(config + " --preset memetic --threads 2 --quiet", "cert2.json");
  EXPECT_EQ(one["robots"].dump(), two["robots"].dump());
  for (const json* r : {&one, &two}) {
    EXPECT_TRUE((*r)["search"]["certified"].get<bool>());
    EXPECT_EQ((*r)["search"]["certify"]["stop_reason"], "optimal");
    EXPECT_EQ((*r)["search"]["generations"], 0);
    EXPECT_EQ((*r)["status"], "completed");
    EXPECT_EQ((*r)["collisions"], 0);
  }
  // The same optimum as `exact`, and no GA run of this cell ends below it.
  const test::CliResult ex =
      cli("exact " + config + " --threads 2 --out " + shell_quote(file("exact.json").string()));
  ASSERT_EQ(ex.exit_code, 0) << ex.err;
  const json exact = json::parse(read_file(file("exact.json")));
  ASSERT_TRUE(exact["search"]["certified"].get<bool>());
  EXPECT_NEAR(one["objective"].get<double>(), exact["objective"].get<double>(), 1e-9);
  const json ga =
      solve(config + " --preset memetic --certify-share 0 --generations 20 --quiet", "ga.json");
  EXPECT_FALSE(ga["search"].contains("certify"));
  EXPECT_FALSE(ga["search"].contains("certified"));
  EXPECT_EQ(ga["search"]["generations"], 20);
  EXPECT_GE(ga["objective"].get<double>(), one["objective"].get<double>() * (1 - 1e-12));
  // The paper preset does not certify unless asked.
  const json paper = solve(config + " --generations 2 --quiet", "paper.json");
  EXPECT_FALSE(paper["search"].contains("certify"));
  EXPECT_EQ(paper["search"]["certify_share"], 0.0);
}

TEST_F(SolveCli, CertificationIsSkippedWhereExactCannotRunAndTheGaGoesOn) {
  // 30 tasks: beyond exact's 24. A work budget too small to certify: the GA runs after it.
  const test::CliResult gen = cli("generate --points 30 --seed 4 --layout facing --out " +
                                  shell_quote(file("c30.json").string()));
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  const json big = solve(shell_quote(file("c30.json").string()) +
                             " --preset memetic --generations 2 --population 4 --quiet",
                         "big.json");
  EXPECT_FALSE(big["search"]["certified"].get<bool>());
  EXPECT_FALSE(big["search"]["certify"]["ran"].get<bool>());
  EXPECT_NE(big["search"]["certify"]["skipped"].get<std::string>().find("30 tasks"),
            std::string::npos);
  EXPECT_EQ(big["search"]["generations"], 2);
  // mixed layout, N = 12: exact needs more than 256 schedules; 1e-4 of the work budget is 400,
  // so it stops there (on a batch boundary) and the GA runs its generations, on any thread count.
  ASSERT_EQ(cli("generate --points 12 --seed 2 --layout mixed --out " +
                shell_quote(file("c12.json").string()))
                .exit_code,
            0);
  const std::string c12 = shell_quote(file("c12.json").string()) +
                          " --preset memetic --certify-share 0.0001 --generations 3 --quiet";
  const json a = solve(c12 + " --threads 1", "a.json");
  const json b = solve(c12 + " --threads 2", "b.json");
  for (const json* r : {&a, &b}) {
    EXPECT_TRUE((*r)["search"]["certify"]["ran"].get<bool>());
    EXPECT_EQ((*r)["search"]["certify"]["stop_reason"], "budget");
    EXPECT_EQ((*r)["search"]["certify"]["max_schedules"], 400);
    EXPECT_EQ((*r)["search"]["generations"], 3);
  }
  EXPECT_EQ(a["search"]["certify"]["schedules_checked"],
            b["search"]["certify"]["schedules_checked"]);
  EXPECT_EQ(a["robots"].dump(), b["robots"].dump());
}

TEST_F(SolveCli, StdoutHistoryCsvAndQuiet) {
  const fs::path csv = file("history.csv");
  const test::CliResult r =
      cli("solve '" + config_path("paper_case1.json") +
          "' --population 20 --generations 7 --islands 2 --quiet --history '" + csv.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "--quiet: " << r.err;
  const json result = json::parse(r.out);
  EXPECT_EQ(result["history"].size(), 8u);
  std::istringstream lines(read_file(csv));
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "generation,evaluations,cache_hits,best,mean,island_0_best,island_0_mean,island_1_best,"
            "island_1_mean");
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 8);

  const test::CliResult loud =
      cli("solve '" + config_path("paper_case1.json") + "' --population 20 --generations 7");
  ASSERT_EQ(loud.exit_code, 0);
  EXPECT_CONTAINS(loud.err, "gen      0/7");
  EXPECT_CONTAINS(loud.err, "collisions");
  EXPECT_CONTAINS(loud.err, "eval/s");
  EXPECT_CONTAINS(loud.err, "remaining");
  EXPECT_CONTAINS(loud.err, "completed after 7 generations");
  EXPECT_CONTAINS(loud.err, "left");
}

TEST_F(SolveCli, StoppingRulesSetTheStatus) {
  const std::string config =
      shell_quote(config_path("paper_case1.json")) + " --population 20 --quiet ";
  const json target = solve(config + "--target 1e300");
  EXPECT_EQ(target["status"], "target_reached");
  EXPECT_EQ(target["search"]["generations"], 0);
  const json stalled = solve(config + "--generations 100000 --stall 5");
  EXPECT_EQ(stalled["status"], "stalled");
  EXPECT_EQ(
      stalled["search"]["generations"].get<int>() - stalled["search"]["best_generation"].get<int>(),
      5);
  const json timed = solve(config + "--generations 100000000 --time-limit 0.3");
  EXPECT_EQ(timed["status"], "time_limit");
  EXPECT_GE(timed["search"]["wall_time_s"].get<double>(), 0.3);
}

TEST_F(SolveCli, SigintAndSigtermWriteTheBestSoFarAndExit130) {
  const std::string config = config_path("paper_case1.json");
  for (int sig : {SIGINT, SIGTERM}) {
    const fs::path out = file("interrupted.json");
    fs::remove(out);
    EXPECT_EQ(solve_and_signal(config, out, sig), 130) << "signal " << sig;
    ASSERT_TRUE(fs::exists(out));
    const json r = json::parse(read_file(out));
    EXPECT_EQ(r["status"], "interrupted");
    EXPECT_EQ(r["search"]["status"], "interrupted");
    EXPECT_GT(r["search"]["generations"].get<int>(), 0);
    const test::CliResult check = cli("evaluate '" + config + "' '" + out.string() + "'");
    ASSERT_EQ(check.exit_code, 0) << check.err;
    EXPECT_EQ(json::parse(check.out)["objective"], r["objective"]);
  }
}

TEST_F(SolveCli, SeedFromAPreviousResult) {
  const std::string config =
      shell_quote(config_path("paper_case2.json")) + " --population 40 --quiet ";
  const json first = solve(config + "--generations 30 --seed 3", "first.json");
  // Generation 0 of an unrelated seed already holds the previous best (10 % of it are copies).
  const json seeded =
      solve(config + "--generations 0 --seed 4 --seed-from '" + file("first.json").string() + "'",
            "seeded.json");
  EXPECT_LE(seeded["objective"].get<double>(), first["objective"].get<double>());
  EXPECT_EQ(seeded["search"]["seeded_from"], file("first.json").string());
}

TEST_F(SolveCli, BadInputExitsWithCodeTwoAndNothingOnStdout) {
  const std::string config = shell_quote(config_path("paper_case1.json")) + "";
  const fs::path out = file("never.json");
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"solve '" + file("missing.json").string() + "'", "missing.json"},
      {"solve " + config + " --population 1",
       "--population: expected an integer in [2, 1000000], got 1"},
      {"solve " + config + " --islands 0", "--islands: expected an integer in [1, 4096], got 0"},
      {"solve " + config + " --crossover-rate 2",
       "--crossover-rate: expected a number in [0, 1], got 2"},
      // A value the command line makes wrong, of a key it did not give, names the config's key.
      {"solve " + config + " --islands 2 --population 10",
       config_path("paper_case1.json") +
           ": /search/migrants: 15 exceed the population of an island (10)"},
      {"solve " + config + " --islands 2 --migrants 500 --population 20", "--migrants: 500 exceed"},
      {"solve " + config + " --topology star", "--topology"},
      {"solve " + config + " --preset fancy", "--preset"},
      {"solve " + config + " --island-presets paper,fancy", "--island-presets"},
      {"solve " + config + " --log-level chatty", "--log-level"},
      {"solve " + config + " --generations many", "--generations"},
      {"solve " + config + " --seed-from '" + file("missing.json").string() + "'", "missing.json"},
      {"solve " + config + " --seed-from '" + config_path("paper_case2.json") + "'",
       "paper_case2.json"},
  };
  for (const Case& c : cases) {
    const test::CliResult r = cli(c.args + " --out '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
    EXPECT_CONTAINS(r.err, c.message);
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // A result of another cell does not seed this one.
  const json other = solve(
      shell_quote(config_path("paper_case2.json")) + " --population 10 --generations 1 --quiet",
      "case2.json");
  const test::CliResult wrong =
      cli("solve " + config + " --seed-from '" + file("case2.json").string() + "'");
  EXPECT_EQ(wrong.exit_code, 2) << wrong.err;
  EXPECT_CONTAINS(wrong.err, "case2.json");
  // A config value that only the command line makes wrong is reported at its JSON path.
  json cell = json::parse(read_file(config_path("paper_case1.json")));
  cell["search"]["islands"] = 2;
  cell["search"]["migrants"] = 15;
  std::ofstream(file("two_islands.json")) << cell.dump();
  const test::CliResult small =
      cli("solve '" + file("two_islands.json").string() + "' --population 10");
  EXPECT_EQ(small.exit_code, 2);
  EXPECT_TRUE(small.out.empty());
  EXPECT_CONTAINS(small.err,
                  "two_islands.json: /search/migrants: 15 exceed the population of an "
                  "island (10)");
}

}  // namespace
}  // namespace cellsched
