// `solve`'s certification first (docs/model.md §6a, "Certification first"): where the settings
// give exact a share of the run and the cell is within its limits, exact's enumeration runs before
// the GA, on a budget of that share; when it certifies the optimum the GA does not run.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/ga/settings.hpp"
#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"
#include "cellsched/solvers/exact.hpp"

namespace cellsched::cli {

/// Held–Karp tables (every robot, with the robot DP) the certification builds at most.
inline constexpr std::size_t kCertifyMaxMemory = std::size_t{512} << 20;
/// Schedules exact may check with certify_share 1 and no time limit (the share scales it).
inline constexpr double kCertifyWork = 4e6;

/// What the certification did.
struct Certification {
  bool asked = false;   ///< certify_share > 0
  bool ran = false;     ///< exact's enumeration ran
  std::string skipped;  ///< asked but not run: why
  double budget_s = 0;  ///< its wall-time budget (0: none)
  std::uint64_t max_schedules = 0;
  double time_s = 0;     ///< wall time, tables and two-phase incumbent included
  exact::Result result;  ///< when it ran
  bool certified() const noexcept { return ran && result.certified; }
};

/// Runs exact first where s.certify_share > 0, `not_here` is empty (else it says why the run
/// cannot: resumed, several ranks) and the cell is within exact's limits and kCertifyMaxMemory;
/// `incumbent` (a --seed-from schedule) is given to it. Logs what it did.
Certification certify(const Problem& problem, const ga::SearchSettings& s,
                      std::string_view not_here, const std::optional<Schedule>& incumbent,
                      spdlog::logger& log);

/// The result of a certified run: exact's schedule (evaluated by `evaluator`) as the best, no
/// generations.
ga::SearchResult certified_result(const BatchEvaluator& evaluator, const Certification& c);

/// The result's `search.certified` and `search.certify` block (nothing where it was not asked).
void add_certification(nlohmann::json& search, const Certification& c);

}  // namespace cellsched::cli
