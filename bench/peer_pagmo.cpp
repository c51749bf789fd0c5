// A pagmo2 peer, side by side with cellsched's island GA (issue 5): the same cell and the same
// BatchEvaluator behind a pagmo2 `problem` with a random-key encoding (include/cellsched/
// random_key.hpp), solved by a pagmo2 `archipelago` of `sga` islands with the same island count,
// population, generations, migration and thread count. Reports, from one run of this program,
// fitness/evaluator calls, members assessed, rates per wall and per CPU second, and the median and
// quartiles of the final E and cycle time T over several seeds. Built only where Debian's
// libpagmo-dev is installed; the study that uses it is scripts/peer_study.sh (docs/studies.md).
//
//   build/bench/peer_pagmo --points 18 --islands 4 --generations 100 --seeds 20 --threads 2
//
// Exit codes: 0 done, 2 bad arguments or cell (message on stderr, no output written), 1 otherwise.
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <exception>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_set>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <oneapi/tbb/global_control.h>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/archipelago.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/island.hpp>
#include <pagmo/islands/thread_island.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/r_policies/fair_replace.hpp>
#include <pagmo/r_policy.hpp>
#include <pagmo/s_policies/select_best.hpp>
#include <pagmo/s_policy.hpp>
#include <pagmo/threading.hpp>
#include <pagmo/topologies/ring.hpp>
#include <pagmo/topologies/unconnected.hpp>
#include <pagmo/topology.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/random.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/random_key.hpp"

namespace {

using namespace cellsched;

constexpr int kExitInputError = 2;
constexpr int kExitInternalError = 1;

// --- measuring ---------------------------------------------------------------------------------

/// CPU seconds (user + sys) of this process so far, all threads.
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return s(u.ru_utime) + s(u.ru_stime);
}

/// The first line of a text file, or "" where it cannot be read.
std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

/// /proc/cpuinfo's model name, or "unknown".
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

/// The three load averages from /proc/loadavg ("1 5 15" minutes), or "unknown".
std::string load_average() {
  std::istringstream in(first_line("/proc/loadavg"));
  std::string a, b, c;
  if (!(in >> a >> b >> c)) return "unknown";
  return a + " " + b + " " + c;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

/// Quantile q of `v` by linear interpolation between order statistics (type 7).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double h = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// --- the pagmo side ----------------------------------------------------------------------------

/// Counts fitness calls whose decoded schedule this island has already evaluated (what a cache
/// keyed like cellsched's, on N1 and the resolved (task, configuration) visits, would have saved).
class RepeatLog {
 public:
  explicit RepeatLog(const Problem& problem) : problem_(problem) {}
  void record(const Chromosome& c) {
    const Schedule s = decode(problem_, c);
    std::string key;
    for (const RobotTour& tour : s.tours) {
      for (const Visit& v : tour.visits) {
        key.push_back(static_cast<char>(v.task & 0xFF));
        key.push_back(static_cast<char>(v.task >> 8));
        key.push_back(static_cast<char>(v.config));
      }
      for (int task : tour.unreachable_tasks) {
        key.push_back(static_cast<char>(task & 0xFF));
        key.push_back(static_cast<char>(task >> 8));
        key.push_back('\x7f');
      }
      key.push_back('\xff');  // tour boundary: gives N1
    }
    const std::lock_guard lock(mutex_);
    ++calls_;
    if (!seen_.insert(std::move(key)).second) ++repeats_;
  }
  std::int64_t calls() const { return calls_; }
  std::int64_t repeats() const { return repeats_; }

 private:
  const Problem& problem_;
  std::mutex mutex_;
  std::unordered_set<std::string> seen_;
  std::int64_t calls_ = 0, repeats_ = 0;
};

/// The cell as a pagmo user-defined problem: minimise E over random keys in [0,1]^(3N−2).
/// The fitness is const and the evaluator it calls is const and thread-safe (its scratch is
/// thread_local, the counters atomic or locked), so one instance may be called from several
/// threads at once: thread_safety::constant.
struct CellProblem {
  const BatchEvaluator* evaluator = nullptr;
  int n_tasks = 2;
  std::shared_ptr<std::atomic<std::int64_t>> calls = std::make_shared<std::atomic<std::int64_t>>(0);
  std::shared_ptr<RepeatLog> repeats;  ///< null unless counting repeated schedules

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    thread_local Chromosome c;
    decode_random_keys(x, n_tasks, c);
    const Evaluation e = evaluator->evaluate(c);
    calls->fetch_add(1, std::memory_order_relaxed);
    if (repeats) repeats->record(c);
    return {e.objective};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const std::size_t d = random_key_dimension(n_tasks);
    return {pagmo::vector_double(d, 0.0), pagmo::vector_double(d, 1.0)};
  }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
  std::string get_name() const { return "cellsched cell, random keys"; }
};

