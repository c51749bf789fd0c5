// `cellsched solve CONFIG`: the paper's GA on the island model (MODEL.md §6) and the result file
// (§8). Options override the config's `search` block; progress goes to stderr through spdlog.
// SIGINT/SIGTERM stop the search at the next generation boundary; the best-so-far result is then
// written with status "interrupted" and the process exits with code 130. Long runs: --checkpoint
// writes the whole search state (MODEL.md §9) at epoch boundaries and on those signals, --resume
// continues it, and --out holds the best schedule so far (status "running") from the first epoch.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>


#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/state.hpp"
#include "cellsched/io/checkpoint.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace cellsched::cli {

namespace {

/// Exit code of a run stopped by SIGINT/SIGTERM (128 + SIGINT, the shell's convention).
constexpr int kExitInterrupted = 130;

/// Least time between two progress lines at the info level (every epoch shows at debug level).
constexpr double kProgressInterval_s = 0.5;

/// Set by the signal handler, read by the islands at generation boundaries.
std::atomic<bool> g_interrupt{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int) { g_interrupt.store(true); }

/// Routes SIGINT and SIGTERM to g_interrupt while alive. One-shot: a second signal gets the
/// default action, so a user can still kill a run that does not stop.
class StopSignals {
 public:
  StopSignals() {
    g_interrupt.store(false);
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

struct SolveOptions {
  std::string config;
  std::string out;
  std::string checkpoint;
  double checkpoint_every_s = 60;
  std::string resume;
  std::string seed_from;
  std::string history_csv;
  std::string log_level = "info";
  bool quiet = false;

  std::string preset;
  std::uint64_t seed = 0;
  int islands = 0, threads = 0, population = 0, generations = 0, migration_interval = 0,
      migrants = 0, stall = 0;
  double time_limit = 0, target = 0;
  std::string topology;
  std::vector<std::string> island_presets;

  /// The options that override search fields, with the field each sets.
  struct Override {
    const char* field;
    CLI::Option* option;
  };
  std::vector<Override> overrides;

  bool given(const char* field) const {
    for (const Override& o : overrides)
      if (std::strcmp(o.field, field) == 0 && o.option->count() > 0) return true;
    return false;
  }
  std::string option_name(const std::string& field) const {
    for (const Override& o : overrides)
      if (field == o.field && o.option->count() > 0) return o.option->get_name();
    return {};
  }
};

/// The config's search block with the preset and the command line applied.
SearchOptions search_options(const Cell& cell, const SolveOptions& o) {
  SearchOptions s = cell.search;
  if (o.given("preset")) {
    s.preset = o.preset;
    ga::apply_preset(s);
  }
  if (o.given("island_presets")) s.island_presets = o.island_presets;
  if (o.given("seed")) s.seed = o.seed;
  if (o.given("islands")) s.islands = o.islands;
  if (o.given("threads")) s.threads = o.threads;
  if (o.given("population")) s.population = o.population;
  if (o.given("generations")) s.generations = o.generations;
  if (o.given("migration_interval")) s.migration_interval = o.migration_interval;
  if (o.given("migrants")) s.migrants = o.migrants;
  if (o.given("topology")) s.topology = o.topology;
  if (o.given("time_limit_s")) s.time_limit_s = o.time_limit;
  if (o.given("target")) s.target = o.target;
  if (o.given("stall_generations")) s.stall_generations = o.stall;
  return s;
}

/// A validation message "search.FIELD: what" as bad input, naming the command-line option when
/// the user gave that field there and the config's JSON path otherwise.
io::InputError search_error(const std::string& message, const SolveOptions& o) {
  constexpr std::string_view kPrefix = "search.";
  const std::size_t colon = message.find(": ");
  if (message.rfind(kPrefix, 0) == 0 && colon != std::string::npos) {
    const std::string field = message.substr(kPrefix.size(), colon - kPrefix.size());
    const std::string what = message.substr(colon + 2);
    const std::string option = o.option_name(field);
    if (!option.empty()) return io::InputError(option + ": " + what);
    return io::InputError(o.config + ": /search/" + field + ": " + what);
  }
  return io::InputError(o.config + ": " + message);
}

std::shared_ptr<spdlog::logger> make_logger(const SolveOptions& o) {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>("solve", sink);
  logger->set_pattern("%^[%T.%e] %v%$");
  logger->set_level(o.quiet ? spdlog::level::off : spdlog::level::from_str(o.log_level));
  return logger;
}

/// "1.2 s", "3 min 05 s", "?" for an unknown duration.
std::string duration_text(double s) {
  if (!(s >= 0) || s > 1e9) return "?";
  char buf[64];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s) / 60,
                  static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s) / 3600,
                  (static_cast<int>(s) % 3600) / 60);
  }
  return buf;
}

