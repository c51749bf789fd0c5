// The exact solver's entry points (MODEL.md §7): what it accepts, the run (tables, incumbents,
// search: exact_tables.cpp, exact_search.cpp) and the result assembled from how the search ended.
#include "cellsched/solvers/exact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <tbb/info.h>

#include "cellsched/collision.hpp"
#include "cellsched/error.hpp"
#include "cellsched/solvers/two_phase.hpp"
#include "exact_detail.hpp"
#include "exact_robots.hpp"

namespace cellsched::exact {

using detail::Clock;
using detail::Incumbent;
using detail::kInf;
using detail::kObjectiveTolerance;
using detail::SearchEnd;
using detail::seconds_since;

namespace {

/// Valid configuration counts |V(β, p)| of the tasks robot β reaches, in task order.
std::vector<int> config_counts(const Problem& problem, int robot) {
  std::vector<int> counts;
  for (int p = 0; p < problem.n_tasks(); ++p)
    if (problem.robot(robot).reachable(p)) counts.push_back(problem.robot(robot).n_valid[p]);
  return counts;
}

/// Bytes of one robot's tables. D[S] holds Σ_{j ∈ S∖s} |V(j)|·|V(s)| values (s = min S), and the
/// sets with minimum s that hold j > s number 2^(n−2−s).
std::size_t robot_bytes(const std::vector<int>& nv) noexcept {
  const int n = static_cast<int>(nv.size());
  double values = 0;
  for (int s = 0; s < n; ++s)
    for (int j = s + 1; j < n; ++j) values += double(nv[s]) * nv[j] * std::ldexp(1.0, n - 2 - s);
  const double sets = std::ldexp(1.0, n);
  int nodes = 0;
  for (int k : nv) nodes += k;
  const double bytes = values * sizeof(float)                    // D
                       + sets * (sizeof(std::uint64_t)           // offsets
                                 + sizeof(double)                // f(S)
                                 + sizeof(std::uint32_t))        // sets ordered by size
                       + double(nodes) * nodes * sizeof(float);  // τ
  return bytes >= 0x1p62 ? std::numeric_limits<std::size_t>::max()
                         : static_cast<std::size_t>(bytes);
}

/// "1.50 GiB", "24.0 MiB" or "512 bytes".
std::string gib(std::size_t bytes) {
  char buf[48];
  const double b = static_cast<double>(bytes);
  if (b >= double(1u << 30)) {
    std::snprintf(buf, sizeof buf, "%.2f GiB", b / double(1u << 30));
  } else if (b >= double(1u << 20)) {
    std::snprintf(buf, sizeof buf, "%.1f MiB", b / double(1u << 20));
  } else {
    std::snprintf(buf, sizeof buf, "%zu bytes", bytes);
  }
  return buf;
}

/// Whether every robot reaches every task (else the bound on schedules that drop a task needs a
/// second subset DP over robots).
bool all_shared(const Problem& problem) {
  for (int b = 0; b < problem.n_robots(); ++b)
    for (int p = 0; p < problem.n_tasks(); ++p)
      if (!problem.robot(b).reachable(p)) return false;
  return true;
}

/// Steps of the subset DP over robots for this cell (twice where some robot misses a task).
double multi_robot_steps(const Problem& problem) {
  return detail::robot_dp_steps(problem.n_robots(), problem.n_tasks()) *
         (all_shared(problem) ? 1 : 2);
}

/// "3.1e+10".
std::string steps_text(double steps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", steps);
  return buf;
}

/// "60 s".
std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

}  // namespace

std::string to_string(StopReason r) {
  switch (r) {
    case StopReason::optimal: return "optimal";
    case StopReason::exhausted: return "exhausted";
    case StopReason::budget: return "budget";
    case StopReason::memory: return "memory";
  }
  return "unknown";
}

std::size_t dp_memory_bytes(const Problem& problem) noexcept {
  std::size_t total = 0;
  for (int b = 0; b < problem.n_robots(); ++b) {
    const std::vector<int> nv = config_counts(problem, b);
    if (static_cast<int>(nv.size()) > kMaxTasks) return std::numeric_limits<std::size_t>::max();
    const std::size_t bytes = robot_bytes(nv);
    if (bytes > std::numeric_limits<std::size_t>::max() - total)
      return std::numeric_limits<std::size_t>::max();
    total += bytes;
  }
  if (problem.cell().collision.enabled && !problem.cell().environment.empty()) {
    // The moves left out for touching an obstacle: a byte per task-node pair and robot.
    const std::size_t nodes = static_cast<std::size_t>(problem.n_tasks()) * kConfigs;
    total += nodes * nodes * static_cast<std::size_t>(problem.n_robots());
  }
  if (problem.n_robots() > 2) {
    const std::size_t bytes = detail::robot_dp_bytes(problem.n_robots(), problem.n_tasks()) *
                              (all_shared(problem) ? 1 : 2);
    if (bytes > std::numeric_limits<std::size_t>::max() - total)
      return std::numeric_limits<std::size_t>::max();
    total += bytes;
  }
  return total;
}

void check_solvable(const Problem& problem, std::size_t max_memory, double budget_s) {
  const std::string& name = problem.cell().name;
  const std::string where = "exact" + (name.empty() ? std::string() : " (cell \"" + name + "\")");
  const int m = problem.n_robots(), n = problem.n_tasks();
  if (n > kMaxTasks)
    throw InputError(where + ": " + std::to_string(n) +
                     " tasks is more than the exact solver handles (at most " +
                     std::to_string(kMaxTasks) + ")");
  for (int b = 0; b < 2 && m == 2; ++b) {
    bool any = false;
    for (int p = 0; p < n; ++p) any = any || problem.robot(b).reachable(p);
    if (!any)
      throw InputError(where + ": robot \"" + problem.cell().robots[b].name +
                       "\" reaches no task, so every schedule assigns it an unreachable one");
  }
  if (m > 2 && budget_s > 0) {
    const double steps = multi_robot_steps(problem);
    if (steps > budget_s * kRobotDpStepsPerSecond)
      throw InputError(where + ": the subset DP over " + std::to_string(m) + " robots and " +
                       std::to_string(n) + " tasks takes about " + steps_text(steps) +
                       " steps, more than --budget " + seconds_text(budget_s) +
                       " allows (raise --budget, 0 = none, or use fewer tasks)");
  }
  const std::size_t need = dp_memory_bytes(problem);
  if (need > max_memory)
    throw InputError(where + ": the Held-Karp tables for " + std::to_string(n) + " tasks need " +
                     gib(need) + ", more than --max-memory " + gib(max_memory) +
                     " (raise --max-memory or use fewer tasks)");
}

namespace {

/// The collision counter of a run: the given one, or the cell's BatchEvaluator.
class Collisions {
 public:
  Collisions(const Problem& problem, const CollisionCount& given) : count_(given) {
    const bool waits = priority_length(problem) > 0;
    if (waits || !count_) evaluator_ = std::make_unique<BatchEvaluator>(problem);
    if (waits) {
      // Waits: each schedule takes the priority order of least E, and its waits (MODEL.md §7).
      coordinate_ = [ev = evaluator_.get(),
                     orders = priority_orders(problem.n_robots())](Schedule& s) {
        return best_waits(*ev, orders, s);
      };
    }
    if (count_) return;
    // Obstacle collisions count like robot ones: a schedule with either is not collision-free.
    count_ = [ev = evaluator_.get()](const Schedule& s) {
      const Evaluation e = ev->evaluate(s);
      return e.collisions + e.obstacle_collisions;
    };
    // Without obstacles and waits the count is the robot check's, which can stop early.
    const CollisionChecker* checker = evaluator_->collision_checker();
    if (!waits && checker && problem.cell().environment.empty())
      capped_ = [checker](const Schedule& s, int limit) { return checker->count_up_to(s, limit); };
  }
  const CollisionCount& count() const noexcept { return count_; }
  /// The cell's own count up to a limit, where it can stop early; else empty.
  const detail::CappedCount& capped() const noexcept { return capped_; }
  /// `wait` mode (MODEL.md §7): empty otherwise.
  const detail::Coordinate& coordinate() const noexcept { return coordinate_; }
  /// Splits the written count into robot and obstacle collisions (their sum stays).
  void split(const Schedule& s, Evaluation& e) const {
    if (!evaluator_ || evaluator_->problem().cell().environment.empty()) return;
    const Evaluation full = evaluator_->evaluate(s);
    e.collisions = full.collisions;
    e.obstacle_collisions = full.obstacle_collisions;
  }