/// One set of pagmo `sga` parameters.
struct SgaSetting {
  std::string name;
  double crossover_rate = 0.9;
  double mutation_rate = 0.02;
  double param_m = 1.0;  ///< polynomial: distribution index; uniform: inactive
  unsigned tournament = 2;
  std::string crossover = "exponential";
  std::string mutation = "polynomial";
};

/// `paper`: the closest sga analogue of the paper preset (§5): crossover rate 0.75 with one-point
/// crossover ("single", like the paper's one-cut-point crossover of the binary part), mutation
/// rate 0.004 per gene with "uniform" mutation (a key replaced by a random value in its range, like
/// the paper's boundary mutation); sga has no roulette wheel, so binary tournament.
/// `default`: pagmo's own defaults (exponential crossover 0.9, polynomial mutation 0.02 with index
/// 1, binary tournament).
SgaSetting sga_setting(const std::string& name) {
  if (name == "paper") return {"paper", 0.75, 0.004, 1.0, 2, "single", "uniform"};
  if (name == "default") return {"default", 0.9, 0.02, 1.0, 2, "exponential", "polynomial"};
  throw InputError("--sga: unknown setting \"" + name + "\" (known: paper, default, both, none)");
}

// --- runs --------------------------------------------------------------------------------------

struct Settings {
  int islands = 4;
  int population = 150;
  int generations = 100;
  int migration_interval = 10;
  int migrants = 15;
  int threads = 2;
  double ga_crossover_rate = 0.75;  ///< cellsched side (the paper's value)
  double ga_mutation_rate = 0.004;  ///< cellsched side (the paper's value)
};

/// What one run gives.
struct RunRecord {
  std::string solver;  ///< "cellsched" or "pagmo-sga-<setting>"
  std::uint64_t seed = 0;
  double wall_s = 0.0, cpu_s = 0.0;
  std::int64_t evaluator_calls = 0;  ///< BatchEvaluator calls made by the search
  std::int64_t members = 0;          ///< members assessed (cellsched: calls + cache hits)
  std::int64_t pagmo_fevals = 0;     ///< pagmo's own fitness count (pagmo runs)
  std::int64_t repeats = -1;  ///< fitness calls of an already evaluated schedule (-1: not counted)
  Evaluation best;
};

/// One timed run of our archipelago (wall and process CPU time; evaluator calls include the
/// memetic local search's full evaluations).
RunRecord timed_run(const BatchEvaluator& evaluator, const ga::SearchSettings& o,
                    const std::string& solver) {
  RunRecord r;
  r.solver = solver;
  r.seed = o.seed;
  const double cpu0 = process_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  ga::Archipelago archipelago(evaluator, o);
  const ga::SearchResult result = archipelago.run();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = process_cpu_s() - cpu0;
  r.evaluator_calls = result.evaluations;
  r.members = result.evaluations + result.cache_hits;
  r.best = result.best_evaluation;
  return r;
}

/// The paper-preset archipelago the settings describe (seed 0).
ga::SearchSettings paper_options(const Settings& s) {
  ga::SearchSettings o;
  o.islands = s.islands;
  o.ga.population = s.population;
  o.ga.crossover_rate = s.ga_crossover_rate;
  o.ga.mutation_rate = s.ga_mutation_rate;
  o.migration_interval = s.migration_interval;
  o.migrants = s.migrants;
  o.topology = s.islands > 1 ? ga::Topology::ring : ga::Topology::none;
  o.threads = s.threads;
  o.stopping.generations = s.generations;
  return o;
}

RunRecord run_cellsched(const BatchEvaluator& evaluator, const Settings& s, std::uint64_t seed) {
  ga::SearchSettings o = paper_options(s);
  o.seed = seed;
  return timed_run(evaluator, o, "cellsched");
}

