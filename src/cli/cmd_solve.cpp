// `cellsched solve CONFIG`: the GA on the island model (docs/model.md §6) and the result file (§8).
// The search settings come from the config's `search` block with the command line applied, both
// through the settings table (ga/settings.hpp). SIGINT/SIGTERM stop the search at the next
// generation boundary: the best-so-far result is written with status "interrupted" and the
// outcome is Outcome::interrupted. --checkpoint and --resume save and continue the whole search
// state (§9); --out holds the best schedule so far (status "running") from the first epoch.
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <csignal>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/io/checkpoint.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/solvers/bound.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "ranks.hpp"
#include "report.hpp"
#include "solve_certify.hpp"
#include "solve_output.hpp"

namespace cellsched::cli {

namespace {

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

/// A search setting given on the command line: its table row and the text given.
struct SettingOption {
  const ga::Setting* row = nullptr;
  std::string text;
  CLI::Option* option = nullptr;
  bool given() const { return option->count() > 0; }
};

struct SolveOptions {
  std::string config;
  std::string out;
  std::string checkpoint;
  double checkpoint_every_s = 60;
  std::string resume;
  std::string seed_from;
  std::string history_csv;
  std::string report;
  std::string log_level = "info";
  bool quiet = false;
  std::vector<SettingOption> settings;  ///< one per row of the settings table

  const SettingOption* given(std::string_view key) const {
    for (const SettingOption& s : settings)
      if (s.row->key == key && s.given()) return &s;
    return nullptr;
  }
};

/// The error of a setting: at its option where the command line gave it, else in the config.
InputError setting_error(const SolveOptions& o, const ga::SettingError& bad) {
  if (const SettingOption* s = o.given(bad.field))
    return InputError(at(std::string(s->row->flag)), bad.message);
  return InputError(at(o.config, "/search/" + bad.field), bad.message);
}

/// The config's settings with the command line applied (a given preset first, then each option),
/// validated once.
ga::SearchSettings solve_settings(const io::Config& config, const SolveOptions& o) {
  ga::SearchSettings s = config.search;
  const auto apply = [&](const SettingOption& given) {
    if (const auto bad = ga::parse_setting_text(*given.row, given.text, s))
      throw InputError(at(std::string(given.row->flag)), *bad);
  };
  if (const SettingOption* preset = o.given("preset")) {
    apply(*preset);
    ga::apply_preset(s, s.preset);
  }
  for (const SettingOption& given : o.settings)
    if (given.given() && given.row->key != "preset") apply(given);
  if (const auto bad = ga::validate(s, static_cast<int>(config.cell.tasks.size())))
    throw setting_error(o, *bad);
  return s;
}

std::shared_ptr<spdlog::logger> make_logger(const SolveOptions& o) {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>("solve", sink);
  logger->set_pattern("%^[%T.%e] %v%$");
  logger->set_level(o.quiet ? spdlog::level::off : spdlog::level::from_str(o.log_level));
  return logger;
}

/// Refuses, before the search starts, an output path that cannot be written (a write can still
/// fail later, e.g. on a full disk: that is reported then).
void require_writable(const std::string& path, const char* option) {
  try {
    io::check_output_path(path);
  } catch (const InputError& e) {
    throw InputError(std::string(option) + ": " + e.what());
  }
}

/// The chromosome of a previous result to seed the initial populations from, if asked.
std::optional<Chromosome> load_seed(const Problem& problem, const std::string& path) {
  if (path.empty()) return std::nullopt;
  const Schedule previous = io::load_schedule(problem, path);
  try {
    return encode(problem, previous);
  } catch (const std::invalid_argument& e) {
    throw InputError(path + ": cannot seed the search from this schedule: " + e.what());
  }
}

/// The best schedule so far in --out (status "running"), written when it improves: from the
/// island that found it, before that island goes on (an island improving on a best that another
/// island already wrote writes nothing), so that a run killed at any moment leaves the best found
/// so far. A failed write is reported and the search goes on.
class BestSoFarFile {
 public:
  BestSoFarFile(const SolveOptions& o, const BatchEvaluator& evaluator,
                const ga::SearchSettings& settings, const std::string& seeded_from,
                spdlog::logger& log)
      : o_(o),
        problem_(evaluator.problem()),
        evaluator_(evaluator),
        settings_(settings),
        seeded_from_(seeded_from),
        log_(log) {}

