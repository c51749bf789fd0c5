// libFuzzer target: bytes → io::parse_cell_text (JSON syntax, duplicate keys, nesting and size
// limits, every validation of MODEL.md §8). Bad input must end in cellsched::InputError and nothing
// else; any other exception, a crash or a sanitizer report is a bug. A cell that loads must also
// survive the rest of what `load_cell` users do with it: io::cell_to_json must give a config that
// loads back, the Problem tables must build, and a schedule of it must have a finite objective.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/io/cell_json.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/problem.hpp"

namespace {

/// Bigger cells are only parsed: the Problem tables grow as (8N)², which would slow the run.
constexpr std::size_t kMaxTasksForProblem = 64;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cellsched::Cell cell;
  try {
    cell = cellsched::io::parse_cell_text(text, "fuzz.json");
  } catch (const cellsched::InputError&) {
    return 0;  // refused with a message: the expected outcome for most inputs
  }
  // A loaded cell written back as a config must load again (throws cellsched::InputError otherwise,
  // which libFuzzer reports as a crash).
  const nlohmann::json written = cellsched::io::cell_to_json(cell);
  const cellsched::Cell reloaded = cellsched::io::parse_cell(written, "fuzz.json (written back)");
  if (reloaded.tasks.size() != cell.tasks.size() || reloaded.robots.size() != cell.robots.size())
    __builtin_trap();
  if (cell.tasks.size() <= kMaxTasksForProblem) {
    const cellsched::Problem problem(cell);
    // Some schedule of it (tasks in file order, split in half, first genes) has a finite cycle
    // time and objective: results never hold an infinite or NaN number (MODEL.md §4, §8).
    cellsched::Chromosome c;
    const int n = problem.n_tasks();
    for (int p = 0; p < n; ++p) c.seq.push_back(p);
    c.cfg.assign(c.seq.size(), 0);
    c.split.assign(c.seq.size() - 2, 0);
    for (std::size_t i = 0; i < c.split.size() / 2; ++i) c.split[i] = 1;
    const cellsched::Evaluation e = cellsched::BatchEvaluator(problem, false).evaluate(c);
    if (!std::isfinite(e.cycle_time) || !std::isfinite(e.objective)) __builtin_trap();
  }
  return 0;
}