/// Remaining time of the run: by the generation budget at the rate so far, or the time limit.
double remaining_s(const ga::EpochReport& e, double time_limit_s) {
  double remaining = -1;
  if (e.generation > 0) remaining = (e.generations - e.generation) * (e.elapsed_s / e.generation);
  if (time_limit_s > 0) {
    const double by_clock = std::max(0.0, time_limit_s - e.elapsed_s);
    remaining = remaining < 0 ? by_clock : std::min(remaining, by_clock);
  }
  return remaining;
}

/// The preset of every island, in island order.
std::vector<std::string> island_preset_names(const ga::ArchipelagoOptions& a) {
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(a.islands));
  for (int i = 0; i < a.islands; ++i)
    names.push_back(ga::island_preset(a, i) == ga::IslandPreset::memetic ? "memetic" : "paper");
  return names;
}

nlohmann::json search_json(const ga::ArchipelagoOptions& a, const ga::SearchResult& r,
                           const std::string& seeded_from) {
  const double total = static_cast<double>(r.evaluations + r.cache_hits);
  return {
      {"solver", "ga"},
      {"preset", a.preset},
      {"seed", a.seed},
      {"islands", a.islands},
      {"threads", r.threads},
      {"population", a.ga.population},
      {"crossover_rate", a.ga.crossover_rate},
      {"mutation_rate", a.ga.mutation_rate},
      {"seeding_fraction", a.ga.seeding_fraction},
      {"seeded_from", seeded_from.empty() ? nlohmann::json(nullptr) : nlohmann::json(seeded_from)},
      {"migration_interval", a.migration_interval},
      {"migrants", a.migrants},
      {"topology", std::string(ga::to_string(a.topology))},
      {"generation_limit", a.stopping.generations},
      {"time_limit_s", a.stopping.time_limit_s},
      {"target", a.stopping.target},
      {"stall_generations", a.stopping.stall_generations},
      {"status", std::string(ga::to_string(r.status))},
      {"generations", r.generations},
      {"evaluations", r.evaluations},
      {"cache_hits", r.cache_hits},
      {"best_generation", r.best_generation},
      {"best_island", r.best_island},
      {"wall_time_s", r.wall_time_s},
      {"members_per_s", r.wall_time_s > 0 ? total / r.wall_time_s : 0.0},
  };
}

/// search_json plus, where some island is memetic, the islands' presets and the local search
/// counters (a paper-only run's result stays as it was).
nlohmann::json search_json_with_presets(const ga::ArchipelagoOptions& a, const ga::SearchResult& r,
                                        const std::string& seeded_from) {
  nlohmann::json j = search_json(a, r, seeded_from);
  const std::vector<std::string> names = island_preset_names(a);
  if (std::find(names.begin(), names.end(), "memetic") == names.end()) return j;
  j["island_presets"] = names;
  j["local_search"] = {{"screened", r.local_search.screened},
                       {"checked", r.local_search.checked},
                       {"accepted", r.local_search.accepted},
                       {"rejected", r.local_search.rejected},
                       {"restarts", r.restarts}};
  return j;
}

nlohmann::json history_json(const ga::SearchResult& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ga::GenerationRecord& g : r.history) {
    rows.push_back({{"generation", g.generation},
                    {"evaluations", g.evaluations},
                    {"cache_hits", g.cache_hits},
                    {"best", g.best},
                    {"mean", g.mean},
                    {"island_best", g.island_best},
                    {"island_mean", g.island_mean}});
  }
  return rows;
}

std::string history_csv(const ga::SearchResult& r) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "generation,evaluations,cache_hits,best,mean";
  const std::size_t k = r.history.empty() ? 0 : r.history.front().island_best.size();
  for (std::size_t i = 0; i < k; ++i) csv << ",island_" << i << "_best,island_" << i << "_mean";
  csv << '\n';
  for (const ga::GenerationRecord& g : r.history) {
    csv << g.generation << ',' << g.evaluations << ',' << g.cache_hits << ',' << g.best << ','
        << g.mean;
    for (std::size_t i = 0; i < k; ++i) csv << ',' << g.island_best[i] << ',' << g.island_mean[i];
    csv << '\n';
  }
  return csv.str();
}

