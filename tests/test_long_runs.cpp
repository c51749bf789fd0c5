// Long runs that stay small (docs/model.md §8 "History", §9): the bounded history keeps every
// improvement and the same rows whatever checkpoints came between; a finished run's final
// checkpoint extends to a larger budget with exactly the uninterrupted longer run's result; the
// checkpoint does not grow with the generations run.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/history.hpp"
#include "cellsched/ga/state.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/problem.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// A run's rows: best-ever falling at random generations (about one in `every`).
std::vector<ga::GenerationRecord> random_rows(int generations, int every, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<ga::GenerationRecord> rows;
  double best = 1e6;
  for (int g = 0; g <= generations; ++g) {
    if (g > 0 && static_cast<int>(rng() % static_cast<unsigned>(every)) == 0) best *= 0.999;
    ga::GenerationRecord r;
    r.generation = g;
    r.best = best;
    r.mean = best + static_cast<double>(rng() % 1000);
    rows.push_back(r);
  }
  return rows;
}

std::vector<int> generations_of(const ga::BoundedHistory& h) {
  std::vector<int> out;
  for (const ga::GenerationRecord& r : h.rows()) out.push_back(r.generation);
  return out;
}

TEST(BoundedHistory, KeepsEveryImprovementTheFirstAndTheLastRowWithinTheBound) {
  for (const int generations : {10, 999, 1999, 2000, 2001, 50000, 200000}) {
    const std::vector<ga::GenerationRecord> rows = random_rows(generations, 300, 7);
    ga::BoundedHistory h;
    for (const ga::GenerationRecord& r : rows) h.push(r);
    ASSERT_LE(h.rows().size(), ga::BoundedHistory::kMaxRows) << generations;
    if (generations < 2000) {
      EXPECT_EQ(h.rows().size(), rows.size()) << "short runs keep every row";
      continue;
    }
    const std::vector<int> kept = generations_of(h);
    EXPECT_EQ(kept.front(), 0);
    EXPECT_EQ(kept.back(), generations);
    for (int g = 1; g <= generations; ++g) {
      if (rows[g].best < rows[g - 1].best) {
        EXPECT_TRUE(std::binary_search(kept.begin(), kept.end(), g)) << "improvement at " << g;
      }
    }
    // Evenly thinned: every multiple of the stride is there.
    for (int g = 0; g <= generations; g += h.stride())
      EXPECT_TRUE(std::binary_search(kept.begin(), kept.end(), g)) << g;
    EXPECT_GE(kept.size(), ga::BoundedHistory::kMaxRows / 4) << "thinned no more than needed";
  }
}

TEST(BoundedHistory, ImprovingEveryGenerationStillStaysBounded) {
  const std::vector<ga::GenerationRecord> rows = random_rows(30000, 1, 3);
  ga::BoundedHistory h;
  for (const ga::GenerationRecord& r : rows) h.push(r);
  EXPECT_LE(h.rows().size(), ga::BoundedHistory::kMaxRows);
  EXPECT_EQ(h.rows().back().generation, 30000);
  EXPECT_EQ(h.rows().front().generation, 0);
}

TEST(BoundedHistory, ASavedAndRestoredHistoryKeepsTheRowsOfTheUninterruptedOne) {
  const std::vector<ga::GenerationRecord> rows = random_rows(60000, 150, 11);
  ga::BoundedHistory whole;
  for (const ga::GenerationRecord& r : rows) whole.push(r);
  for (const int split : {0, 1, 1500, 2001, 4097, 33333, 59999}) {
    ga::BoundedHistory first;
    for (int g = 0; g <= split; ++g) first.push(rows[g]);
    std::vector<bool> flags;
    for (std::size_t i = 0; i < first.rows().size(); ++i) flags.push_back(first.improvement(i));
    ga::BoundedHistory second;
    ASSERT_TRUE(second.restore(first.rows(), flags, first.stride())) << split;
    for (int g = split + 1; g <= 60000; ++g) second.push(rows[g]);
    EXPECT_EQ(generations_of(second), generations_of(whole)) << "split after " << split;
    EXPECT_EQ(second.stride(), whole.stride());
  }
  ga::BoundedHistory bad;
  EXPECT_FALSE(bad.restore(whole.rows(), std::vector<bool>(whole.rows().size()), 3));
  EXPECT_FALSE(bad.restore(whole.rows(), std::vector<bool>(whole.rows().size()), 1))
      << "a thinned set lacks rows of the stride-1 grid";
}

