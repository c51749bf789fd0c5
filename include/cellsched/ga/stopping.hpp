// When a search stops and why (MODEL.md §8 `status`): a generation budget, a wall-clock limit, a
// target objective, stagnation, or a signal. The first rule to trigger sets the status.
#pragma once

#include <optional>
#include <string_view>

#include "cellsched/ga/state.hpp"

namespace cellsched::ga {

/// Why a search ended.
enum class Status {
  completed,       ///< the generation budget ran out
  time_limit,      ///< the wall-clock limit passed
  target_reached,  ///< the best objective reached the target
  stalled,         ///< no improvement for the given number of generations
  interrupted,     ///< SIGINT/SIGTERM (or a caller's stop request)
};

/// The JSON name of a status ("completed", …).
std::string_view to_string(Status s) noexcept;

/// The stopping rules of a search; a zero disables the rule, except `generations`.
struct StoppingRules {
  int generations = 400;      ///< generations after the initial population
  double time_limit_s = 0.0;  ///< wall-clock seconds
  double target = 0.0;        ///< stop once the best E ≤ target
  int stall_generations = 0;  ///< stop after this many generations without improvement
};

/// The deterministic rules (generations, target, stall), fed the best-ever E after each generation.
class GenerationStop {
 public:
  explicit GenerationStop(const StoppingRules& rules) noexcept : rules_(rules) {}
  /// The status that ends the search after generation g with best-ever objective `best`, if any.
  std::optional<Status> after_generation(int g, double best) noexcept;
  /// Generation of the last strict improvement of the best objective.
  int last_improvement() const noexcept { return last_improvement_; }
  /// The rule's progress (not the rules themselves), exactly; restore throws InputError.
  state::Json save_state() const;
  void restore_state(const state::Reader& r);

 private:
  StoppingRules rules_;
  double best_ = 0.0;
  int last_improvement_ = 0;
  bool started_ = false;
};

}  // namespace cellsched::ga
