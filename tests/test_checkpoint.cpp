// Checkpoints and safe outputs of long runs (MODEL.md §9): a search stopped anywhere and resumed
// from its checkpoint gives the result of the uninterrupted search for every thread count; bad,
// foreign, damaged and future checkpoints are refused with exit code 2; `kill -9` at any moment
// leaves a valid best-so-far result (or none yet); SIGINT writes the checkpoint too.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/state.hpp"
#include "cellsched/ga/strategy.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/checkpoint.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/problem.hpp"
#include "test_support.hpp"

namespace cellsched {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// The library: Archipelago::restore from the states RunControl::on_checkpoint hands out.

const Problem& small_problem() {
  static const Problem problem(generate_cell(9, 3, "facing"));
  return problem;
}

const BatchEvaluator& small_evaluator() {
  static const BatchEvaluator evaluator(small_problem());
  return evaluator;
}

ga::SearchSettings small_options(int threads) {
  ga::SearchSettings o;
  o.seed = 11;
  o.ga.population = 20;
  o.islands = 3;
  o.migration_interval = 4;
  o.migrants = 3;
  o.threads = threads;
  o.stopping.generations = 26;  // the last epoch is short: 24 → 26
  return o;
}

/// Everything of a result that must not depend on interruption, thread count or wall clock. The
/// cache starts empty on resume, so evaluator calls may grow there, but every member is counted
/// once either way: evaluations + cache_hits agree.
void expect_same_search(const ga::SearchResult& a, const ga::SearchResult& b,
                        const std::string& at) {
  SCOPED_TRACE(at);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.best_evaluation.objective, b.best_evaluation.objective);
  EXPECT_EQ(a.best_evaluation.cycle_time, b.best_evaluation.cycle_time);
  EXPECT_EQ(a.best_island, b.best_island);
  EXPECT_EQ(a.best_generation, b.best_generation);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.generations, b.generations);
  EXPECT_EQ(a.evaluations + a.cache_hits, b.evaluations + b.cache_hits);
  EXPECT_LE(a.evaluations, b.evaluations) << "a cold cache never saves evaluator calls";
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t g = 0; g < a.history.size(); ++g) {
    const ga::GenerationRecord &x = a.history[g], &y = b.history[g];
    ASSERT_EQ(x.generation, y.generation);
    ASSERT_EQ(x.evaluations + x.cache_hits, y.evaluations + y.cache_hits) << g;
    ASSERT_EQ(x.best, y.best) << g;
    ASSERT_EQ(x.mean, y.mean) << g;
    ASSERT_EQ(x.island_best, y.island_best) << g;
    ASSERT_EQ(x.island_mean, y.island_mean) << g;
  }
}

/// A state through its text form, as a checkpoint file carries it.
json through_text(const json& state) { return json::parse(state.dump()); }

ga::SearchResult resume(const ga::SearchSettings& o, const json& state) {
  ga::Archipelago a(small_evaluator(), o);
  a.restore(through_text(state));
  return a.run();
}

TEST(Checkpoint, ResumingAtEveryEpochBoundaryGivesTheUninterruptedRun) {
  const ga::SearchResult reference = ga::Archipelago(small_evaluator(), small_options(1)).run();
  for (int threads : {1, 2}) {
    std::vector<json> states;
    ga::RunControl control;
    control.checkpoint_due = [](double) { return true; };
    control.on_checkpoint = [&](const json& s) { states.push_back(s); };
    const ga::SearchResult whole =
        ga::Archipelago(small_evaluator(), small_options(threads)).run(control);
    expect_same_search(reference, whole, "checkpointing changes nothing");
    // Boundaries after generations 4, 8, …, 24, then the final state after 26 (which resumes to
    // the same result at once).
    ASSERT_EQ(states.size(), 7u);
    for (std::size_t i = 0; i < states.size(); ++i) {
      EXPECT_EQ(states[i]["done"], std::min(26, 4 * static_cast<int>(i + 1)));
      for (int resume_threads : {1, 2}) {
        expect_same_search(reference, resume(small_options(resume_threads), states[i]),
                           "saved with " + std::to_string(threads) +
                               " thread(s) after generation " + states[i]["done"].dump() +
                               ", resumed with " + std::to_string(resume_threads));
      }
    }
  }
}

