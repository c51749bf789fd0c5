// cellsched command line: subcommands register themselves (commands.hpp); main turns a command's
// outcome into the exit code, and errors into 2 (bad input or arguments: message on stderr,
// nothing on stdout) or 1 (anything else: a bug or the environment failing).
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cellsched/error.hpp"
#include "commands.hpp"

namespace {

constexpr int kExitInputError = 2;
constexpr int kExitInternalError = 1;
/// 128 + SIGINT, the shell's convention for a run stopped by a signal.
constexpr int kExitInterrupted = 130;

int exit_code(cellsched::cli::Outcome outcome) {
  switch (outcome) {
    case cellsched::cli::Outcome::interrupted: return kExitInterrupted;
    case cellsched::cli::Outcome::rejected: return kExitInputError;
    case cellsched::cli::Outcome::done: break;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cellsched::cli;
  CLI::App app{"cellsched: time-optimal task scheduling for two robot arms (docs/model.md)",
               "cellsched"};
  app.set_version_flag("--version", std::string("cellsched ") + CELLSCHED_VERSION);
  app.require_subcommand(1);

  Outcome outcome = Outcome::done;
  for (auto* register_command :
       {register_fk, register_ik, register_inspect, register_generate, register_evaluate,
        register_solve, register_exact, register_two_phase, register_report, register_serve})
    register_command(app, outcome);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // help and version: printed on stdout, code 0
    return code == 0 ? 0 : kExitInputError;
  } catch (const cellsched::InputError& e) {
    std::cerr << "cellsched: error: " << e.what() << '\n';
    return kExitInputError;
  } catch (const std::exception& e) {
    std::cerr << "cellsched: internal error: " << e.what() << '\n';
    return kExitInternalError;
  }
  return exit_code(outcome);
}