/// The memetic preset (its own population, rates and local search: MODEL.md §6a) on the same
/// islands, migration and threads, stopped by a wall-time budget instead of a generation count:
/// it spends its evaluations differently (local search on every child), so the fair match for it
/// is the time another solver took.
RunRecord run_memetic(const BatchEvaluator& evaluator, const Settings& s, std::uint64_t seed,
                      double budget_s) {
  ga::SearchSettings o;
  ga::apply_preset(o, ga::Preset::memetic);
  o.seed = seed;
  o.islands = s.islands;
  o.migration_interval = s.migration_interval;
  o.migrants = std::min(s.migrants, o.ga.population / 2);
  o.topology = s.islands > 1 ? ga::Topology::ring : ga::Topology::none;
  o.threads = s.threads;
  o.stopping.generations = std::numeric_limits<int>::max() / 2;
  o.stopping.time_limit_s = budget_s;
  return timed_run(evaluator, o, "cellsched-memetic");
}

RunRecord run_pagmo(const BatchEvaluator& evaluator, const Settings& s, const SgaSetting& a,
                    std::uint64_t seed, bool count_repeats) {
  // pagmo's island thread pool and its batch evaluator run on oneTBB: cap them like our arena.
  const oneapi::tbb::global_control cap(oneapi::tbb::global_control::max_allowed_parallelism,
                                        static_cast<std::size_t>(s.threads));
  RunRecord r;
  r.solver = "pagmo-sga-" + a.name;
  r.seed = seed;
  const auto calls = std::make_shared<std::atomic<std::int64_t>>(0);
  std::vector<std::shared_ptr<RepeatLog>> repeat_logs;
  std::uint64_t seeds = seed ^ 0x5eed'9a90ULL;  // pagmo seeds are unsigned: a splitmix64 stream
  auto next_seed = [&] { return static_cast<unsigned>(ga::splitmix64(seeds) >> 32); };

  const double cpu0 = process_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  pagmo::archipelago archi = s.islands > 1
                                 ? pagmo::archipelago{pagmo::topology{pagmo::ring{}}}
                                 : pagmo::archipelago{pagmo::topology{pagmo::unconnected{}}};
  const auto migrants = static_cast<pagmo::pop_size_t>(s.migrants);
  for (int k = 0; k < s.islands; ++k) {
    CellProblem udp{&evaluator, evaluator.problem().n_tasks(), calls, nullptr};
    if (count_repeats) {
      udp.repeats = std::make_shared<RepeatLog>(evaluator.problem());
      repeat_logs.push_back(udp.repeats);
    }
    pagmo::algorithm algo{pagmo::sga(static_cast<unsigned>(s.migration_interval), a.crossover_rate,
                                     1.0, a.mutation_rate, a.param_m, a.tournament, a.crossover,
                                     a.mutation, "tournament", next_seed())};
    // The initial population is evaluated in one batch over the TBB pool (thread_bfe).
    pagmo::population pop{pagmo::problem{udp}, pagmo::bfe{},
                          static_cast<pagmo::population::size_type>(s.population), next_seed()};
    archi.push_back(pagmo::thread_island{true}, std::move(algo), std::move(pop),
                    pagmo::r_policy{pagmo::fair_replace{migrants}},
                    pagmo::s_policy{pagmo::select_best{migrants}});
  }
  archi.evolve(static_cast<unsigned>(s.generations / s.migration_interval));
  archi.wait_check();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = process_cpu_s() - cpu0;

  r.evaluator_calls = calls->load();
  r.members = r.evaluator_calls;
  double best_f = 0.0;
  pagmo::vector_double best_x;
  for (const pagmo::island& isl : archi) {
    const pagmo::population pop = isl.get_population();
    r.pagmo_fevals += static_cast<std::int64_t>(pop.get_problem().get_fevals());
    if (best_x.empty() || pop.champion_f()[0] < best_f) {
      best_f = pop.champion_f()[0];
      best_x = pop.champion_x();
    }
  }
  r.best = evaluator.evaluate(decode_random_keys(best_x, evaluator.problem().n_tasks()));
  if (r.best.objective != best_f)
    throw std::runtime_error("pagmo champion's fitness " + std::to_string(best_f) +
                             " differs from its re-evaluation " + std::to_string(r.best.objective));
  if (count_repeats) {
    r.repeats = 0;
    for (const auto& log : repeat_logs) r.repeats += log->repeats();
  }
  return r;
}