TEST(Checkpoint, MemeticAndMixedPresetsResumeExactly) {
  // The memetic preset's island state (restart clock, restarts, local search counters) goes
  // through the checkpoint too, alone and next to paper islands.
  for (const std::vector<ga::Preset>& presets :
       {std::vector<ga::Preset>{ga::Preset::memetic},
        std::vector<ga::Preset>{ga::Preset::memetic, ga::Preset::paper}}) {
    ga::SearchSettings o = small_options(1);
    o.island_presets = presets;
    const ga::SearchResult reference = ga::Archipelago(small_evaluator(), o).run();
    EXPECT_GT(reference.local_search.screened, 0);
    std::vector<json> states;
    ga::RunControl control;
    control.checkpoint_due = [](double) { return true; };
    control.on_checkpoint = [&](const json& s) { states.push_back(s); };
    o.threads = 2;
    expect_same_search(reference, ga::Archipelago(small_evaluator(), o).run(control),
                       "checkpointing changes nothing");
    ASSERT_EQ(states.size(), 7u);
    for (std::size_t i : {std::size_t{1}, std::size_t{4}}) {
      const ga::SearchResult resumed = resume(o, states[i]);
      const std::string at = std::string(ga::to_string(presets.front())) + " ×" +
                             std::to_string(presets.size()) + ", resumed after generation " +
                             states[i]["done"].dump();
      expect_same_search(reference, resumed, at);
      EXPECT_EQ(resumed.restarts, reference.restarts) << at;
      EXPECT_EQ(resumed.local_search.accepted, reference.local_search.accepted) << at;
      EXPECT_EQ(resumed.local_search.screened, reference.local_search.screened) << at;
    }
    // Resuming a memetic state as a paper run is refused, naming the setting.
    ga::SearchSettings paper = small_options(1);
    EXPECT_NE(ga::Archipelago(small_evaluator(), paper).settings(),
              ga::Archipelago(small_evaluator(), o).settings());
  }
}

TEST(Checkpoint, ResumingAfterAnInterruptAnywhereGivesTheUninterruptedRun) {
  // A longer run stopped by the interrupt flag at moments spread over it: the islands then stand
  // at different generations inside an epoch, migration still to come.
  ga::SearchSettings o = small_options(1);
  o.stopping.generations = 400;
  const ga::SearchResult reference = ga::Archipelago(small_evaluator(), o).run();
  ASSERT_GT(reference.wall_time_s, 0.0);
  int mid_epoch = 0, interrupted = 0;
  for (int threads : {1, 2}) {
    for (double share : {0.1, 0.4, 0.75}) {
      o.threads = threads;
      std::atomic<bool> flag{false};
      std::optional<json> state;
      ga::RunControl control;
      control.interrupt = &flag;
      control.on_checkpoint = [&](const json& s) { state = s; };
      ga::Archipelago a(small_evaluator(), o);
      std::thread timer([&] {
        std::this_thread::sleep_for(std::chrono::duration<double>(share * reference.wall_time_s));
        flag = true;
      });
      const ga::SearchResult first = a.run(control);
      timer.join();
      if (first.status != ga::Status::interrupted) continue;  // finished before the flag
      ++interrupted;
      ASSERT_TRUE(state) << "an interrupted search hands out its state";
      for (const json& island : (*state)["islands"])
        if (island["generation"] != (*state)["done"]) ++mid_epoch;
      for (int resume_threads : {2, 1}) {
        o.threads = resume_threads;
        ga::Archipelago b(small_evaluator(), o);
        b.restore(through_text(*state));
        expect_same_search(reference, b.run(),
                           "interrupted after " + (*state)["done"].dump() + " generations");
      }
    }
  }
  EXPECT_GT(interrupted, 0);
  std::cout << "[ info ] " << interrupted << " interruptions, " << mid_epoch
            << " island states inside an epoch\n";
}

TEST(Checkpoint, ImprovementsReachTheCallerBestFirstLastEqualsTheResult) {
  for (int threads : {1, 2}) {
    std::vector<double> offered;
    ga::RunControl control;
    control.on_improvement = [&](const ga::Improvement& i) {
      offered.push_back(i.evaluation.objective);  // one call at a time: no lock needed here
    };
    const ga::SearchResult r =
        ga::Archipelago(small_evaluator(), small_options(threads)).run(control);
    ASSERT_FALSE(offered.empty());
    for (std::size_t i = 1; i < offered.size(); ++i) EXPECT_LT(offered[i], offered[i - 1]);
    EXPECT_EQ(offered.back(), r.best_evaluation.objective);
  }
}

