// `cellsched report RESULT.json --config CELL.json [--out report.html]`: the self-contained HTML
// report of a result (docs/model.md §8 "Report"; report.hpp).
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cellsched/io/files.hpp"
#include "cellsched/problem.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "report.hpp"

namespace cellsched::cli {

namespace {

struct ReportOptions {
  std::string result;
  std::string config;
  std::string out = "report.html";
};

void run_report(const ReportOptions& o) {
  const Cell cell = read_cell(o.config);
  io::check_output_path(o.out);
  const nlohmann::json result = io::read_json_file(o.result);
  const Problem problem(cell);
  io::write_text_atomically(o.out, report_html(problem, result, o.result));
  std::cout << o.out << '\n';
}

}  // namespace

void register_report(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "Write one self-contained HTML file (works offline) with a 3D replay, a Gantt chart, "
      "the convergence and a summary of a result");
  sub->add_option("RESULT", opts->result, "Result file of solve, exact, two-phase or evaluate")
      ->required();
  sub->add_option("--config", opts->config, "Cell config (JSON) the result belongs to")
      ->required();
  sub->add_option("--out", opts->out, "HTML file to write (default report.html)");
  sub->callback([opts, &outcome] {
    run_report(*opts);
    outcome = Outcome::done;
  });
}

}  // namespace cellsched::cli