/// Refuses, before the search starts, an output path that cannot be written (a write can still
/// fail later, e.g. on a full disk: that is reported then).
void require_writable(const std::string& path, const char* option) {
  try {
    io::check_output_path(path);
  } catch (const io::InputError& e) {
    throw io::InputError(std::string(option) + ": " + e.what());
  }
}

/// "5 lun → 6 run → 8 rdn → 5" with task ids.
std::string tour_text(const Problem& problem, int robot, const RobotTour& tour) {
  const Cell& cell = problem.cell();
  const RobotModel& m = cell.robots[robot].model;
  std::string text;
  for (const Visit& v : tour.visits) {
    if (!text.empty()) text += " → ";
    text += std::to_string(cell.tasks[v.task].id);
    const std::string label = config_label(m, v.config);
    text += " " + (label.empty() ? "k" + std::to_string(v.config) : label);
  }
  if (!tour.visits.empty()) text += " → " + std::to_string(cell.tasks[tour.visits.front().task].id);
  if (text.empty()) text = "(rests at home)";
  for (int t : tour.unreachable_tasks)
    text += "  [unreachable: " + std::to_string(cell.tasks[t].id) + "]";
  return text;
}

void run_solve(const SolveOptions& o) {
  if (!(o.checkpoint_every_s >= 0) || !std::isfinite(o.checkpoint_every_s))
    throw io::InputError("--checkpoint-every: must be a number of seconds, 0 or more");
  const auto log = make_logger(o);
  const Cell cell = read_cell(o.config);
  // Output paths fail before the search, not after it.
  if (!o.out.empty()) require_writable(o.out, "--out");
  if (!o.history_csv.empty()) require_writable(o.history_csv, "--history");
  const Problem problem(cell);

  SearchOptions search;
  ga::ArchipelagoOptions options;
  try {
    search = search_options(cell, o);
    options = ga::archipelago_options(search);
  } catch (const std::invalid_argument& e) {
    throw search_error(e.what(), o);
  }

  std::optional<Chromosome> seed;
  if (!o.seed_from.empty()) {
    const Schedule previous = io::load_schedule(problem, o.seed_from);
    try {
      seed = encode(problem, previous);
    } catch (const std::invalid_argument& e) {
      throw io::InputError(o.seed_from +
                           ": cannot seed the search from this schedule: " + e.what());
    }
  }

  const BatchEvaluator evaluator(problem);
  std::unique_ptr<ga::Archipelago> archipelago;
  try {
    archipelago = std::make_unique<ga::Archipelago>(evaluator, options, seed);
  } catch (const std::invalid_argument& e) {
    throw search_error(e.what(), o);
  }

  // Resuming: the checkpoint must be of this cell and these settings; its state must fit them.
  std::string seeded_from = o.seed_from;
  if (!o.resume.empty()) {
    io::Checkpoint checkpoint = io::load_checkpoint(o.resume, cell, archipelago->settings());
    try {
      archipelago->restore(checkpoint.state);
    } catch (const ga::state::StateError& e) {
      throw io::InputError(o.resume + ": /state" + e.what());
    }
    seeded_from = checkpoint.seeded_from;
  }
  // Checkpoints go to --checkpoint, or back to the file resumed from.
  const std::string checkpoint_path = o.checkpoint.empty() ? o.resume : o.checkpoint;
  if (!checkpoint_path.empty()) require_writable(checkpoint_path, "--checkpoint");

  log->info("solve {}: {} tasks, preset {}, {} island(s) × {} members, {} generations, seed {}{}{}",
            o.config, problem.n_tasks(), options.preset, options.islands, options.ga.population,
            options.stopping.generations, options.seed,
            seed ? ", seeded from " + o.seed_from : std::string(),
            o.resume.empty() ? std::string() : ", resumed from " + o.resume);

  // The best schedule so far goes to --out (status "running") when it improves: from the island
  // that found it, before that island goes on (an island improving on a best that another island
  // already wrote writes nothing), so that a run killed at any moment leaves the best found so
  // far. Epoch boundaries write too where the file is behind (after a failed write). A failed write is
  // reported and the search goes on.
  std::mutex best_mutex;
  double best_written = std::numeric_limits<double>::infinity();
  bool any_written = false;
  const auto write_best_so_far = [&](const Chromosome& c, const Evaluation& e, int generation) {
    if (o.out.empty()) return;
    const std::lock_guard<std::mutex> lock(best_mutex);
    if (any_written && !(e.objective < best_written)) return;
    ga::SearchResult so_far;
    so_far.status = ga::Status::completed;  // replaced by "running" below
    so_far.best_generation = generation;
    const Schedule schedule = decode(problem, c);
    io::ResultInfo info;
    info.status = "running";
    info.search = search_json(options, so_far, seeded_from);
    info.search["status"] = "running";
    // Counters and times of a running search are not known on the island's thread.
    for (const char* key : {"threads", "generations", "evaluations", "cache_hits", "best_island",
                            "wall_time_s", "members_per_s"})
      info.search.erase(key);
    try {
      io::write_json_atomically(o.out, io::result_to_json(problem, schedule, e, info));
      best_written = e.objective;
      any_written = true;
    } catch (const io::InputError& error) {
      log->warn("best so far not saved: {}", error.what());
    }
  };

  ga::RunControl control;
  control.interrupt = &g_interrupt;
  double last_line_s = -kProgressInterval_s;
  control.on_epoch = [&](const ga::EpochReport& e) {
    const double rate = e.elapsed_s > 0 ? e.evaluations / e.elapsed_s : 0.0;
    const double total = static_cast<double>(e.evaluations + e.cache_hits);
    // Every epoch at debug level; at info the first, the last and one per interval.
    const bool shown = e.generation == 0 || e.generation >= e.generations ||
                       e.elapsed_s - last_line_s >= kProgressInterval_s;
    if (shown) last_line_s = e.elapsed_s;
    log->log(
        shown ? spdlog::level::info : spdlog::level::debug,
        "gen {:>6}/{}  best E {:.4f}  T {:.3f} s  collisions {}  {:.0f} eval/s (cache {:.0f} %)  "
        "elapsed {}  remaining {}",
        e.generation, e.generations, e.best->objective, e.best->cycle_time, e.best->collisions,
        rate, total > 0 ? 100.0 * e.cache_hits / total : 0.0, duration_text(e.elapsed_s),
        duration_text(remaining_s(e, options.stopping.time_limit_s)));
    write_best_so_far(*e.best_chromosome, *e.best, e.generation);
  };
  control.on_improvement = [&](const ga::Improvement& i) {
    write_best_so_far(i.chromosome, i.evaluation, i.generation);
  };
  // A resumed run takes its first checkpoint at its first epoch boundary.
  double last_checkpoint_s = 0;
  if (!checkpoint_path.empty()) {
    control.checkpoint_due = [&](double elapsed_s) {
      if (elapsed_s - last_checkpoint_s < o.checkpoint_every_s) return false;
      last_checkpoint_s = elapsed_s;
      return true;
    };
    control.on_checkpoint = [&](const nlohmann::json& state) {
      try {
        const auto t0 = std::chrono::steady_clock::now();
        const nlohmann::json doc =
            io::checkpoint_to_json(cell, archipelago->settings(), seeded_from, state);
        const std::string text = doc.dump() + "\n";
        io::write_text_atomically(checkpoint_path, text);
        log->debug("checkpoint at generation {} written to {} ({} bytes, {:.1f} ms)",
                   state.value("done", 0), checkpoint_path, text.size(),
                   std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                       .count());
      } catch (const io::InputError& error) {
        log->warn("checkpoint not saved (the search goes on): {}", error.what());
      }
    };
  }

  ga::SearchResult result;
  {
    StopSignals signals;
    result = archipelago->run(control);
  }

  const Schedule schedule = decode(problem, result.best);
  const Evaluation evaluation = evaluator.evaluate(schedule);
  if (evaluation.objective != result.best_evaluation.objective)
    log->warn("re-evaluating the best schedule gave E {} instead of the search's {}",
              evaluation.objective, result.best_evaluation.objective);

  io::ResultInfo info;
  info.status = std::string(ga::to_string(result.status));
  info.search = search_json_with_presets(options, result, seeded_from);
  info.history = history_json(result);
  const nlohmann::json out = io::result_to_json(problem, schedule, evaluation, info);
  const std::string csv = o.history_csv.empty() ? std::string() : history_csv(result);

  if (!o.history_csv.empty()) io::write_text_atomically(o.history_csv, csv);
  emit_json(out, o.out);
  if (result.status == ga::Status::interrupted && !checkpoint_path.empty())
    log->info("search state saved in {}; continue with --resume {}", checkpoint_path,
              checkpoint_path);

  const double total = static_cast<double>(result.evaluations + result.cache_hits);
  log->info("{} after {} generations in {}: E {:.4f}, T {:.3f} s, {} collisions, {} unreachable",
            info.status, result.generations, duration_text(result.wall_time_s),
            evaluation.objective, evaluation.cycle_time, evaluation.collisions,
            evaluation.unreachable);
  for (int b = 0; b < static_cast<int>(schedule.tours.size()); ++b)
    log->info("  {:<8} t {:.3f} s: {}", cell.robots[b].name, schedule.tours[b].cycle_time,
              tour_text(problem, b, schedule.tours[b]));
  log->info("  {} evaluations, {} cache hits ({:.0f} %), {:.0f} members/s on {} thread(s){}",
            result.evaluations, result.cache_hits,
            total > 0 ? 100.0 * result.cache_hits / total : 0.0,
            result.wall_time_s > 0 ? total / result.wall_time_s : 0.0, result.threads,
            o.out.empty() ? std::string() : "; result in " + o.out);

  if (result.status == ga::Status::interrupted) {
    std::fflush(stdout);
    std::cout.flush();
    log->flush();
    std::exit(kExitInterrupted);  // main maps only errors to codes; this run succeeded
  }
}

}  // namespace