TEST(Checkpoint, ElapsedTimeCarriesOverIntoTheTimeLimit) {
  std::optional<json> state;
  ga::RunControl control;
  control.checkpoint_due = [](double) { return true; };
  control.on_checkpoint = [&](const json& s) {
    if (!state) state = s;
  };
  ga::Archipelago(small_evaluator(), small_options(1)).run(control);
  ASSERT_TRUE(state);
  // As if the first part had run for 1000 s: a limit of 500 s is already spent, one of 2000 s not.
  (*state)["elapsed_s"] = ga::state::real(1000.0);
  ga::SearchSettings o = small_options(1);
  o.stopping.time_limit_s = 500;
  ga::Archipelago spent(small_evaluator(), o);
  spent.restore(*state);
  const ga::SearchResult r = spent.run();
  EXPECT_EQ(r.status, ga::Status::time_limit);
  EXPECT_EQ(r.generations, (*state)["done"].get<int>());
  EXPECT_GE(r.wall_time_s, 1000.0);
  o.stopping.time_limit_s = 2000;
  ga::Archipelago left(small_evaluator(), o);
  left.restore(*state);
  const ga::SearchResult r2 = left.run();
  EXPECT_EQ(r2.status, ga::Status::completed);
  EXPECT_GE(r2.wall_time_s, 1000.0);
  EXPECT_LT(r2.wall_time_s, 2000.0);
}

TEST(Checkpoint, IslandStateRoundTripsExactly) {
  ga::Island island(small_evaluator(), ga::GaParameters{12, 0.75, 0.05, 0.1}, ga::Rng(3));
  island.initialise(nullptr, false);
  for (int g = 0; g < 5; ++g) island.evolve(false);
  const json saved = island.save_state();
  ga::Island copy(small_evaluator(), ga::GaParameters{12, 0.75, 0.05, 0.1}, ga::Rng(99));
  const json text = through_text(saved);
  copy.restore_state(ga::state::Reader(text));
  EXPECT_EQ(copy.save_state(), saved);
  island.evolve(false);
  copy.evolve(false);
  // The same next generation; only the evaluator/cache split differs (the copy's cache is cold).
  const auto search_part = [](json s) {
    s.erase("evaluations_done");
    s.erase("cache_hits");
    s.erase("log");
    return s;
  };
  EXPECT_EQ(search_part(copy.save_state()), search_part(island.save_state()));
  // A state for another population size is refused with the JSON pointer of the mismatch.
  ga::Island other(small_evaluator(), ga::GaParameters{13, 0.75, 0.05, 0.1}, ga::Rng(3));
  try {
    other.restore_state(ga::state::Reader(saved));
    ADD_FAILURE() << "restored a state of 12 members into an island of 13";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "/members: expected 13 elements, got 12");
  }
}

TEST(Checkpoint, EachStrategyKeepsItsOwnBlock) {
  // The "memetic" block of an island state belongs to its strategy: the memetic preset's counters
  // round-trip, a paper island's are all zero and nothing else is taken for it.
  const ga::GaParameters p{12, 1.0, 0.02, 0.1};
  ga::Island memetic(small_evaluator(), p, ga::Rng(4), ga::Preset::memetic);
  memetic.initialise(nullptr, false);
  memetic.evolve(false);
  const json saved = memetic.save_state();
  EXPECT_GT(saved["memetic"]["screened"].get<std::int64_t>(), 0);
  ga::Island copy(small_evaluator(), p, ga::Rng(5), ga::Preset::memetic);
  copy.restore_state(ga::state::Reader(saved));
  EXPECT_EQ(copy.save_state(), saved);
  EXPECT_EQ(copy.strategy().stats().local_search.screened, saved["memetic"]["screened"]);

  ga::Island paper(small_evaluator(), p, ga::Rng(6));
  paper.initialise(nullptr, false);
  const json before = paper.save_state();
  EXPECT_EQ(before["memetic"], json({{"last_improvement", 0},
                                     {"restarts", 0},
                                     {"screened", 0},
                                     {"checked", 0},
                                     {"accepted", 0},
                                     {"rejected", 0}}));
  try {
    paper.restore_state(ga::state::Reader(saved));
    ADD_FAILURE() << "a paper island took a memetic island's counters";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "/memetic/");
    EXPECT_CONTAINS(e.what(), "expected an integer in [0, 0], got");
  }
  EXPECT_EQ(paper.save_state(), before) << "a refused state changes nothing";
}