 private:
  /// The priority orders exact tries: every order for up to kMaxOrderedRobots robots, else the
  /// config order alone.
  static std::vector<std::vector<int>> priority_orders(int m) {
    std::vector<int> order = priority_order({}, m);
    std::vector<std::vector<int>> out;
    do {
      out.push_back(order);
    } while (m <= kMaxOrderedRobots && std::next_permutation(order.begin(), order.end()));
    return out;
  }

  /// Writes into s the waits (and order) of least E over `orders` (ties: the first); returns its
  /// collisions, robots and obstacles.
  static int best_waits(const BatchEvaluator& ev, const std::vector<std::vector<int>>& orders,
                        Schedule& s) {
    Schedule best;
    Evaluation best_e;
    for (const std::vector<int>& order : orders) {
      Schedule t = s;
      t.priority = order;
      const Evaluation e = ev.coordinate(t);
      if (best.tours.empty() || e.objective < best_e.objective) {
        best = std::move(t);
        best_e = e;
      }
    }
    s = std::move(best);
    return best_e.collisions + best_e.obstacle_collisions;
  }

  static constexpr int kMaxOrderedRobots = 4;

  std::unique_ptr<BatchEvaluator> evaluator_;
  CollisionCount count_;
  detail::CappedCount capped_;
  detail::Coordinate coordinate_;
};

/// The problem checked and every robot's tables built, with their cost in the result.
struct Tables {
  Tables(const Problem& problem, const Options& options, Result& result)
      : t0(Clock::now()), threads(checked_threads(problem, options)), hk(build(problem, threads)) {
    result.threads = threads;
    result.dp_memory_bytes = 0;
    for (const HeldKarp& h : hk) result.dp_memory_bytes += h.memory_bytes();
    if (problem.n_robots() > 2)
      result.dp_memory_bytes += detail::robot_dp_bytes(problem.n_robots(), problem.n_tasks());
    result.dp_time_s = seconds_since(t0);
    t_search = Clock::now();
  }