TEST(BoundedHistory, ACheckpointWithEveryRowIsThinnedOnReadingAsTheRunWouldHave) {
  // Checkpoints written before the history was bounded hold every row and no history_stride.
  const Problem problem(generate_cell(9, 3, "facing"));
  const BatchEvaluator evaluator(problem);
  ga::SearchSettings o;
  o.seed = 11;
  o.ga.population = 8;
  o.islands = 2;
  o.migrants = 2;
  o.migration_interval = 5;
  o.stopping.generations = 2600;
  std::vector<ga::GenerationRecord> every_row;
  json saved;
  int boundaries = 0;
  ga::RunControl control;
  control.on_generation = [&](const ga::GenerationRecord& r) { every_row.push_back(r); };
  control.checkpoint_due = [&](double) { return ++boundaries == 420; };  // after generation 2100
  control.on_checkpoint = [&](const json& state) {
    if (saved.is_null()) saved = state;
  };
  const ga::SearchResult whole = ga::Archipelago(evaluator, o).run(control);
  ASSERT_EQ(saved["done"], 2100);
  ASSERT_EQ(every_row.size(), 2601u);
  json old = saved;
  old.erase("history_stride");
  old["history"] = json::array();
  for (int g = 0; g <= 2100; ++g) {
    const ga::GenerationRecord& r = every_row[static_cast<std::size_t>(g)];
    json best = json::array(), mean = json::array();
    for (double v : r.island_best) best.push_back(ga::state::real(v));
    for (double v : r.island_mean) mean.push_back(ga::state::real(v));
    old["history"].push_back({{"generation", g},
                              {"evaluations", r.evaluations},
                              {"cache_hits", r.cache_hits},
                              {"best", ga::state::real(r.best)},
                              {"mean", ga::state::real(r.mean)},
                              {"island_best", best},
                              {"island_mean", mean}});
  }
  ga::Archipelago resumed(evaluator, o);
  resumed.restore(json::parse(old.dump()));
  const ga::SearchResult r = resumed.run();
  EXPECT_EQ(r.best, whole.best);
  ASSERT_EQ(r.history.size(), whole.history.size());
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    EXPECT_EQ(r.history[i].generation, whole.history[i].generation) << i;
    EXPECT_EQ(r.history[i].best, whole.history[i].best) << i;
  }
}

// ---------------------------------------------------------------------------------------------
// The command line: final checkpoints, extending them, sizes.

/// The result without what differs between a run and its resumed twin (threads, clock, the
/// evaluator/cache split of the member counts).
std::string comparable(json j) {
  for (const char* key : {"threads", "wall_time_s", "members_per_s", "evaluations", "cache_hits"})
    j["search"].erase(key);
  for (json& row : j["history"]) {
    row["members"] = row["evaluations"].get<long>() + row["cache_hits"].get<long>();
    row.erase("evaluations");
    row.erase("cache_hits");
  }
  return j.dump();
}

class LongRunCli : public ::testing::Test {
 protected:
  std::string file(const std::string& name) const { return (tmp_.path() / name).string(); }
  /// `solve` of paper case 1 with small islands (about 0.2 ms a generation).
  test::CliResult solve(const std::string& args) const {
    const std::string config = test::config_path("paper_case1.json");
    return test::run_cli("solve '" + config +
                             "' --quiet --population 12 --islands 2 --migrants 3 "
                             "--migration-interval 7 --seed 9 " +
                             args,
                         tmp_.path());
  }
  test::TempDir tmp_{"cellsched-long"};
};

