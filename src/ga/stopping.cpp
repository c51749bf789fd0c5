#include "cellsched/ga/stopping.hpp"

#include <limits>

namespace cellsched::ga {

std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::completed: return "completed";
    case Status::time_limit: return "time_limit";
    case Status::target_reached: return "target_reached";
    case Status::stalled: return "stalled";
    case Status::interrupted: return "interrupted";
  }
  return "completed";
}

std::optional<Status> GenerationStop::after_generation(int g, double best) noexcept {
  if (!started_ || best < best_) {
    best_ = best;
    last_improvement_ = g;
    started_ = true;
  }
  if (rules_.target > 0.0 && best_ <= rules_.target) return Status::target_reached;
  if (rules_.stall_generations > 0 && g - last_improvement_ >= rules_.stall_generations)
    return Status::stalled;
  if (g >= rules_.generations) return Status::completed;
  return std::nullopt;
}

state::Json GenerationStop::save_state() const {
  return {
      {"best", state::real(best_)}, {"last_improvement", last_improvement_}, {"started", started_}};
}

void GenerationStop::restore_state(const state::Reader& r) {
  const double best = r.at("best").real();
  const int last = r.at("last_improvement").int_in(0, std::numeric_limits<int>::max());
  const bool started = r.at("started").boolean();
  best_ = best;
  last_improvement_ = last;
  started_ = started;
}

}  // namespace cellsched::ga
