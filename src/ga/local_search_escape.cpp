// The memetic preset's escape moves below kNeighbourListMinTasks (MODEL.md §6a): each robot's
// tour replaced by the least-cycle-time closed tour over its tasks (the exact solver's Held–Karp
// tables), repairs that use the slack of robots shorter than T, and ruin and recreate.
#include <algorithm>
#include <limits>
#include <vector>

#include "cellsched/ga/local_search.hpp"
#include "cellsched/solvers/exact.hpp"

namespace cellsched::ga {

RobotTour exact_tour(const Problem& problem, int robot, std::span<const int> tasks) {
  const exact::HeldKarp tables(problem, robot, tasks);
  return tables.tour(problem);
}

bool LocalSearch::reoptimise_tours(Schedule& s, Evaluation& e, int max_checks,
                                   LocalSearchStats& st) {
  if (!near_.empty() || tours_reoptimised_) return false;
  tours_reoptimised_ = true;
  // The exact tour of every robot whose tour it shortens (by more than the slack).
  std::vector<int> changed;
  std::vector<RobotTour> tours(static_cast<std::size_t>(robots_));
  std::vector<int> tasks;
  for (int b = 0; b < robots_; ++b) {
    const RobotTour& tour = s.tours[b];
    const int m = static_cast<int>(tour.visits.size());
    if (m < 4 || m > kExactTourMaxTasks) continue;
    tasks.clear();
    for (const Visit& v : tour.visits) tasks.push_back(v.task);
    tours[b] = exact_tour(problem_, b, tasks);
    if (tours[b].visits.size() == tour.visits.size() &&
        tours[b].cycle_time < tour.cycle_time - kLocalSearchEpsilon)
      changed.push_back(b);
  }
  // All of them at once, then (more than one, refused) each alone, in robot order.
  const auto attempt = [&](std::span<const int> robots) {
    if (st.checked >= max_checks) return false;
    Schedule next = s;
    for (const int b : robots) next.tours[b].visits = tours[b].visits;
    compute_times(problem_, next);
    double next_sum = 0.0;
    for (const RobotTour& tour : next.tours) next_sum += tour.cycle_time;
    if (!better_times(next.cycle_time(), next_sum, e.cycle_time, e.robot_time_sum())) return false;
    const Evaluation ne = evaluate(next);
    ++st.checked;
    if (ne.penalties() > e.penalties()) {
      ++st.rejected;
      return false;
    }
    s = std::move(next);
    e = ne;
    ++st.accepted;
    return true;
  };
  if (changed.empty()) return false;
  if (attempt(changed)) return true;
  if (changed.size() == 1) return false;
  for (const int b : changed)
    if (attempt(std::span<const int>(&b, 1))) return true;
  return false;
}

void LocalSearch::screen_slack_repairs(const Schedule& s, const Times& now) {
  repairing_ = true;
  screen_moves(s, now);
  repairing_ = false;
}

namespace {

/// Places ruin_recreate evaluates in full per task put back (the least screened first).
constexpr std::size_t kReinsertTries = 3;

/// Nodes p·8 + k of robot b's visits in s.
std::vector<int> tour_nodes(const Problem& problem, const Schedule& s, int b) {
  std::vector<int> nodes;
  for (const Visit& v : s.tours[b].visits) nodes.push_back(problem.robot(b).node(v.task, v.config));
  return nodes;
}

/// One place to put a task back: robot, visit to insert after, configuration, screened times.
struct Insertion {
  double max_time, sum_time;
  int robot, after, config;
};

/// Every place `task` can go in s (a robot that reaches it, a valid configuration), screened.
std::vector<Insertion> insertions(const Problem& problem, const Schedule& s, int task) {
  const int robots = static_cast<int>(s.tours.size());
  std::vector<Insertion> out;
  for (int b = 0; b < robots; ++b) {
    const RobotTables& tab = problem.robot(b);
    if (!tab.reachable(task)) continue;
    const std::vector<int> nodes = tour_nodes(problem, s, b);
    const int m = std::max<int>(1, static_cast<int>(nodes.size()));
    for (int j = 0; j < m; ++j)
      for (int l = 0; l < kConfigs; ++l) {
        const int node = tab.node(task, l);
        if (!tab.valid[node]) continue;
        const double tb = s.tours[b].cycle_time + problem.dwell(task) +
                          insertion_delta(tab, nodes, j, node);
        double mx = 0.0, sm = 0.0;
        for (int r = 0; r < robots; ++r) {
          const double t = r == b ? tb : s.tours[r].cycle_time;
          mx = std::max(mx, t);
          sm += t;
        }
        out.push_back({mx, sm, b, j, l});
      }
  }
  return out;
}

Schedule inserted(const Problem& problem, const Schedule& s, int task, const Insertion& at) {
  Schedule out = s;
  auto& visits = out.tours[at.robot].visits;
  visits.insert(visits.empty() ? visits.end() : visits.begin() + at.after + 1,
                Visit{task, at.config, 0.0});
  compute_times(problem, out);
  return out;
}

/// Puts `task` back: the least screened (T, Σ t_β) first (stably), then, with an evaluator,
/// the best by E (then Σ t_β) of the kReinsertTries first.
void reinsert(const Problem& problem, Schedule& s, int task, const BatchEvaluator* evaluator) {
  std::vector<Insertion> options = insertions(problem, s, task);
  std::stable_sort(options.begin(), options.end(), [](const Insertion& a, const Insertion& b) {
    return a.max_time != b.max_time ? a.max_time < b.max_time : a.sum_time < b.sum_time;
  });
  const std::size_t tries = evaluator ? std::min(options.size(), kReinsertTries) : 1;
  Schedule best = inserted(problem, s, task, options[0]);
  if (tries > 1) {
    Evaluation best_e = evaluator->evaluate(best);
    for (std::size_t k = 1; k < tries; ++k) {
      Schedule next = inserted(problem, s, task, options[k]);
      const Evaluation e = evaluator->evaluate(next);
      if (better(e, best_e)) best = std::move(next), best_e = e;
    }
  }
  s = std::move(best);
}

}  // namespace

void ruin_recreate(const Problem& problem, Schedule& s, int k, Rng& rng,
                   const BatchEvaluator* evaluator) {
  const int robots = static_cast<int>(s.tours.size());
  std::vector<int> removed;
  for (int tries = 0; static_cast<int>(removed.size()) < k && tries < 8 * k; ++tries) {
    const int b = static_cast<int>(rng.below(static_cast<std::uint64_t>(robots)));
    auto& visits = s.tours[b].visits;
    if (visits.empty() || (robots == 2 && visits.size() + s.tours[b].unreachable_tasks.size() < 2))
      continue;
    const auto i = static_cast<std::ptrdiff_t>(rng.below(visits.size()));
    removed.push_back(visits[i].task);
    visits.erase(visits.begin() + i);
  }
  compute_times(problem, s);
  for (const int task : removed) reinsert(problem, s, task, evaluator);
}

}  // namespace cellsched::ga