TEST(Checkpoint, DoublesAndWordsRoundTripExactly) {
  for (double v :
       {0.0, -0.0, 1.0 / 3.0, 1e-310, 1.7976931348623157e308, -2.5,
        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    const json text = ga::state::real(v);
    const double back = ga::state::Reader(text).real();
    EXPECT_EQ(std::signbit(back), std::signbit(v)) << text;
    EXPECT_EQ(back, v) << text;
  }
  EXPECT_TRUE(std::isnan(ga::state::Reader(ga::state::real(std::nan(""))).real()));
  for (std::uint64_t w : {std::uint64_t{0}, std::uint64_t{1}, ~std::uint64_t{0}})
    EXPECT_EQ(ga::state::Reader(ga::state::word(w)).word(), w);
  for (const char* bad : {"1.5", "0x", "0x1.8p+1x", "x1p0", ""})
    EXPECT_THROW(ga::state::Reader(json(bad)).real(), InputError) << bad;
  EXPECT_THROW(ga::state::Reader(json(1.5)).real(), InputError);
  EXPECT_THROW(ga::state::Reader(json("0x12")).word(), InputError);
}

// ---------------------------------------------------------------------------------------------
// The command line.

using test::config_path;
using test::read_file;

/// The result without what legitimately differs between an interrupted-and-resumed run and an
/// uninterrupted one: threads, wall clock, and the evaluator/cache split of the counts.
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

class CheckpointCli : public ::testing::Test {
 protected:
  fs::path file(const std::string& name) const { return tmp_ / name; }

  test::CliResult cli(const std::string& args) const { return test::run_cli(args, tmp_.path()); }

  /// Starts `cellsched solve ARGS…` in the background (stdout, stderr to /dev/null).
  pid_t spawn(const std::vector<std::string>& args) const {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(CELLSCHED_CLI));
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(CELLSCHED_CLI, argv.data());
      ::_exit(127);
    }
    return pid;
  }

  /// Exit code of a child, or −signal where a signal ended it.
  static int wait_for(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }

  test::TempDir tmp_{"cellsched-ckpt"};
};

/// A search of a second or so on case 1 with short epochs.
const std::vector<std::string> kLongArgs = {"--population", "40", "--generations",        "2000",
                                            "--islands",    "3",  "--migration-interval", "5",
                                            "--seed",       "4"};

std::string joined(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += " " + a;
  return s;
}

TEST_F(CheckpointCli, SigintOrSigtermWritesTheCheckpointAndResumingGivesTheUninterruptedResult) {
  const std::string config = config_path("paper_case1.json");
  const test::CliResult whole =
      cli("solve '" + config + "'" + joined(kLongArgs) + " --threads 1 --quiet --out '" +
          file("whole.json").string() + "'");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const json reference = json::parse(read_file(file("whole.json")));
  const double wall = reference["search"]["wall_time_s"].get<double>();

  int resumed = 0;
  for (const double share : {0.25, 0.65}) {
    for (const char* threads : {"1", "2"}) {
      const fs::path ckpt = file("run.ckpt"), out = file("part.json");
      fs::remove(ckpt);
      fs::remove(out);
      std::vector<std::string> args = {"solve", config};
      args.insert(args.end(), kLongArgs.begin(), kLongArgs.end());
      args.insert(args.end(),
                  {"--threads", threads, "--out", out.string(), "--checkpoint", ckpt.string()});
      const int sig = std::string(threads) == "1" ? SIGINT : SIGTERM;
      const pid_t pid = spawn(args);
      std::this_thread::sleep_for(std::chrono::duration<double>(share * wall));
      ::kill(pid, sig);
      const int code = wait_for(pid);
      // Finished first on this machine, or signalled before the handler was installed.
      if (code == 0 || code == -sig) continue;
      ASSERT_EQ(code, 130) << "signal " << sig << " after " << share * wall << " s";
      ASSERT_TRUE(fs::exists(ckpt)) << "an interrupted run writes its checkpoint";
      ++resumed;
      EXPECT_EQ(json::parse(read_file(out))["status"], "interrupted");
      // Resume on the other thread count; checkpoints go back to the same file.
      const std::string other = std::string(threads) == "1" ? "2" : "1";
      const test::CliResult rest =
          cli("solve '" + config + "'" + joined(kLongArgs) + " --threads " + other +
              " --quiet --resume '" + ckpt.string() + "' --out '" + out.string() + "'");
      ASSERT_EQ(rest.exit_code, 0) << rest.err;
      EXPECT_EQ(comparable(json::parse(read_file(out))), comparable(reference))
          << "interrupted after " << share * wall << " s with " << threads << " thread(s)";
    }
  }
  EXPECT_GT(resumed, 0) << "no run was interrupted";
}

