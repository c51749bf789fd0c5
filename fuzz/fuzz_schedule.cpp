// libFuzzer target: bytes → io::parse_json_text → io::read_schedule against two shipped cells
// (PUMA 560s with configuration labels; ABB + KUKA without labels, with a clearance). Bad input
// must end in cellsched::InputError and nothing else. A schedule that is accepted is evaluated
// (collision check included), written as a result and read back, which must give the same visits.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"

namespace {

/// A shipped cell with its tables and evaluator, built once.
struct Target {
  cellsched::Problem problem;
  cellsched::BatchEvaluator evaluator;
  explicit Target(const cellsched::Cell& cell) : problem(cell), evaluator(problem) {}
};

const std::vector<std::unique_ptr<Target>>& targets() {
  static const std::vector<std::unique_ptr<Target>> all = [] {
    std::vector<std::unique_ptr<Target>> out;
    for (const char* name : {"facing_pumas.json", "mixed_cell.json"}) {
      const std::string path = std::string(CELLSCHED_SOURCE_DIR) + "/configs/" + name;
      out.push_back(std::make_unique<Target>(cellsched::io::load_cell(path)));
    }
    return out;
  }();
  return all;
}

bool same_visits(const cellsched::Schedule& a, const cellsched::Schedule& b) {
  if (a.tours.size() != b.tours.size()) return false;
  for (std::size_t r = 0; r < a.tours.size(); ++r) {
    const auto& va = a.tours[r].visits;
    const auto& vb = b.tours[r].visits;
    if (va.size() != vb.size() || a.tours[r].unreachable_tasks != b.tours[r].unreachable_tasks)
      return false;
    for (std::size_t i = 0; i < va.size(); ++i)
      if (va[i].task != vb[i].task || va[i].config != vb[i].config) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& all = targets();
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  try {
    j = cellsched::io::parse_json_text(text, "fuzz.json");
  } catch (const cellsched::InputError&) {
    return 0;
  }
  for (const auto& t : all) {
    cellsched::Schedule schedule;
    try {
      schedule = cellsched::io::read_schedule(t->problem, j, "fuzz.json");
    } catch (const cellsched::InputError&) {
      continue;
    }
    const cellsched::Evaluation e = t->evaluator.evaluate(schedule);
    cellsched::io::ResultInfo info;
    info.search = {{"solver", "fuzz"}};
    const nlohmann::json result = cellsched::io::result_to_json(t->problem, schedule, e, info);
    // Numbers, never null (an infinite E or T would be written as null).
    if (!result["objective"].is_number() || !result["cycle_time_s"].is_number()) __builtin_trap();
    const cellsched::Schedule back = cellsched::io::read_schedule(
        t->problem, cellsched::io::parse_json_text(result.dump(2), "written"), "written");
    if (!same_visits(schedule, back)) __builtin_trap();
  }
  return 0;
}