// --- report ------------------------------------------------------------------------------------

struct Summary {
  std::string solver;
  std::vector<RunRecord> runs;
};

std::string fixed(double x, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << x;
  return o.str();
}

std::string thousands(double x) {
  if (x >= 1e6) return fixed(x / 1e6, 2) + " M";
  if (x >= 1e3) return fixed(x / 1e3, 1) + " k";
  return fixed(x, 0);
}

void print_report(const std::vector<Summary>& summaries, std::ostream& out) {
  out << "| Solver | runs | median T (s) | T Q1 … Q3 | median E | E Q1 … Q3 | runs colliding | "
         "members per run | evaluator calls per run | wall s (sum) | CPU s (sum) | members / wall "
         "s | "
         "members / CPU s | evaluator calls / CPU s | P(lower E than a cellsched run) |\n";
  out << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  const Summary& ours = summaries.front();
  for (const Summary& sm : summaries) {
    std::vector<double> t, e, members, calls;
    double wall = 0, cpu = 0, member_sum = 0, call_sum = 0;
    int colliding = 0;
    for (const RunRecord& r : sm.runs) {
      t.push_back(r.best.cycle_time);
      e.push_back(r.best.objective);
      members.push_back(static_cast<double>(r.members));
      calls.push_back(static_cast<double>(r.evaluator_calls));
      wall += r.wall_s;
      cpu += r.cpu_s;
      member_sum += static_cast<double>(r.members);
      call_sum += static_cast<double>(r.evaluator_calls);
      colliding += r.best.collisions > 0 ? 1 : 0;
    }
    // Unpaired (the seeds drive unrelated streams): over all pairs of a run of this solver and a
    // run of cellsched, the share where this one has the lower E, ties counting half.
    std::string better = "–";
    if (&sm != &ours) {
      double wins = 0;
      for (const RunRecord& a : sm.runs)
        for (const RunRecord& b : ours.runs)
          wins += a.best.objective < b.best.objective    ? 1.0
                  : a.best.objective == b.best.objective ? 0.5
                                                         : 0.0;
      better =
          fixed(100.0 * wins / static_cast<double>(sm.runs.size() * ours.runs.size()), 0) + " %";
    }
    out << "| " << sm.solver << " | " << sm.runs.size() << " | " << fixed(quantile(t, 0.5), 3)
        << " | " << fixed(quantile(t, 0.25), 3) << " … " << fixed(quantile(t, 0.75), 3) << " | "
        << fixed(quantile(e, 0.5), 3) << " | " << fixed(quantile(e, 0.25), 3) << " … "
        << fixed(quantile(e, 0.75), 3) << " | " << colliding << "/" << sm.runs.size() << " | "
        << fixed(quantile(members, 0.5), 0) << " | " << fixed(quantile(calls, 0.5), 0) << " | "
        << fixed(wall, 2) << " | " << fixed(cpu, 2) << " | " << thousands(member_sum / wall)
        << " | " << thousands(member_sum / cpu) << " | " << thousands(call_sum / cpu) << " | "
        << better << " |\n";
  }
}

nlohmann::json run_json(const RunRecord& r) {
  nlohmann::json j{{"solver", r.solver},
                   {"seed", r.seed},
                   {"wall_s", r.wall_s},
                   {"cpu_s", r.cpu_s},
                   {"evaluator_calls", r.evaluator_calls},
                   {"members", r.members},
                   {"objective", r.best.objective},
                   {"cycle_time", r.best.cycle_time},
                   {"collisions", r.best.collisions},
                   {"unreachable", r.best.unreachable}};
  if (r.solver.rfind("pagmo", 0) == 0) j["pagmo_fevals"] = r.pagmo_fevals;
  if (r.repeats >= 0) j["repeated_schedules"] = r.repeats;
  return j;
}

