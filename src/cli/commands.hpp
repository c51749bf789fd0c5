// Subcommands of the cellsched CLI. Each lives in its own cmd_<name>.cpp and adds itself to the
// application here; main.cpp calls every register_* function and maps errors to exit codes
// (io::InputError and parse errors → 2, other exceptions → 1).
//
// A command computes its whole output before printing any of it, so that an error leaves stdout
// empty.
#pragma once

namespace CLI {
class App;
}

namespace cellsched::cli {

/// `fk --model M --joints-deg q1…q6 [--tool-xyz X Y Z]`: flange, TCP and link points.
void register_fk(CLI::App& app);
/// `ik --model M --xyz X Y Z --rpy-deg R P Y [--tool-xyz X Y Z]`: all eight IK solutions.
void register_ik(CLI::App& app);
/// `inspect CONFIG [--json]`: per task and robot the valid configurations, summary and warnings.
void register_inspect(CLI::App& app);

/// `generate --points N --seed S [--layout facing|side-by-side|mixed] [--out CONFIG]`: a
/// reproducible random cell config.
void register_generate(CLI::App& app);
/// `evaluate CONFIG SCHEDULE.json [--out RESULT.json]`: a schedule checked and re-evaluated.
void register_evaluate(CLI::App& app);
/// `exact CONFIG [--out RESULT.json] [--budget S] [--max-memory 8G] [--threads N]`: T* and the
/// exact optimum under the collision model.
void register_exact(CLI::App& app);
/// `two-phase CONFIG [--out RESULT.json]`: the paper's two-phase baseline.
void register_two_phase(CLI::App& app);

/// `report RESULT.json --config CELL.json [--out report.html]`: the self-contained HTML report.
void register_report(CLI::App& app);

/// `solve CONFIG [--out RESULT.json] [search options]`: the paper's GA on the island model.
void register_solve(CLI::App& app);

}  // namespace cellsched::cli
