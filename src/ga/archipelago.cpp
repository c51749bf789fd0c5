#include "cellsched/ga/archipelago.hpp"

#include <algorithm>
#include <stdexcept>

#include <tbb/info.h>

#include "cellsched/ga/operators.hpp"

namespace cellsched::ga {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

int resolve_threads(int requested) noexcept {
  return requested > 0 ? requested : std::max(1, tbb::info::default_concurrency());
}

Archipelago::Archipelago(const BatchEvaluator& evaluator, const SearchSettings& options,
                         std::optional<Chromosome> seed)
    : evaluator_(evaluator), options_(options), seed_(std::move(seed)) {
  const Problem& problem = evaluator.problem();
  if (const auto bad = validate(options_, problem.n_tasks()))
    throw std::invalid_argument("search." + bad->field + ": " + bad->message);
  require(problem.n_robots() >= kMinRobots && problem.n_robots() <= kMaxRobots,
          "the chromosome needs 2 to 8 robots");
  require(problem.n_tasks() >= 2, "the chromosome needs at least two tasks");
  if (seed_ && !is_valid(*seed_, problem.n_tasks(), problem.n_robots()))
    throw std::invalid_argument("the seed schedule does not fit this cell's " +
                                std::to_string(problem.n_tasks()) + " tasks");
}

state::Json Archipelago::settings() const {
  state::Json j = settings_state(options_);
  j["seed_chromosome"] = seed_ ? state::chromosome(*seed_) : state::Json(nullptr);
  return j;
}

}  // namespace cellsched::ga