void register_solve(CLI::App& app) {
  auto opts = std::make_shared<SolveOptions>();
  CLI::App* sub = app.add_subcommand(
      "solve",
      "Schedule the cell with the paper's genetic algorithm (or the memetic preset) on an "
      "island model and write the result (MODEL.md §8); options override the config's search "
      "block");
  sub->add_option("CONFIG", opts->config, "Cell config (JSON)")->required();
  sub->add_option("--out", opts->out,
                  "Write the result to this file (atomically) instead of stdout");
  auto add = [&](const char* field, CLI::Option* option) {
    opts->overrides.push_back({field, option});
  };
  add("preset", sub->add_option("--preset", opts->preset,
                                "Search preset: `paper` (the paper's GA: population 150, 400 "
                                "generations, rates 0.75/0.004, 10 % seeding) or `memetic` (local "
                                "search on every child, exact configurations, diversity; "
                                "population 25, 150 generations, rates 1/0.02); options given "
                                "here still win")
                    ->check(CLI::IsMember(ga::preset_names())));
  add("island_presets",
      sub->add_option("--island-presets", opts->island_presets,
                      "Presets of the islands, island i running entry i mod count (e.g. "
                      "paper,memetic); parameters still come from --preset and the options")
          ->delimiter(',')
          ->check(CLI::IsMember(ga::preset_names())));
  add("seed", sub->add_option("--seed", opts->seed, "Random seed"));
  add("islands", sub->add_option("--islands", opts->islands, "Number of islands K"));
  add("threads", sub->add_option("--threads", opts->threads, "Threads (0 = all cores)"));
  add("population", sub->add_option("--population", opts->population, "Members per island"));
  add("generations", sub->add_option("--generations", opts->generations, "Generation budget"));
  add("migration_interval", sub->add_option("--migration-interval", opts->migration_interval,
                                            "Generations between migrations"));
  add("migrants", sub->add_option("--migrants", opts->migrants,
                                  "Best distinct members each island sends to its neighbours"));
  add("topology", sub->add_option("--topology", opts->topology, "ring, fully_connected or none")
                      ->check(CLI::IsMember({"ring", "fully_connected", "none"})));
  add("time_limit_s", sub->add_option("--time-limit", opts->time_limit,
                                      "Stop after this many seconds of wall time (0 = none)"));
  add("target",
      sub->add_option("--target", opts->target, "Stop once the best E ≤ this (0 = none)"));
  add("stall_generations", sub->add_option("--stall", opts->stall,
                                           "Stop after this many generations without improvement"));
  sub->add_option("--checkpoint", opts->checkpoint,
                  "Save the whole search state to this file (atomically) at epoch boundaries, at "
                  "most every --checkpoint-every seconds, and on SIGINT/SIGTERM");
  sub->add_option("--checkpoint-every", opts->checkpoint_every_s,
                  "Seconds between checkpoints (taken at the next epoch boundary; 0 = every epoch)");
  sub->add_option("--resume", opts->resume,
                  "Continue the run saved in this checkpoint (same config and search options; the "
                  "thread count may differ); checkpoints go back to it unless --checkpoint is given");
  sub->add_option("--seed-from", opts->seed_from,
                  "Seed 10 % (seeding_fraction) of each initial population from this result");
  sub->add_option("--history", opts->history_csv, "Also write the per-generation history as CSV");
  sub->add_flag("--quiet,-q", opts->quiet, "No progress or summary on stderr");
  sub->add_option("--log-level", opts->log_level,
                  "trace, debug, info, warn, error, critical or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  sub->callback([opts] { run_solve(*opts); });
}

}  // namespace cellsched::cli
