// cycle_time CONFIG SCHEDULE: loads a cell and a schedule, decodes the schedule's chromosome and
// prints the cycle time of that decoded schedule (as `cellsched evaluate` computes it).
#include <cstdio>

#include "cellsched/evaluator.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"

int main(int argc, char** argv) {
  if (argc != 3) return std::fprintf(stderr, "usage: cycle_time CONFIG SCHEDULE\n"), 2;
  const cellsched::Problem problem(cellsched::io::load_cell(argv[1]));
  const cellsched::Chromosome chromosome =
      cellsched::encode(problem, cellsched::io::load_schedule(problem, argv[2]));
  const cellsched::Schedule schedule = cellsched::decode(problem, chromosome);
  std::printf("%.17g\n", cellsched::BatchEvaluator(problem).evaluate(schedule).cycle_time);
}
