// `cellsched exact`: the relaxed optimum T* and the exact optimum under the collision model
// (MODEL.md §7, include/cellsched/solvers/exact.hpp).
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cellsched/error.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/solvers/bound.hpp"
#include "cellsched/solvers/exact.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace cellsched::cli {

namespace {

struct ExactOptions {
  std::string config;
  std::string out;
  double budget_s = 60.0;
  std::string max_memory = "8G";
  int threads = -1;  // −1: the config's search.threads
  bool relaxed_only = false;
  bool bound_only = false;
};

/// "8G", "512M", "1.5GiB", "1048576": bytes (K, M, G, T are powers of 1024).
std::size_t parse_bytes(const std::string& text) {
  auto fail = [&](const std::string& why) -> std::size_t {
    throw InputError("--max-memory: \"" + text + "\" " + why +
                     " (give bytes, or a number with K, M, G or T, e.g. 8G)");
  };
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return fail("is not a size");
  }
  std::string unit = text.substr(used);
  if (unit.size() >= 2 && (unit.substr(1) == "B" || unit.substr(1) == "iB"))
    unit = unit.substr(0, 1);
  double scale = 1;
  if (unit.empty() || unit == "B")
    scale = 1;
  else if (unit == "K" || unit == "k")
    scale = 1024.0;
  else if (unit == "M" || unit == "m")
    scale = 1024.0 * 1024;
  else if (unit == "G" || unit == "g")
    scale = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "t")
    scale = 1024.0 * 1024 * 1024 * 1024;
  else
    return fail("has an unknown unit");
  if (!std::isfinite(value) || value <= 0) return fail("is not a positive size");
  const double bytes = value * scale;
  if (bytes >= static_cast<double>(std::numeric_limits<std::size_t>::max()))
    return fail("is too large");
  return static_cast<std::size_t>(bytes);
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// --bound-only: the relaxed lower bound of MODEL.md §7 with a quick balanced schedule, any N.
void run_bound_only(const ExactOptions& o, const Problem& problem,
                    std::chrono::steady_clock::time_point start) {
  const bound::Result b = bound::relaxed_lower_bound(problem);
  const Schedule s = bound::balanced_schedule(problem);
  const Evaluation e = BatchEvaluator(problem).evaluate(s);
  io::ResultInfo info;
  info.search = {{"solver", "exact"},
                 {"mode", "bound"},
                 {"relaxed_lower_bound_s", b.cycle_time},
                 {"schedule_from", "balanced"},
                 {"gap_to_schedule", e.cycle_time > 0 ? 1.0 - b.cycle_time / e.cycle_time : 0.0},
                 {"bound_time_s", b.wall_time_s},
                 {"wall_time_s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  emit_json(io::result_to_json(problem, s, e, info), o.out);
}

void run_exact(const ExactOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (!(o.budget_s >= 0) || !std::isfinite(o.budget_s))
    throw InputError("--budget: must be a number of seconds ≥ 0 (0 = no limit)");
  if (o.threads < -1) throw InputError("--threads: must be ≥ 0 (0 = all cores)");
  exact::Options opts;
  opts.budget_s = o.budget_s;
  opts.max_memory = parse_bytes(o.max_memory);

  const io::Config config = read_config(o.config);
  // `wait` mode: each schedule with its waits, T* still a lower bound (MODEL.md §7).
  const Cell& cell = config.cell;
  if (!o.out.empty()) io::check_output_path(o.out);
  opts.threads = o.threads >= 0 ? o.threads : config.search.threads;
  const Problem problem(cell);
  if (o.bound_only) return run_bound_only(o, problem, start);
  try {
    exact::check_solvable(problem, opts.max_memory,
                          opts.budget_s);  // before any table is allocated
  } catch (const InputError& e) {
    throw e.in_file(o.config);
  }

  const exact::Result r =
      o.relaxed_only ? exact::relaxed_optimum(problem, opts) : exact::solve(problem, opts);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  io::ResultInfo info;
  switch (r.stop) {
    case exact::StopReason::optimal:
    case exact::StopReason::exhausted: info.status = "completed"; break;
    case exact::StopReason::budget: info.status = "time_limit"; break;
    case exact::StopReason::memory: info.status = "stalled"; break;
  }
  info.search = {{"solver", "exact"},
                 {"mode", o.relaxed_only ? "relaxed" : "collisions"},
                 {"relaxed_optimum_s", finite_or_null(r.relaxed_optimum)},
                 {"lower_bound_s", finite_or_null(r.lower_bound)},
                 {"objective_lower_bound", finite_or_null(r.objective_lower_bound)},
                 {"relaxed_lower_bound_s", bound::relaxed_lower_bound(problem).cycle_time},
                 {"certified", r.certified},
                 {"stop_reason", exact::to_string(r.stop)},
                 {"budget_s", o.budget_s},
                 {"max_memory_bytes", opts.max_memory},
                 {"dp_memory_bytes", r.dp_memory_bytes},
                 {"search_memory_bytes", r.search_memory_bytes},
                 {"threads", r.threads},
                 {"schedules_checked", r.schedules_checked},
                 {"tours_enumerated", r.tours_enumerated},
                 {"partitions_opened", r.partitions_opened},
                 {"dp_time_s", r.dp_time_s},
                 {"search_time_s", r.search_time_s},
                 {"wall_time_s", wall}};
  const nlohmann::json result = io::result_to_json(problem, r.schedule, r.evaluation, info);
  emit_json(result, o.out);
}

}  // namespace

void register_exact(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<ExactOptions>();
  CLI::App* sub = app.add_subcommand(
      "exact",
      "Relaxed optimum T* (Held-Karp, collisions ignored) and the exact optimum under the "
      "collision model (schedules enumerated in increasing cycle time from T*)");
  sub->add_option("CONFIG", opts->config, "Cell config (JSON)")->required();
  sub->add_option("--out", opts->out, "Write the result to this file instead of stdout");
  sub->add_option("--budget", opts->budget_s,
                  "Wall-time budget in seconds (default 60; 0 = none); when it runs out the best "
                  "schedule found and the proven lower bound are reported");
  sub->add_option("--max-memory", opts->max_memory,
                  "Memory for the tables and the search, e.g. 8G (default), 512M or bytes");
  sub->add_option("--threads", opts->threads,
                  "Worker threads (default: the config's; 0 = all cores)");
  sub->add_flag("--relaxed-only", opts->relaxed_only,
                "Stop at T*: write the relaxed optimum schedule with its real collision count");
  sub->add_flag("--bound-only", opts->bound_only,
                "Any N: only the cycle-time lower bound (search.relaxed_lower_bound_s), with the "
                "two-phase schedule");
  sub->callback([opts, &outcome] {
    run_exact(*opts);
    outcome = Outcome::done;
  });
}

}  // namespace cellsched::cli
