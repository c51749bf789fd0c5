#include "solve_certify.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "cellsched/error.hpp"

namespace cellsched::cli {

namespace {

/// Why the cell is not certified first, or nothing.
std::optional<std::string> ineligible(const Problem& problem, const ga::SearchSettings& s,
                                      std::string_view not_here) {
  if (!not_here.empty()) return std::string(not_here);
  try {  // exact's own limits (task count, reach, the robot DP), any memory
    exact::check_solvable(problem, std::numeric_limits<std::size_t>::max(),
                          s.stopping.time_limit_s * s.certify_share);
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  const std::size_t bytes = exact::dp_memory_bytes(problem);
  if (bytes > kCertifyMaxMemory)
    return "its tables would need " + std::to_string(bytes >> 20) + " MiB, more than " +
           std::to_string(kCertifyMaxMemory >> 20);
  return std::nullopt;
}

}  // namespace

Certification certify(const Problem& problem, const ga::SearchSettings& s,
                      std::string_view not_here, const std::optional<Schedule>& incumbent,
                      spdlog::logger& log) {
  Certification c;
  c.asked = s.certify_share > 0;
  if (!c.asked) return c;
  if (const auto why = ineligible(problem, s, not_here)) {
    c.skipped = *why;
    log.info("certification first skipped: {}", c.skipped);
    return c;
  }
  exact::Options o;
  o.budget_s = s.stopping.time_limit_s * s.certify_share;
  o.max_schedules = static_cast<std::uint64_t>(std::llround(kCertifyWork * s.certify_share));
  o.max_memory = kCertifyMaxMemory;
  o.threads = s.threads;
  if (incumbent) o.incumbents.push_back(*incumbent);
  c.budget_s = o.budget_s;
  c.max_schedules = o.max_schedules;
  const auto t0 = std::chrono::steady_clock::now();
  c.result = exact::solve(problem, o);
  c.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.ran = true;
  if (c.certified())
    log.info("certified by exact in {:.2f} s ({} schedules checked): E {:.6f}; no GA needed",
             c.time_s, c.result.schedules_checked, c.result.evaluation.objective);
  else
    log.info(
        "exact did not certify in {:.2f} s ({}, {} schedules checked; every schedule with "
        "T below {:.4f} s collides); the GA goes on",
        c.time_s, exact::to_string(c.result.stop), c.result.schedules_checked,
        c.result.lower_bound);
  return c;
}

ga::SearchResult certified_result(const BatchEvaluator& evaluator, const Certification& c) {
  ga::SearchResult r;
  r.best = encode(evaluator.problem(), c.result.schedule);
  r.best_evaluation = evaluator.evaluate(c.result.schedule);
  r.status = ga::Status::completed;
  r.threads = c.result.threads;
  r.wall_time_s = c.time_s;
  return r;
}

void add_certification(nlohmann::json& search, const Certification& c) {
  if (!c.asked) return;
  search["certified"] = c.certified();
  if (!c.ran) {
    search["certify"] = {{"ran", false}, {"skipped", c.skipped}};
    return;
  }
  const auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  search["certify"] = {{"ran", true},
                       {"certified", c.result.certified},
                       {"stop_reason", exact::to_string(c.result.stop)},
                       {"objective", finite(c.result.evaluation.objective)},
                       {"lower_bound_s", finite(c.result.lower_bound)},
                       {"objective_lower_bound", finite(c.result.objective_lower_bound)},
                       {"relaxed_optimum_s", finite(c.result.relaxed_optimum)},
                       {"budget_s", c.budget_s},
                       {"max_schedules", c.max_schedules},
                       {"schedules_checked", c.result.schedules_checked},
                       {"partitions_opened", c.result.partitions_opened},
                       {"dp_time_s", c.result.dp_time_s},
                       {"wall_time_s", c.time_s}};
}

}  // namespace cellsched::cli