  void write(const Chromosome& c, const Evaluation& e, int generation) {
    if (o_.out.empty()) return;
    const std::lock_guard<std::mutex> lock(mutex_);
    if (any_written_ && !(e.objective < best_written_)) return;
    io::ResultInfo info;
    info.status = "running";
    info.search = running_search_json(settings_, generation, seeded_from_);
    info.evaluator = &evaluator_;  // its checkers: no new collision model per write
    try {
      io::write_json_atomically(o_.out, io::result_to_json(problem_, decode(problem_, c), e, info));
      best_written_ = e.objective;
      any_written_ = true;
    } catch (const InputError& error) {
      log_.warn("best so far not saved: {}", error.what());
    }
  }

 private:
  const SolveOptions& o_;
  const Problem& problem_;
  const BatchEvaluator& evaluator_;
  const ga::SearchSettings& settings_;
  const std::string& seeded_from_;
  spdlog::logger& log_;
  std::mutex mutex_;
  double best_written_ = std::numeric_limits<double>::infinity();
  bool any_written_ = false;
};

/// Everything one `solve` run holds: the problem, the settings, the archipelago and its files.
class SolveRun {
 public:
  SolveRun(const SolveOptions& o, const io::Config& config, const ga::Ranks& ranks)
      : o_(o),
        config_(config),
        ranks_(ranks),
        lead_(ranks.rank() == 0),
        log_(make_logger(o)),
        problem_(config.cell),
        evaluator_(problem_),
        settings_(solve_settings(config, o)),
        seeded_from_(o.seed_from) {}

  Outcome run();

 private:
  void prepare();
  void resume();
  ga::RunControl control(BestSoFarFile& best, ProgressLog& progress);
  void write_checkpoint(const nlohmann::json& state);
  Outcome finish(const ga::SearchResult& result);

