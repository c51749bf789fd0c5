// `cellsched evaluate CONFIG SCHEDULE.json`: checks a schedule against the cell and writes it back
// as a result with every derived field recomputed (MODEL.md §8).
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace cellsched::cli {

namespace {

struct EvaluateOptions {
  std::string config;
  std::string schedule;
  std::string out;
};

void run_evaluate(const EvaluateOptions& o) {
  const Cell cell = read_cell(o.config);
  if (!o.out.empty()) io::check_output_path(o.out);
  const Problem problem(cell);
  const Schedule schedule = io::load_schedule(problem, o.schedule);
  const BatchEvaluator evaluator(problem);
  const Evaluation evaluation = evaluator.evaluate(schedule);
  io::ResultInfo info;
  info.search = {{"solver", "evaluate"}};
  const nlohmann::json result = io::result_to_json(problem, schedule, evaluation, info);
  emit_json(result, o.out);
}

}  // namespace

void register_evaluate(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<EvaluateOptions>();
  CLI::App* sub = app.add_subcommand(
      "evaluate",
      "Check a schedule (result format; tours of task + config suffice) against a cell "
      "and write the result with cycle times, collisions and objective recomputed");
  sub->add_option("CONFIG", opts->config, "Cell config (JSON)")->required();
  sub->add_option("SCHEDULE", opts->schedule, "Schedule or result file (JSON)")->required();
  sub->add_option("--out", opts->out, "Write the result to this file instead of stdout");
  sub->callback([opts, &outcome] {
    run_evaluate(*opts);
    outcome = Outcome::done;
  });
}

}  // namespace cellsched::cli