int run(int argc, char** argv) {
  CLI::App app{
      "pagmo2 peer: cellsched's island GA vs a pagmo2 archipelago of sga islands on the same "
      "cell and evaluator (docs/studies.md, \"Peer: pagmo2\")",
      "peer_pagmo"};
  std::string config, layout = "facing", sga = "both", json_path;
  int points = 18;
  std::uint64_t cell_seed = 1, first_seed = 1;
  int seeds = 20;
  bool count_repeats = false, memetic = false;
  Settings s;
  app.add_option("--config", config, "cell config (JSON); default: a generated cell")
      ->check(CLI::ExistingFile);
  app.add_option("--points", points, "tasks of the generated cell")->capture_default_str();
  app.add_option("--layout", layout, "layout of the generated cell")->capture_default_str();
  app.add_option("--cell-seed", cell_seed, "seed of the generated cell")->capture_default_str();
  app.add_option("--islands", s.islands, "islands on both sides")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--population", s.population, "members per island")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  app.add_option("--generations", s.generations,
                 "generations per island (a multiple of the interval)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--migration-interval", s.migration_interval, "generations between migrations")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--migrants", s.migrants, "migrants per island and migration")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--threads", s.threads, "threads on both sides (0 = all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  app.add_option("--seeds", seeds, "runs per solver (seeds first-seed, first-seed + 1, …)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--first-seed", first_seed, "seed of the first run")->capture_default_str();
  app.add_option("--sga", sga, "pagmo sga parameters: paper, default, both or none")
      ->capture_default_str();
  app.add_option("--ga-crossover-rate", s.ga_crossover_rate, "cellsched's crossover rate")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--ga-mutation-rate", s.ga_mutation_rate, "cellsched's mutation rate per gene")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag(
      "--count-repeats", count_repeats,
      "after the timed runs, rerun pagmo (untimed) counting fitness calls of schedules its "
      "island had already evaluated");
  app.add_flag("--memetic", memetic,
               "also run cellsched's memetic preset, each seed for the wall time the last pagmo "
               "setting (or, without one, the paper GA) took on that seed");
  app.add_option("--json", json_path, "write every run's figures to this JSON file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitInputError;
  }
  if (s.generations % s.migration_interval != 0)
    throw InputError("--generations: " + std::to_string(s.generations) +
                     " is not a multiple of --migration-interval " +
                     std::to_string(s.migration_interval));
  if (s.migrants > s.population)
    throw InputError("--migrants: " + std::to_string(s.migrants) + " exceeds --population " +
                     std::to_string(s.population));
  std::vector<SgaSetting> settings;
  if (sga == "both") {
    settings = {sga_setting("paper"), sga_setting("default")};
  } else if (sga != "none") {
    settings = {sga_setting(sga)};
  }
  s.threads = ga::resolve_threads(s.threads);

  const Cell cell =
      config.empty() ? generate_cell(points, cell_seed, layout) : io::load_cell(config);
  const Problem problem(cell);
  if (problem.n_robots() != 2 || problem.n_tasks() < 2)
    throw InputError((config.empty() ? std::string("generated cell") : config) +
                     ": the peer needs two robots and at least 2 tasks, got " +
                     std::to_string(problem.n_robots()) + " and " +
                     std::to_string(problem.n_tasks()));
  const BatchEvaluator evaluator(problem);
  {
    // the same checks the solver makes, before any run
    if (const auto bad = ga::validate(paper_options(s), problem.n_tasks()))
      throw InputError("search." + bad->field + ": " + bad->message);
  }

  const std::string cell_name = config.empty()
                                    ? "generate --points " + std::to_string(points) + " --seed " +
                                          std::to_string(cell_seed) + " --layout " + layout
                                    : config;
  const std::string load_before = load_average();
  const std::string date = utc_now();
  std::vector<Summary> summaries{{"cellsched", {}}};
  for (const SgaSetting& a : settings) summaries.push_back({"pagmo sga (" + a.name + ")", {}});
  if (memetic) summaries.push_back({"cellsched memetic (equal wall time)", {}});
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(i);
    summaries[0].runs.push_back(run_cellsched(evaluator, s, seed));
    for (std::size_t k = 0; k < settings.size(); ++k)
      summaries[k + 1].runs.push_back(run_pagmo(evaluator, s, settings[k], seed, false));
    if (memetic)
      summaries.back().runs.push_back(
          run_memetic(evaluator, s, seed, summaries[settings.size()].runs.back().wall_s));
    std::cerr << "peer_pagmo: seed " << seed << " done\n";
  }
  const std::string load_after = load_average();

  // Untimed: how often pagmo evaluates a schedule its island has already seen.
  std::vector<std::pair<std::string, double>> repeat_share;
  std::vector<RunRecord> repeat_runs;
  if (count_repeats) {
    for (const SgaSetting& a : settings) {
      double repeats = 0, calls = 0;
      for (int i = 0; i < seeds; ++i) {
        const RunRecord r =
            run_pagmo(evaluator, s, a, first_seed + static_cast<std::uint64_t>(i), true);
        repeats += static_cast<double>(r.repeats);
        calls += static_cast<double>(r.evaluator_calls);
        repeat_runs.push_back(r);
      }
      repeat_share.emplace_back(a.name, calls > 0 ? repeats / calls : 0.0);
    }
  }

  if (!json_path.empty()) {
    nlohmann::json j{{"cell", cell_name},
                     {"islands", s.islands},
                     {"population", s.population},
                     {"generations", s.generations},
                     {"migration_interval", s.migration_interval},
                     {"migrants", s.migrants},
                     {"threads", s.threads},
                     {"date", date},
                     {"runs", nlohmann::json::array()},
                     {"repeat_runs", nlohmann::json::array()}};
    for (const Summary& sm : summaries)
      for (const RunRecord& r : sm.runs) j["runs"].push_back(run_json(r));
    for (const RunRecord& r : repeat_runs) j["repeat_runs"].push_back(run_json(r));
    io::write_json_atomically(json_path, j);
  }

  std::ostringstream out;
  out << "Cell: `" << cell_name << "` (N = " << problem.n_tasks() << ", collisions "
      << (evaluator.checks_collisions() ? "checked" : "off") << "). " << s.islands << " islands × "
      << s.population << " members × " << s.generations << " generations, ring migration of "
      << s.migrants << " every " << s.migration_interval << " generations, " << s.threads
      << " thread(s) on both sides, seeds " << first_seed << "…"
      << first_seed + static_cast<std::uint64_t>(seeds) - 1
      << ". cellsched: the paper's operators, crossover rate " << s.ga_crossover_rate
      << ", mutation rate " << s.ga_mutation_rate << " per gene.\n";
  out << "Machine: nproc = " << std::thread::hardware_concurrency() << ", CPU \"" << cpu_model()
      << "\", load average (1/5/15 min) " << load_before << " before, " << load_after << " after; "
      << date << ".\n";
  for (const SgaSetting& a : settings)
    out << "pagmo sga (" << a.name << "): crossover \"" << a.crossover << "\" rate "
        << a.crossover_rate << ", mutation \"" << a.mutation << "\" rate " << a.mutation_rate
        << " per key"
        << (a.mutation == "polynomial" ? " (distribution index " + fixed(a.param_m, 0) + ")"
                                       : std::string())
        << ", tournament of " << a.tournament << ".\n";
  out << "\n";
  print_report(summaries, out);
  if (!repeat_share.empty()) {
    out << "\nRepeated schedules (untimed reruns of the same seeds): ";
    for (std::size_t k = 0; k < repeat_share.size(); ++k)
      out << (k ? "; " : "") << "pagmo sga (" << repeat_share[k].first << ") "
          << fixed(100.0 * repeat_share[k].second, 1)
          << " % of its fitness calls decode to a schedule its island had already evaluated";
    out << ".\n";
  }
  bool counts_agree = true;
  for (std::size_t k = 1; k < summaries.size(); ++k)
    for (const RunRecord& r : summaries[k].runs)
      if (r.solver.rfind("pagmo", 0) == 0) counts_agree &= r.pagmo_fevals == r.evaluator_calls;
  if (!settings.empty())
    out << "\npagmo's own fitness counts " << (counts_agree ? "equal" : "DIFFER from")
        << " the calls counted inside the problem.\n";
  std::cout << out.str() << std::flush;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const InputError& e) {
    std::cerr << "peer_pagmo: error: " << e.what() << '\n';
    return kExitInputError;
  } catch (const std::exception& e) {
    std::cerr << "peer_pagmo: internal error: " << e.what() << '\n';
    return kExitInternalError;
  }
}