  static int checked_threads(const Problem& problem, const Options& options) {
    check_solvable(problem, options.max_memory, options.budget_s);
    return options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  }

  /// Every robot's Held–Karp tables, in robot order.
  static std::vector<HeldKarp> build(const Problem& problem, int threads) {
    std::vector<HeldKarp> out;
    out.reserve(problem.n_robots());
    for (int b = 0; b < problem.n_robots(); ++b) out.emplace_back(problem, b, threads);
    return out;
  }

  /// What the search works with; the search state may use what the tables leave of max_memory.
  detail::SearchInput input(const Problem& problem, const Options& options,
                            const Result& result) const {
    const std::size_t limit = options.max_memory > result.dp_memory_bytes
                                  ? options.max_memory - result.dp_memory_bytes
                                  : 0;
    return {problem, hk, hk[0], hk[1], t0, options.budget_s, options.max_schedules, limit, threads};
  }

  Clock::time_point t0;
  int threads;
  std::vector<HeldKarp> hk;
  Clock::time_point t_search;
};

/// A complete schedule (one tour per robot): every task exactly once, visited in a valid
/// configuration or listed as unreachable by a robot that cannot reach it.
bool is_complete_schedule(const Problem& problem, const Schedule& s) {
  if (static_cast<int>(s.tours.size()) != problem.n_robots()) return false;
  std::vector<int> seen(problem.n_tasks(), 0);
  for (int b = 0; b < problem.n_robots(); ++b) {
    const RobotTables& t = problem.robot(b);
    for (const Visit& v : s.tours[b].visits) {
      if (v.task < 0 || v.task >= problem.n_tasks() || v.config < 0 || v.config >= kConfigs)
        return false;
      if (!t.valid[t.node(v.task, v.config)]) return false;
      ++seen[v.task];
    }
    for (int p : s.tours[b].unreachable_tasks) {
      if (p < 0 || p >= problem.n_tasks() || t.reachable(p)) return false;
      ++seen[p];
    }
  }
  return std::all_of(seen.begin(), seen.end(), [](int k) { return k == 1; });
}

/// The least-E schedule among the given incumbents and, when asked for, the two-phase one.
Incumbent best_incumbent(const Problem& problem, const Options& options,
                         const Collisions& collisions) {
  Incumbent best;
  std::vector<Schedule> incumbents = options.incumbents;
  if (options.use_two_phase_incumbent) incumbents.push_back(two_phase::schedule(problem));
  for (Schedule& s : incumbents) {
    if (!is_complete_schedule(problem, s)) continue;
    s.waits_given = false;
    compute_times(problem, s);
    const int c = collisions.coordinate() ? collisions.coordinate()(s) : collisions.count()(s);
    const double e = detail::objective(problem.cell().collision.penalty, s, c);
    if (e < best.objective) {
      best.objective = e;
      best.schedule = s;
      best.collisions = c;
    }
  }
  return best;
}

/// The written schedule, its evaluation and the bounds, from how the search ended.
void assemble(const Problem& problem, const SearchEnd& end, const CollisionCount& collisions,
              Clock::time_point t_search, Result& result) {
  const double ct = problem.cell().collision.penalty;
  const bool none = end.best.objective == kInf;
  // No split lets both robots take only tasks they reach (check_solvable excludes this for two
  // robots that reach something, so only a cell with one-task robots ends here).
  if (result.schedules_checked == 0) result.relaxed_optimum = kInf;
  result.schedule = none ? result.relaxed_schedule : end.best.schedule;
  result.evaluation = BatchEvaluator(problem, false).evaluate(result.schedule);
  result.evaluation.collisions = none ? collisions(result.schedule) : end.best.collisions;
  result.evaluation.objective =
      penalised_objective(ct, result.evaluation.collisions + result.evaluation.unreachable,
                          result.evaluation.cycle_time);
  result.lower_bound = end.lower_bound;
  // Unchecked schedules have T ≥ lower_bound (so E ≥ lower_bound) or assign an unreachable task
  // (E ≥ e^ct·T_drop); checked ones have E ≥ the written one's.
  result.objective_lower_bound =
      std::min({end.lower_bound, result.evaluation.objective, end.penalised_bound});
  const bool search_complete =
      result.stop == StopReason::optimal || result.stop == StopReason::exhausted;
  result.certified = search_complete &&
                     result.evaluation.objective <= end.penalised_bound * (1 + kObjectiveTolerance);
  result.search_time_s = seconds_since(t_search);
}

}  // namespace

Result relaxed_optimum(const Problem& problem, const Options& options) {
  Result r;
  const Tables tables(problem, options, r);
  const SearchEnd end = detail::search_relaxed(tables.input(problem, options, r), r);
  assemble(
      problem, end, [](const Schedule&) { return 0; }, tables.t_search, r);
  // The relaxed schedule with its real collision count: when it has none it is the exact optimum.
  const Collisions collisions(problem, options.collisions);
  r.schedule = r.relaxed_schedule;
  // `wait` mode: the relaxed schedule with its waits (T ≥ T*).
  const int counted = collisions.coordinate() ? collisions.coordinate()(r.schedule)
                                              : collisions.count()(r.schedule);
  r.evaluation = BatchEvaluator(problem, false).evaluate(r.schedule);
  r.evaluation.collisions = counted;
  r.evaluation.objective = penalised_objective(problem.cell().collision.penalty,
                                               r.evaluation.collisions + r.evaluation.unreachable,
                                               r.evaluation.cycle_time);
  r.lower_bound = r.relaxed_optimum;
  r.certified = r.evaluation.collisions == 0 && r.stop == StopReason::optimal &&
                r.evaluation.objective <= r.objective_lower_bound * (1 + kObjectiveTolerance);
  collisions.split(r.schedule, r.evaluation);
  return r;
}

Result solve(const Problem& problem, const Options& options) {
  Result r;
  const Tables tables(problem, options, r);
  const Collisions collisions(problem, options.collisions);
  Incumbent best = best_incumbent(problem, options, collisions);
  const detail::SearchInput input = tables.input(problem, options, r);
  const SearchEnd end = detail::search_exact(input, collisions.count(), collisions.coordinate(),
                                             std::move(best), r, collisions.capped());
  assemble(problem, end, collisions.count(), tables.t_search, r);
  collisions.split(r.schedule, r.evaluation);
  return r;
}

}  // namespace cellsched::exact
