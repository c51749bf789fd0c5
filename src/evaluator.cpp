#include "cellsched/evaluator.hpp"

#include <cmath>

#include "cellsched/collision.hpp"

namespace cellsched {

BatchEvaluator::BatchEvaluator(const Problem& problem)
    : BatchEvaluator(problem, problem.cell().collision.enabled) {}

BatchEvaluator::BatchEvaluator(const Problem& problem, bool check_collisions)
    : problem_(problem),
      check_collisions_(check_collisions),
      collision_(std::make_unique<CollisionChecker>(problem)) {}

BatchEvaluator::~BatchEvaluator() = default;

Evaluation BatchEvaluator::evaluate(const Schedule& s) const {
  Evaluation e;
  for (std::size_t b = 0; b < s.tours.size() && b < 2; ++b) {
    e.robot_cycle_time[b] = s.tours[b].cycle_time;
    e.unreachable += static_cast<int>(s.tours[b].unreachable_tasks.size());
  }
  e.cycle_time = s.cycle_time();
  e.collisions = check_collisions_ ? collision_->count(s) : 0;
  e.objective =
      std::exp(problem_.cell().collision.penalty * (e.collisions + e.unreachable)) * e.cycle_time;
  return e;
}

Evaluation BatchEvaluator::evaluate(const Chromosome& c) const {
  return evaluate(decode(problem_, c));
}

void BatchEvaluator::evaluate(std::span<const Chromosome> chromosomes,
                              std::span<Evaluation> results) const {
  for (std::size_t i = 0; i < chromosomes.size(); ++i) results[i] = evaluate(chromosomes[i]);
}

}  // namespace cellsched