  const SolveOptions& o_;
  const io::Config& config_;
  const ga::Ranks& ranks_;
  const bool lead_;  ///< rank 0 (in-process: always): the only one that logs and writes files
  std::shared_ptr<spdlog::logger> log_;
  Problem problem_;
  BatchEvaluator evaluator_;
  ga::SearchSettings settings_;
  std::string seeded_from_;
  std::string checkpoint_path_;
  std::optional<Chromosome> seed_;
  std::unique_ptr<ga::Archipelago> archipelago_;
  double last_checkpoint_s_ = 0;  ///< a resumed run checkpoints at its first epoch boundary
  HistoryCsv history_csv_;        ///< every generation, for --history
  double relaxed_bound_ = 0;      ///< MODEL.md §7: every reachable schedule has T ≥ this
  Certification certification_;   ///< exact first (certify_share), before the GA
};

void SolveRun::prepare() {
  if (!lead_) log_->set_level(spdlog::level::off);
  seed_ = load_seed(problem_, o_.seed_from);
  relaxed_bound_ = bound::relaxed_lower_bound(problem_).cycle_time;
  archipelago_ = std::make_unique<ga::Archipelago>(evaluator_, settings_, seed_);
  resume();
  // Checkpoints go to --checkpoint, or back to the file resumed from (run_solve checked it).
  checkpoint_path_ = o_.checkpoint.empty() ? o_.resume : o_.checkpoint;
  log_->info(
      "solve {}: {} tasks (T ≥ {:.4f} s), preset {}, {} island(s) × {} members, {} generations, "
      "seed {}{}{}",
      o_.config, problem_.n_tasks(), relaxed_bound_, ga::to_string(settings_.preset),
      settings_.islands, settings_.ga.population, settings_.stopping.generations, settings_.seed,
      seed_ ? ", seeded from " + o_.seed_from : std::string(),
      o_.resume.empty() ? std::string() : ", resumed from " + o_.resume);
}

/// Resuming: the checkpoint must be of this cell and these settings; its state must fit them.
void SolveRun::resume() {
  if (o_.resume.empty()) return;
  const io::Checkpoint checkpoint =
      io::load_checkpoint(o_.resume, config_.cell, archipelago_->settings());
  try {
    archipelago_->restore(checkpoint.state);
  } catch (const InputError& e) {
    throw e.under("/state").in_file(o_.resume);
  }
  seeded_from_ = checkpoint.seeded_from;
}

void SolveRun::write_checkpoint(const nlohmann::json& state) {
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const nlohmann::json doc =
        io::checkpoint_to_json(config_.cell, archipelago_->settings(), seeded_from_, state);
    const std::string text = doc.dump() + "\n";
    io::write_text_atomically(checkpoint_path_, text);
    log_->debug(
        "checkpoint at generation {} written to {} ({} bytes, {:.1f} ms)", state.value("done", 0),
        checkpoint_path_, text.size(),
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  } catch (const InputError& error) {
    log_->warn("checkpoint not saved (the search goes on): {}", error.what());
  }
}

ga::RunControl SolveRun::control(BestSoFarFile& best, ProgressLog& progress) {
  ga::RunControl control;
  control.interrupt = &g_interrupt;
  control.ranks = &ranks_;
  if (!lead_) return control;  // the other ranks search; rank 0 reports and writes
  control.on_epoch = [&best, &progress](const ga::EpochReport& e) {
    progress(e);
    best.write(*e.best_chromosome, *e.best, e.generation);  // where an earlier write failed
  };
  control.on_improvement = [&best](const ga::Improvement& i) {
    best.write(i.chromosome, i.evaluation, i.generation);
  };
  if (!o_.history_csv.empty())
    control.on_generation = [this](const ga::GenerationRecord& g) { history_csv_.add(g); };
  if (checkpoint_path_.empty()) return control;
  control.checkpoint_due = [this](double elapsed_s) {
    if (elapsed_s - last_checkpoint_s_ < o_.checkpoint_every_s) return false;
    last_checkpoint_s_ = elapsed_s;
    return true;
  };
  control.on_checkpoint = [this](const nlohmann::json& state) { write_checkpoint(state); };
  return control;
}

Outcome SolveRun::finish(const ga::SearchResult& result) {
  const Schedule schedule = decode(problem_, result.best);
  const Evaluation evaluation = evaluator_.evaluate(schedule);
  if (evaluation.objective != result.best_evaluation.objective)
    log_->warn("re-evaluating the best schedule gave E {} instead of the search's {}",
               evaluation.objective, result.best_evaluation.objective);
  io::ResultInfo info;
  info.status = std::string(ga::to_string(result.status));
  info.search = search_json(settings_, result, seeded_from_);
  info.evaluator = &evaluator_;
  info.search["relaxed_lower_bound_s"] = relaxed_bound_;
  add_certification(info.search, certification_);
  info.history = history_json(result);
  const bool interrupted = result.status == ga::Status::interrupted;
  if (!lead_) return interrupted ? Outcome::interrupted : Outcome::done;
  const nlohmann::json out = io::result_to_json(problem_, schedule, evaluation, info);
  if (!o_.history_csv.empty()) io::write_text_atomically(o_.history_csv, history_csv_.text());
  emit_json(out, o_.out);
  if (!o_.report.empty()) {
    write_report(problem_, out, o_.report);
    log_->info("report in {}", o_.report);
  }
  if (!checkpoint_path_.empty() && !certification_.certified())
    log_->info("search state saved in {}; continue with --resume {}{}", checkpoint_path_,
               checkpoint_path_, interrupted ? "" : " and a larger --generations");
  log_summary(*log_, problem_, result, evaluation, schedule, o_.out);
  log_->flush();
  return interrupted ? Outcome::interrupted : Outcome::done;
}

Outcome SolveRun::run() {
  prepare();
  BestSoFarFile best(o_, evaluator_, settings_, seeded_from_, *log_);
  ProgressLog progress(log_, settings_.stopping.time_limit_s);
  ga::RunControl run_control = control(best, progress);
  ga::SearchResult result;
  {
    StopSignals signals;
    // Exact first where asked (one process, a fresh run): a certified optimum needs no GA.
    const char* not_here = !o_.resume.empty()  ? "a resumed run"
                           : ranks_.size() > 1 ? "islands over several ranks"
                                               : "";
    certification_ =
        certify(problem_, settings_, not_here,
                seed_ ? std::optional<Schedule>(decode(problem_, *seed_)) : std::nullopt, *log_);
    if (certification_.certified()) return finish(certified_result(evaluator_, certification_));
    run_control.elapsed_before_s = certification_.time_s;
    result = archipelago_->run(run_control);
  }
  return finish(result);
}

namespace {

/// Over several ranks every rank checks the same input, and an error is said once, by rank 0 (its
/// own, else the first other rank's, named): true when some rank found one. A rank that exits 2
/// first would make mpirun end the job, which could cut rank 0 off before its message, so every
/// rank waits for rank 0 to have said it.
bool rejected_by_any(const ga::Ranks& ranks, const std::optional<InputError>& error) {
  if (!ranks.any(error.has_value())) return false;
  const std::vector<std::string> said = ranks.all_gather(error ? error->what() : "");
  if (ranks.rank() == 0)
    for (std::size_t r = 0; r < said.size(); ++r)
      if (!said[r].empty()) {
        std::cerr << "cellsched: error: " << (r == 0 ? "" : "rank " + std::to_string(r) + ": ")
                  << said[r] << std::endl;
        break;
      }
  ranks.any(false);
  return true;
}

}  // namespace

Outcome run_solve(const SolveOptions& o) {
  const std::unique_ptr<ga::Ranks> ranks = make_ranks();
  std::optional<io::Config> config;
  std::optional<InputError> bad;
  try {
    if (!(o.checkpoint_every_s >= 0) || !std::isfinite(o.checkpoint_every_s))
      throw InputError("--checkpoint-every: must be a number of seconds, 0 or more");
    config = read_config(o.config);
  } catch (const InputError& e) {
    bad = e;
  }
  if (rejected_by_any(*ranks, bad)) return Outcome::rejected;
  // Output paths fail before the search, not after it (rank 0 writes them; the other ranks stop
  // with it).
  if (ranks->rank() == 0) {
    try {
      if (!o.out.empty()) require_writable(o.out, "--out");
      if (!o.history_csv.empty()) require_writable(o.history_csv, "--history");
      if (!o.report.empty()) require_writable(o.report, "--report");
      const std::string& checkpoint = o.checkpoint.empty() ? o.resume : o.checkpoint;
      if (!checkpoint.empty()) require_writable(checkpoint, "--checkpoint");
    } catch (const InputError& e) {
      bad = e;
    }
  }
  if (rejected_by_any(*ranks, bad)) return Outcome::rejected;
  SolveRun run(o, *config, *ranks);
  return run.run();
}

/// The help of a setting's option: its line, range and default from the table.
std::string setting_help(const ga::Setting& row) {
  return std::string(row.help) + " (" + ga::setting_range_text(row) + "; default " +
         ga::setting_default_text(row) + ")";
}

/// The value names `--help` shows, by SettingType.
constexpr std::string_view kTypeNames[] = {"INT",    "UINT",     "NUMBER",
                                           "PRESET", "PRESET,…", "TOPOLOGY"};

void add_setting_options(CLI::App& sub, SolveOptions& o) {
  o.settings.reserve(ga::settings_table().size());
  for (const ga::Setting& row : ga::settings_table()) {
    SettingOption& s = o.settings.emplace_back();
    s.row = &row;
    s.option = sub.add_option(std::string(row.flag), s.text, setting_help(row))
                   ->type_name(std::string(kTypeNames[static_cast<std::size_t>(row.type)]));
  }
}

}  // namespace

void register_solve(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<SolveOptions>();
  CLI::App* sub = app.add_subcommand(
      "solve",
      "Schedule the cell with the paper's genetic algorithm (or the memetic preset) on an "
      "island model and write the result (docs/model.md §8); options override the config's "
      "search block");
  sub->add_option("CONFIG", opts->config, "Cell config (JSON)")->required();
  sub->add_option("--out", opts->out,
                  "Write the result to this file (atomically) instead of stdout");
  add_setting_options(*sub, *opts);
  sub->add_option("--checkpoint", opts->checkpoint,
                  "Save the whole search state to this file (atomically) at epoch boundaries, at "
                  "most every --checkpoint-every seconds, on SIGINT/SIGTERM and at the end");
  sub->add_option(
      "--checkpoint-every", opts->checkpoint_every_s,
      "Seconds between checkpoints (taken at the next epoch boundary; 0 = every epoch)");
  sub->add_option(
      "--resume", opts->resume,
      "Continue the run saved in this checkpoint (same config and search options; the "
      "thread count may differ, --generations may grow to extend a finished run); checkpoints "
      "go back to it unless --checkpoint is given");
  sub->add_option("--seed-from", opts->seed_from,
                  "Seed 10 % (seeding_fraction) of each initial population from this result");
  sub->add_option("--history", opts->history_csv, "Also write the per-generation history as CSV");
  sub->add_option("--report", opts->report,
                  "Also write the HTML report of the result (as `cellsched report`) to this file");
  sub->add_flag("--quiet,-q", opts->quiet, "No progress or summary on stderr");
  sub->add_option("--log-level", opts->log_level,
                  "trace, debug, info, warn, error, critical or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  sub->callback([opts, &outcome] { outcome = run_solve(*opts); });
}

}  // namespace cellsched::cli