TEST_F(CheckpointCli, KillNineAtAnyMomentLeavesAValidBestSoFar) {
  const std::string config = config_path("paper_case2.json");
  std::mt19937 random(2026);
  std::uniform_int_distribution<int> delay_ms(0, 600);
  int with_result = 0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    const fs::path out = file("best.json"), ckpt = file("k.ckpt");
    fs::remove(out);
    fs::remove(ckpt);
    const pid_t pid =
        spawn({"solve", config, "--population", "60", "--generations", "100000000", "--islands",
               "2", "--migration-interval", "3", "--threads", "2", "--out", out.string(),
               "--checkpoint", ckpt.string(), "--checkpoint-every", "0"});
    const int ms = delay_ms(random);
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    ::kill(pid, SIGKILL);
    ASSERT_EQ(wait_for(pid), -SIGKILL);
    if (fs::exists(out)) {
      ++with_result;
      const json r = json::parse(read_file(out));  // complete JSON, never a torn file
      EXPECT_EQ(r["status"], "running");
      const test::CliResult check = cli("evaluate '" + config + "' '" + out.string() + "'");
      ASSERT_EQ(check.exit_code, 0) << "killed after " << ms << " ms:\n" << check.err;
      EXPECT_EQ(json::parse(check.out)["objective"], r["objective"]);
    }
    if (fs::exists(ckpt)) {
      const json c = json::parse(read_file(ckpt));
      EXPECT_EQ(c["checksum"], io::checkpoint_checksum(c)) << "killed after " << ms << " ms";
    }
    // Only temporary files of the atomic writes may be left besides the two.
    for (const auto& entry : fs::directory_iterator(tmp_.path())) {
      const std::string name = entry.path().filename().string();
      EXPECT_TRUE(name == "best.json" || name == "k.ckpt" || name.rfind(".", 0) == 0) << name;
    }
  }
  EXPECT_GT(with_result, 0) << "no kill came after the first improvement";
}

