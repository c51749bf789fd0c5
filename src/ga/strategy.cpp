#include "cellsched/ga/strategy.hpp"

#include "cellsched/ga/memetic.hpp"
#include "cellsched/ga/paper_ga.hpp"

namespace cellsched::ga {

std::unique_ptr<BreedingStrategy> make_strategy(Preset preset, const BatchEvaluator& evaluator,
                                                const GaParameters& parameters) {
  const int n_tasks = evaluator.problem().n_tasks();
  switch (preset) {
    case Preset::memetic: return std::make_unique<Memetic>(parameters, n_tasks);
    case Preset::paper: break;
  }
  return std::make_unique<PaperGa>(parameters, n_tasks);
}

}  // namespace cellsched::ga
