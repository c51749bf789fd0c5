// Objective evaluation (MODEL.md §4, §5). The chromosome path decodes straight from the genes with
// table gathers (no Schedule is built); with collisions it fills per-thread timeline buffers that
// keep their capacity, so steady-state evaluation allocates nothing.
#include "cellsched/evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cellsched/collision.hpp"
#include "cellsched/collision_obstacles.hpp"
#include "cellsched/coordination.hpp"
#include "cellsched/timeline.hpp"

namespace cellsched {

/// Per-thread buffers of the collision path.
struct BatchEvaluator::Workspace {
  std::vector<int> nodes[kMaxRobots];
  Timeline timeline[kMaxRobots];
  WaitPlan plan;  ///< `wait` mode
  int order[kMaxRobots];  ///< `wait` mode: the chromosome's priority order
};

namespace {

/// One robot's running tour while the M-robot path walks the sequence once.
struct TourState {
  double t = 0.0;
  int first = -1, prev = -1;
};

BatchEvaluator::Workspace& workspace() {
  thread_local BatchEvaluator::Workspace ws;
  return ws;
}

}  // namespace

BatchEvaluator::BatchEvaluator(const Problem& problem)
    : BatchEvaluator(problem, problem.cell().collision.enabled) {}

BatchEvaluator::BatchEvaluator(const Problem& problem, bool check_collisions)
    : problem_(problem),
      check_collisions_(check_collisions),
      collision_(check_collisions ? std::make_unique<CollisionChecker>(problem) : nullptr) {
  has_dwell_ = problem.total_dwell() > 0.0;
  wait_ = collision_ && problem.cell().coordination == Coordination::wait;
  if (collision_ && !problem.cell().environment.empty())
    obstacles_ = std::make_unique<ObstacleChecker>(problem, *collision_);
}

BatchEvaluator::~BatchEvaluator() = default;

Evaluation BatchEvaluator::evaluate(const Schedule& s) const {
  const int m = problem_.n_robots();
  if (wait_ && !s.waits_given && static_cast<int>(s.tours.size()) == m) {
    // The chromosome path's tail on the schedule's visit nodes: the same waits, times and counts
    // as coordinate() and a full count, without building a Schedule or a plan per call.
    Workspace& ws = workspace();
    Evaluation e;
    for (int b = 0; b < m; ++b) {
      const RobotTables& tab = problem_.robot(b);
      ws.nodes[b].clear();
      for (const Visit& v : s.tours[b].visits) ws.nodes[b].push_back(tab.node(v.task, v.config));
      e.unreachable += static_cast<int>(s.tours[b].unreachable_tasks.size());
    }
    if (!s.priority.empty() && static_cast<int>(s.priority.size()) != m)
      throw std::invalid_argument("evaluate: the priority order must name every robot once");
    for (int r = 0; r < m; ++r) ws.order[r] = s.priority.empty() ? r : s.priority[r];
    count_with_waits(ws, e);
    e.objective = objective(e.cycle_time, e.penalties());
    return e;
  }
  Schedule timed = s;
  if (wait_ && !s.waits_given) {
    cellsched::coordinate(problem_, timed, collision_.get());
  } else {
    compute_times(problem_, timed);
  }
  return evaluate_timed(timed, 0);
}

Evaluation BatchEvaluator::evaluate(const Schedule& s, int collision_limit) const {
  if ((wait_ && !s.waits_given) || !check_collisions_ || collision_limit < 1) return evaluate(s);
  Schedule timed = s;
  compute_times(problem_, timed);
  return evaluate_timed(timed, collision_limit);
}

Evaluation BatchEvaluator::evaluate_timed(const Schedule& timed, int collision_limit) const {
  Evaluation e;
  for (std::size_t b = 0; b < timed.tours.size(); ++b) {
    if (b < e.robot_cycle_time.size()) e.robot_cycle_time[b] = timed.tours[b].cycle_time;
    e.unreachable += static_cast<int>(timed.tours[b].unreachable_tasks.size());
  }
  e.cycle_time = timed.cycle_time();
  if (check_collisions_)
    e.collisions = collision_limit > 0 ? collision_->count_up_to(timed, collision_limit)
                                       : collision_->count(timed);
  if (obstacles_) {
    const std::vector<Timeline> timelines = build_timelines(problem_, timed);
    for (std::size_t b = 0; b < timelines.size(); ++b)
      e.obstacle_collisions += obstacles_->count(static_cast<int>(b), timelines[b]);
  }
  e.objective = objective(e.cycle_time, e.penalties());
  return e;
}

Evaluation BatchEvaluator::coordinate(Schedule& s) const {
  if (wait_ && !s.waits_given && static_cast<int>(s.tours.size()) == problem_.n_robots()) {
    // evaluate(s) chose the waits in this thread's plan: write them in, once, instead of choosing
    // them again and counting the written schedule anew.
    const Evaluation e = evaluate(s);
    const WaitPlan& plan = workspace().plan;
    for (std::size_t b = 0; b < s.tours.size(); ++b)
      for (std::size_t i = 0; i < s.tours[b].visits.size(); ++i)
        s.tours[b].visits[i].wait = plan.wait[b][i];
    s.waits_given = true;
    compute_times(problem_, s);
    return e;
  }
  if (wait_ && !s.waits_given) {
    cellsched::coordinate(problem_, s, collision_.get());
    s.waits_given = true;
  } else {
    compute_times(problem_, s);
  }
  return evaluate(s);
}

double penalised_objective(double penalty, int penalties, double cycle_time) noexcept {
  if (!(cycle_time < kMaxObjective)) return kMaxObjective;
  if (penalties <= 0) return cycle_time;
  // With penalties, T = 0 (every reachable tour of at most one visit and no dwell) would score 0
  // and beat every real schedule: it saturates instead (MODEL.md §4).
  if (!(cycle_time > 0.0)) return penalty > 0.0 ? kMaxObjective : cycle_time;
  const double exponent = penalty * penalties;
  // Saturate before exp overflows; below that, the plain product (bit for bit Eq. 7).
  if (exponent >= std::log(kMaxObjective / cycle_time)) return kMaxObjective;
  return std::min(std::exp(exponent) * cycle_time, kMaxObjective);
}

double BatchEvaluator::objective(double cycle_time, int penalties) const noexcept {
  return penalised_objective(problem_.cell().collision.penalty, penalties, cycle_time);
}

Evaluation BatchEvaluator::evaluate(const Chromosome& c) const {
  const int n = problem_.n_tasks();
  const int m = problem_.n_robots();
  const SplitShape shape = split_shape(m, n);
  if (c.seq.size() != static_cast<std::size_t>(n) || c.cfg.size() != c.seq.size() ||
      (n >= 2 && c.split.size() != static_cast<std::size_t>(shape.length)) ||
      (!c.priority.empty() && c.priority.size() + 1 != static_cast<std::size_t>(m)))
    throw std::invalid_argument("evaluate: chromosome sizes do not match " + std::to_string(n) +
                                " tasks and " + std::to_string(m) + " robots");
  return m == 2 ? evaluate_two(c) : evaluate_many(c);
}

Evaluation BatchEvaluator::evaluate_two(const Chromosome& c) const {
  const int n = problem_.n_tasks();
  const int n1 = c.n1();
  const int* seq = c.seq.data();
  const std::uint8_t* cfg = c.cfg.data();
  Evaluation e;
  Workspace* ws = check_collisions_ ? &workspace() : nullptr;
  for (int b = 0; b < 2; ++b) {
    const RobotTables& tab = problem_.robot(b);
    const std::uint8_t* resolve = tab.resolve.data();
    const double* tau = tab.move_time.data();
    const std::size_t stride = static_cast<std::size_t>(n) * kConfigs;
    const int lo = b == 0 ? 0 : n1, hi = b == 0 ? n1 : n;
    if (ws) ws->nodes[b].clear();
    // Same arithmetic as compute_times(): t += τ(prev, node); t += dwell; closing move last.
    double t = 0.0;
    int first = -1, prev = -1;
    for (int i = lo; i < hi; ++i) {
      const int task = seq[i];
      const std::uint8_t k = resolve[task * kConfigs + (cfg[i] & 7)];
      if (k == kNoConfig) {
        ++e.unreachable;
        continue;
      }
      const int node = task * kConfigs + k;
      if (prev >= 0) {
        t += tau[static_cast<std::size_t>(prev) * stride + node];
      } else {
        first = node;
      }
      if (has_dwell_) t += problem_.dwell(task);  // adding 0.0 would not change t
      prev = node;
      if (ws) ws->nodes[b].push_back(node);
    }
    if (prev >= 0 && prev != first) t += tau[static_cast<std::size_t>(prev) * stride + first];
    e.robot_cycle_time[b] = t;
  }
  e.cycle_time = std::max(e.robot_cycle_time[0], e.robot_cycle_time[1]);
  if (ws) count_collisions(*ws, 2, c.priority, e);
  e.objective = objective(e.cycle_time, e.penalties());
  return e;
}

Evaluation BatchEvaluator::evaluate_many(const Chromosome& c) const {
  // One pass over the sequence, each robot's tour summed in its own visiting order, so the times
  // are those of compute_times() on decode(c), bit for bit.
  const int n = problem_.n_tasks();
  const int m = problem_.n_robots();
  const std::size_t stride = static_cast<std::size_t>(n) * kConfigs;
  Evaluation e;
  Workspace* ws = check_collisions_ ? &workspace() : nullptr;
  if (ws)
    for (int b = 0; b < m; ++b) ws->nodes[b].clear();
  TourState tours[kMaxRobots];
  for (int i = 0; i < n; ++i) {
    const int gene = c.split[i];
    if (gene >= m)
      throw std::invalid_argument("evaluate: robot gene " + std::to_string(gene) + " at position " +
                                  std::to_string(i) + " for " + std::to_string(m) + " robots");
    const int task = c.seq[i];
    const int b = problem_.resolve_robot(task, gene);
    const RobotTables& tab = problem_.robot(b);
    const std::uint8_t k = tab.resolve[task * kConfigs + (c.cfg[i] & 7)];
    if (k == kNoConfig) {
      ++e.unreachable;
      continue;
    }
    const int node = task * kConfigs + k;
    TourState& tour = tours[b];
    if (tour.prev >= 0) {
      tour.t += tab.move_time[static_cast<std::size_t>(tour.prev) * stride + node];
    } else {
      tour.first = node;
    }
    if (has_dwell_) tour.t += problem_.dwell(task);
    tour.prev = node;
    if (ws) ws->nodes[b].push_back(node);
  }
  for (int b = 0; b < m; ++b) {
    TourState& tour = tours[b];
    if (tour.prev >= 0 && tour.prev != tour.first)
      tour.t +=
          problem_.robot(b).move_time[static_cast<std::size_t>(tour.prev) * stride + tour.first];
    e.robot_cycle_time[b] = tour.t;
    e.cycle_time = std::max(e.cycle_time, tour.t);
  }
  if (ws) count_collisions(*ws, m, c.priority, e);
  e.objective = objective(e.cycle_time, e.penalties());
  return e;
}

void BatchEvaluator::count_collisions(Workspace& ws, int m,
                                      std::span<const std::uint8_t> priority,
                                      Evaluation& e) const {
  if (wait_) {
    priority_order(priority, std::span<int>(ws.order, static_cast<std::size_t>(m)));
    count_with_waits(ws, e);
    return;
  }
  for (int b = 0; b < m; ++b) {
    ws.timeline[b].clear();
    append_timeline(problem_, b, ws.nodes[b], e.cycle_time, ws.timeline[b]);
  }
  for (int a = 0; a < m; ++a)
    for (int b = a + 1; b < m; ++b)
      e.collisions += collision_->count(a, ws.timeline[a], b, ws.timeline[b]);
  if (obstacles_)
    for (int b = 0; b < m; ++b) e.obstacle_collisions += obstacles_->count(b, ws.timeline[b]);
}

void BatchEvaluator::count_with_waits(Workspace& ws, Evaluation& e) const {
  const int m = problem_.n_robots();
  WaitPlan& plan = ws.plan;
  insert_waits(problem_, collision_.get(), std::span<const std::vector<int>>(ws.nodes, m), plan,
               std::span<const int>(ws.order, static_cast<std::size_t>(m)));
  e.cycle_time = plan.cycle_time;
  for (int b = 0; b < m; ++b) e.robot_cycle_time[b] = plan.robot_cycle_time[b];
  for (int r = 1; r < m; ++r) {
    const int b = plan.order[r];
    const Timeline& tb = plan.timeline[b];
    // Only the intervals the insertion did not find clear of the robots above (MODEL.md §3b):
    // moves and holds that found no clear start, its final rest, and so on.
    Timeline& unknown = ws.timeline[b];
    unknown.clear();
    for (std::size_t i = 0; i < tb.size(); ++i)
      if (!plan.known_clear[b][i]) unknown.push_back(tb[i]);
    const std::span<const TimelineInterval> checked = unknown;
    for (int q = 0; q < r; ++q) {
      const int a = plan.order[q];  // each pair in robot index order, as the full count has it
      e.collisions += a < b ? collision_->count(a, plan.timeline[a], b, checked)
                            : collision_->count(b, checked, a, plan.timeline[a]);
    }
  }
  if (obstacles_)
    for (int b = 0; b < m; ++b) e.obstacle_collisions += obstacles_->count(b, plan.timeline[b]);
}

void BatchEvaluator::evaluate(std::span<const Chromosome> chromosomes,
                              std::span<Evaluation> results) const {
  const std::size_t n = std::min(chromosomes.size(), results.size());
  for (std::size_t i = 0; i < n; ++i) results[i] = evaluate(chromosomes[i]);
}

}  // namespace cellsched