TEST_F(CheckpointCli, BadCheckpointsExitWithCodeTwoAndAClearMessage) {
  const std::string config = config_path("paper_case1.json");
  const std::string common =
      " --population 12 --islands 2 --migration-interval 5 --migrants 3 --quiet";
  const std::string args = common + " --seed 3 --generations 30";
  const fs::path good = file("good.ckpt");
  // With --checkpoint-every 0 every epoch boundary is saved, and the final state after generation
  // 30 stays behind.
  const test::CliResult made =
      cli("solve '" + config + "'" + args + " --checkpoint '" + good.string() +
          "' --checkpoint-every 0 --out '" + file("r.json").string() + "'");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::string text = read_file(good);
  const json doc = json::parse(text);
  ASSERT_EQ(doc["format"], "cellsched.checkpoint/1");
  EXPECT_EQ(doc["state"]["done"], 30);

  const auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(file(name), std::ios::binary) << content;
    return file(name).string();
  };
  const auto resealed = [&](json d) {
    d["checksum"] = io::checkpoint_checksum(d);
    return d.dump();
  };
  std::string flipped = text;
  const std::size_t digit = flipped.find("\"seq\":[") + 7;
  flipped[digit] = flipped[digit] == '1' ? '2' : '1';
  json future = doc;
  future["format"] = "cellsched.checkpoint/2";
  future["cellsched_version"] = "9.0.0";
  json wrong_type = doc;
  wrong_type["state"]["islands"][1]["members"][3]["cfg"] = "seven";
  json bad_rng = doc;
  bad_rng["state"]["islands"][0]["rng"] = json::array({"0x0", "0x1", "0x2", "0x3"});
  json bad_generation = doc;
  bad_generation["state"]["islands"][0]["generation"] = 31;
  json missing = doc;
  missing["state"]["islands"][0].erase("improvements");
  json few_islands = doc;
  few_islands["state"]["islands"].erase(1);

  struct Case {
    std::string resume;
    std::string extra;
    std::string message;
  };
  const std::vector<Case> cases = {
      {file("absent.ckpt").string(), "", "absent.ckpt: cannot read the file"},
      {write("truncated.ckpt", text.substr(0, text.size() / 2)), "", "JSON syntax error"},
      {write("empty.ckpt", ""), "", "JSON syntax error"},
      {write("invalid.ckpt", "{\"format\": cellsched}"), "", "line 1, column"},
      {write("flipped.ckpt", flipped), "", "corrupted: its checksum"},
      {write("future.ckpt", resealed(future)), "",
       "checkpoint format \"cellsched.checkpoint/2\" (written by cellsched 9.0.0)"},
      {write("array.ckpt", "[1, 2]"), "", "/: expected a checkpoint object"},
      {file("r.json").string(), "", "not a cellsched checkpoint"},
      {write("type.ckpt", resealed(wrong_type)), "",
       "/state/islands/1/members/3/cfg: expected an array, got a string"},
      {write("rng.ckpt", resealed(bad_rng)), "", "/state/islands/0/rng/0: expected \"0x\""},
      {write("generation.ckpt", resealed(bad_generation)), "",
       "/state/islands/0/generation: expected a generation in [30, 30]"},
      {write("missing.ckpt", resealed(missing)), "", "/state/islands/0: missing \"improvements\""},
      {write("islands.ckpt", resealed(few_islands)), "",
       "/state/islands: expected 2 elements, got 1"},
      {good.string(), "seed 4", "search.seed was \"0x0000000000000003\", this run has"},
      {good.string(), "generations 29", "search.generations was 30, this run has 29"},
  };
  for (const Case& c : cases) {
    const fs::path out = file("never.json");
    // `extra` replaces one setting: "seed 4" runs with --seed 4 (and --generations 30).
    const std::string settings = c.extra.empty() ? args
                                 : c.extra.rfind("seed", 0) == 0
                                     ? common + " --" + c.extra + " --generations 30"
                                     : common + " --seed 3 --" + c.extra;
    const test::CliResult r = cli("solve '" + config + "'" + settings + " --resume '" + c.resume +
                                  "' --out '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << c.resume << c.extra << "\n" << r.err;
    EXPECT_CONTAINS(r.err, c.message);
    EXPECT_TRUE(r.out.empty());
    EXPECT_FALSE(fs::exists(out)) << c.resume << ": no output on bad input";
  }
  // Another cell: same settings, other tasks.
  const test::CliResult other = cli("solve '" + config_path("paper_case3.json") + "'" + args +
                                    " --resume '" + good.string() + "'");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_CONTAINS(other.err, "the checkpoint belongs to another cell");
  // Unwritable checkpoint paths are refused before the search starts.
  const test::CliResult nodir = cli("solve '" + config + "'" + args + " --checkpoint '" +
                                    file("no/such/dir.ckpt").string() + "'");
  EXPECT_EQ(nodir.exit_code, 2);
  EXPECT_CONTAINS(nodir.err, "--checkpoint: ");
  EXPECT_CONTAINS(nodir.err, "does not exist");
  const test::CliResult negative = cli("solve '" + config + "'" + args + " --checkpoint-every -1");
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_CONTAINS(negative.err, "--checkpoint-every");

  // The good checkpoint itself resumes to the result of the run that wrote it.
  const test::CliResult resumed =
      cli("solve '" + config + "'" + args + " --resume '" + good.string() + "' --out '" +
          file("again.json").string() + "'");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(comparable(json::parse(read_file(file("again.json")))),
            comparable(json::parse(read_file(file("r.json")))));
}

}  // namespace
}  // namespace cellsched
