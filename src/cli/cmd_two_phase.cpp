// `cellsched two-phase`: the paper's Table 1 baseline (MODEL.md §7,
// include/cellsched/solvers/two_phase.hpp).
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/solvers/bound.hpp"
#include "cellsched/solvers/two_phase.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace cellsched::cli {

namespace {

struct TwoPhaseOptions {
  std::string config;
  std::string out;
  std::string coordination;  ///< empty: the config's coordination.mode
};

void run_two_phase(const TwoPhaseOptions& o) {
  // The plan ignores collisions; the mode only decides how its schedule is evaluated: free-running
  // or with the waits the evaluator inserts (MODEL.md §3b).
  Cell cell = read_cell(o.config);
  if (!o.coordination.empty())
    cell.coordination = o.coordination == "wait" ? Coordination::wait : Coordination::penalty;
  if (!o.out.empty()) io::check_output_path(o.out);
  const Problem problem(cell);
  const two_phase::Result r = two_phase::solve(problem);
  io::ResultInfo info;
  info.search = {{"solver", "two-phase"},
                 {"phase1_exact", r.plan.exact},
                 {"phase1_tour_length_m", r.plan.length},
                 {"wall_time_s", r.wall_time_s},
                 {"relaxed_lower_bound_s", bound::relaxed_lower_bound(problem).cycle_time}};
  const nlohmann::json result = io::result_to_json(problem, r.schedule, r.evaluation, info);
  emit_json(result, o.out);
}

}  // namespace

void register_two_phase(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<TwoPhaseOptions>();
  CLI::App* sub = app.add_subcommand(
      "two-phase",
      "The two-phase baseline: Cartesian split and tours first (exact for N <= 12), "
      "then the best configurations for those tours; E evaluated with collisions");
  sub->add_option("CONFIG", opts->config, "Cell config (JSON)")->required();
  sub->add_option("--out", opts->out, "Write the result to this file instead of stdout");
  sub->add_option("--coordination", opts->coordination,
                  "Evaluate the schedule free-running (penalty) or with the waits of wait mode "
                  "(default: the config's coordination.mode)")
      ->check(CLI::IsMember({"penalty", "wait"}));
  sub->callback([opts, &outcome] {
    run_two_phase(*opts);
    outcome = Outcome::done;
  });
}

}  // namespace cellsched::cli
