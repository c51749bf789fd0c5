// cellsched command line: subcommands register themselves (commands.hpp); errors map to exit codes
// 2 (bad input or arguments: message on stderr, nothing on stdout) and 1 (anything else).
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cellsched/io/config.hpp"
#include "commands.hpp"

namespace {

constexpr int kExitInputError = 2;
constexpr int kExitInternalError = 1;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellsched: time-optimal task scheduling for two robot arms (MODEL.md)", "cellsched"};
  app.set_version_flag("--version", std::string("cellsched ") + CELLSCHED_VERSION);
  app.require_subcommand(1);

  cellsched::cli::register_fk(app);
  cellsched::cli::register_ik(app);
  cellsched::cli::register_inspect(app);
  cellsched::cli::register_generate(app);
  cellsched::cli::register_evaluate(app);
  cellsched::cli::register_solve(app);
  cellsched::cli::register_exact(app);
  cellsched::cli::register_two_phase(app);
  cellsched::cli::register_report(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // help and version: printed on stdout, code 0
    return code == 0 ? 0 : kExitInputError;
  } catch (const cellsched::io::InputError& e) {
    std::cerr << "cellsched: error: " << e.what() << '\n';
    return kExitInputError;
  } catch (const std::exception& e) {
    std::cerr << "cellsched: internal error: " << e.what() << '\n';
    return kExitInternalError;
  }
  return 0;
}
