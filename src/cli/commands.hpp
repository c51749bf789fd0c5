// Subcommands of the cellsched CLI, each in its own cmd_<name>.cpp; a callback leaves how it ended
// in an Outcome, which main turns into the exit code (docs/architecture.md, Errors). A command
// computes its whole output before printing any of it, so that an error leaves stdout empty.
#pragma once

namespace CLI {
class App;
}

namespace cellsched::cli {

/// How a command that threw nothing ended.
enum class Outcome {
  done,         ///< its work is done (exit code 0)
  interrupted,  ///< stopped by SIGINT/SIGTERM, its best-so-far output written (exit code 130)
  rejected,     ///< bad input that another rank reported (exit code 2, nothing printed)
};

/// `fk --model M --joints-deg q1…q6 [--tool-xyz X Y Z]`: flange, TCP and link points.
void register_fk(CLI::App& app, Outcome& outcome);
/// `ik --model M --xyz X Y Z --rpy-deg R P Y [--tool-xyz X Y Z]`: all eight IK solutions.
void register_ik(CLI::App& app, Outcome& outcome);
/// `inspect CONFIG [--json]`: per task and robot the valid configurations, summary and warnings.
void register_inspect(CLI::App& app, Outcome& outcome);
/// `generate --points N --seed S [--layout facing|side-by-side|mixed] [--out CONFIG]`.
void register_generate(CLI::App& app, Outcome& outcome);
/// `evaluate CONFIG SCHEDULE.json [--out RESULT.json]`: a schedule checked and re-evaluated.
void register_evaluate(CLI::App& app, Outcome& outcome);
/// `exact CONFIG [--out RESULT.json] [--budget S] [--max-memory 8G] [--threads N]`.
void register_exact(CLI::App& app, Outcome& outcome);
/// `two-phase CONFIG [--out RESULT.json]`: the paper's two-phase baseline.
void register_two_phase(CLI::App& app, Outcome& outcome);
/// `report RESULT.json --config CELL.json [--out report.html]`: the self-contained HTML report.
void register_report(CLI::App& app, Outcome& outcome);
/// `solve CONFIG [--out RESULT.json] [search options] [--report FILE]`: the GA on the island model.
void register_solve(CLI::App& app, Outcome& outcome);
/// `serve [--listen HOST:PORT] [--data DIR] [--jobs K] …`: the job service (cmd_serve.cpp).
void register_serve(CLI::App& app, Outcome& outcome);

}  // namespace cellsched::cli