TEST_F(LongRunCli, AFinishedRunWritesItsFinalStateAndExtendsToTheLongerRun) {
  // 1300 is inside an epoch (7 does not divide it): the extended run finishes that epoch first.
  const test::CliResult whole = solve("--generations 2300 --out '" + file("whole.json") + "'");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const test::CliResult first =
      solve("--generations 1300 --checkpoint '" + file("c.ckpt") +
            "' --checkpoint-every 1000 --out '" + file("first.json") + "'");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const json state = json::parse(test::read_file(file("c.ckpt")))["state"];
  EXPECT_EQ(state["done"], 1300) << "the final state, not the last periodic one";
  // The same budget again: the finished result, at once.
  const test::CliResult again = solve("--generations 1300 --resume '" + file("c.ckpt") +
                                      "' --out '" + file("again.json") + "'");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(comparable(json::parse(test::read_file(file("again.json")))),
            comparable(json::parse(test::read_file(file("first.json")))));
  const test::CliResult extended = solve("--generations 2300 --resume '" + file("c.ckpt") +
                                         "' --out '" + file("ext.json") + "'");
  ASSERT_EQ(extended.exit_code, 0) << extended.err;
  const json a = json::parse(test::read_file(file("whole.json")));
  const json b = json::parse(test::read_file(file("ext.json")));
  EXPECT_EQ(a["robots"].dump(), b["robots"].dump()) << "byte-identical schedule";
  EXPECT_EQ(a["objective"].dump(), b["objective"].dump());
  EXPECT_EQ(a["status"], "completed");
  EXPECT_EQ(comparable(a), comparable(b));
  EXPECT_LT(a["history"].size(), 2301u) << "thinned";
  // A smaller budget than the one run is refused.
  const test::CliResult shorter = solve("--generations 1200 --resume '" + file("c.ckpt") + "'");
  EXPECT_EQ(shorter.exit_code, 2);
  EXPECT_CONTAINS(shorter.err, "search.generations was 2300, this run has 1200");
}

TEST_F(LongRunCli, CheckpointAndResultDoNotGrowWithTheGenerationsRun) {
  const test::CliResult short_run = solve("--generations 2000 --checkpoint '" + file("short.ckpt") +
                                          "' --out '" + file("short.json") + "'");
  ASSERT_EQ(short_run.exit_code, 0) << short_run.err;
  const test::CliResult long_run =
      solve("--generations 12000 --checkpoint '" + file("long.ckpt") + "' --out '" +
            file("long.json") + "' --history '" + file("long.csv") + "'");
  ASSERT_EQ(long_run.exit_code, 0) << long_run.err;
  // Without the history (at most 2,000 rows either way) the checkpoint is the same size: the
  // populations, random streams and the epoch's logs.
  const auto rest = [&](const std::string& name) {
    json doc = json::parse(test::read_file(file(name)));
    EXPECT_LE(doc["state"]["history"].size(), 2000u) << name;
    doc["state"].erase("history");
    return static_cast<double>(doc.dump().size());
  };
  EXPECT_LT(rest("long.ckpt"), 1.05 * rest("short.ckpt"));
  EXPECT_LT(fs::file_size(file("long.ckpt")), 2 * fs::file_size(file("short.ckpt")));
  EXPECT_LT(fs::file_size(file("long.json")), 2 * fs::file_size(file("short.json")));
  const json result = json::parse(test::read_file(file("long.json")));
  EXPECT_LE(result["history"].size(), 2000u);
  EXPECT_EQ(result["history"].back()["generation"], 12000);
  // The CSV still has every generation.
  const std::string csv = test::read_file(file("long.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 12001);
}

}  // namespace
}  // namespace cellsched
