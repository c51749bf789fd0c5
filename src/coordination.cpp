// Priority with delay insertion (MODEL.md §3b): the robots are fixed one after another in priority
// order; each move of a lower robot starts at the earliest event of the fixed robots at which
// neither its hold nor the move touches them.
#include "cellsched/coordination.hpp"

#include <algorithm>
#include <limits>
#include <memory>

#include "cellsched/collision.hpp"

namespace cellsched {

namespace {

/// Whether interval `iv` of robot b touches the robots fixed before it.
bool touches_fixed(const CollisionChecker& checker, int b, const TimelineInterval& iv,
                   const WaitPlan& plan) {
  for (int r = 0; r < plan.rank[b]; ++r) {
    const int h = plan.order[r];
    const Timeline& th = plan.timeline[h];
    const auto first = std::partition_point(
        th.begin(), th.end(), [&iv](const TimelineInterval& x) { return x.end <= iv.start; });
    // Only the intervals that overlap iv: the same pairs the whole timeline would give.
    const auto last = std::partition_point(
        first, th.end(), [&iv](const TimelineInterval& x) { return x.start < iv.end; });
    const std::span<const TimelineInterval> overlap(first, last);
    if (checker.touches(b, std::span<const TimelineInterval>(&iv, 1), h, overlap)) return true;
  }
  return false;
}

/// Adds the events (interval ends, up to the last arrival) of fixed robot b, kept sorted.
void add_events(int b, double last, WaitPlan& plan) {
  const Timeline& tl = plan.timeline[b];
  for (int i = 0; i < static_cast<int>(tl.size()); ++i)
    if (tl[i].end <= last) plan.events.push_back({tl[i].end, b, i});
  std::stable_sort(plan.events.begin(), plan.events.end(),
                   [](const WaitPlan::Event& x, const WaitPlan::Event& y) {
                     return x.time < y.time || (x.time == y.time && x.robot < y.robot);
                   });
}

/// Where a lower robot's move starts (MODEL.md §3b): at the event `cause` after a wait (none: at
/// once), and whether its hold and its move, as placed, were checked whole and found clear of the
/// fixed robots.
struct Start {
  const WaitPlan::Event* cause = nullptr;
  bool hold_clear = false;
  bool move_clear = false;
};

Start choose_start(const CollisionChecker& checker, int b, double arrive, double ready, int from,
                   int to, double tau, const WaitPlan& plan) {
  // The first candidate whose move is clear is the only one whose hold needs checking: every
  // earlier candidate failed on its move, and the hold [arrive, depart] is static, so its
  // contacts only grow with the wait; where it touches, no later candidate can work either.
  auto move_clear = [&](double cand) {
    return tau <= 0.0 || !touches_fixed(checker, b, {cand, cand + tau, from, to}, plan);
  };
  Start start;
  if (move_clear(ready)) {  // at once: the hold is the dwell alone
    start.move_clear = true;
    start.hold_clear =
        !(ready > arrive) || !touches_fixed(checker, b, {arrive, ready, from, from}, plan);
    return start;
  }
  auto it = std::partition_point(plan.events.begin(), plan.events.end(),
                                 [ready](const WaitPlan::Event& e) { return e.time <= ready; });
  double last = ready;
  for (; it != plan.events.end(); ++it) {
    if (it->time == last) continue;  // same candidate as the previous event
    last = it->time;
    const double depart = ready + (it->time - ready);  // the sums the timeline will hold
    if (!move_clear(depart)) continue;
    if (!touches_fixed(checker, b, {arrive, depart, from, from}, plan)) {
      start.cause = &*it;
      start.hold_clear = start.move_clear = true;
    }
    break;
  }
  return start;  // no cause: it starts at once, contacts and all, nothing known clear
}

/// The rests end at T (a rest that starts at T has no length and goes).
void end_rests_at_cycle_time(int m, WaitPlan& plan) {
  for (int b = 0; b < m; ++b) {
    Timeline& tl = plan.timeline[b];
    if (tl.back().start < plan.cycle_time) {
      tl.back().end = plan.cycle_time;
    } else {
      tl.pop_back();
      plan.end_visit[b].pop_back();
      plan.known_clear[b].pop_back();
    }
  }
}

}  // namespace

void insert_waits(const Problem& problem, const CollisionChecker* checker,
                  std::span<const std::vector<int>> nodes, WaitPlan& plan,
                  std::span<const int> order) {
  const int m = static_cast<int>(nodes.size());
  for (int r = 0; r < m; ++r) {
    plan.order[r] = order.empty() ? r : order[r];
    plan.rank[plan.order[r]] = r;
  }
  plan.events.clear();
  plan.interlocks.clear();
  plan.cycle_time = 0.0;
  // Every robot's t_β with waits is below the sum of all free-running t_β (each wait ends by the
  // last arrival of a higher robot): the fixed robots rest until this horizon while others insert.
  double horizon = 1.0;
  for (int b = 0; b < m; ++b) horizon += 2.0 * tour_cycle_time(problem, b, nodes[b]);
  for (int r = 0; r < m; ++r) {
    const int b = plan.order[r];
    const RobotTables& tab = problem.robot(b);
    const std::vector<int>& v = nodes[b];
    Timeline& tl = plan.timeline[b];
    std::vector<double>& wait = plan.wait[b];
    std::vector<int>& end_visit = plan.end_visit[b];
    std::vector<std::uint8_t>& known_clear = plan.known_clear[b];
    tl.clear();
    end_visit.clear();
    known_clear.clear();
    wait.assign(v.size(), 0.0);
    auto push = [&](const TimelineInterval& iv, int visit, bool clear = false) {
      tl.push_back(iv);
      end_visit.push_back(visit);
      known_clear.push_back(clear ? 1 : 0);
    };
    double t = 0.0;
    const std::size_t k = v.size();
    if (k == 0) {
      push({0.0, horizon, tab.home_node(), tab.home_node()}, 0);
    } else if (k == 1) {
      t = problem.dwell(v[0] / kConfigs);
      if (t > 0.0) push({0.0, t, v[0], v[0]}, 0);
      push({t, horizon, v[0], v[0]}, 0);
    } else {
      for (std::size_t i = 0; i < k; ++i) {
        const int from = v[i], to = v[(i + 1) % k];
        const double arrive = t;
        const double ready = t + problem.dwell(from / kConfigs);
        const double tau = tab.tau(from, to);
        double depart = ready;
        Start start;
        if (checker && r > 0) {
          start = choose_start(*checker, b, arrive, ready, from, to, tau, plan);
          if (start.cause) {
            const WaitPlan::Event& e = *start.cause;
            wait[i] = e.time - ready;
            depart = ready + wait[i];
            const TimelineInterval& civ = plan.timeline[e.robot][e.interval];
            plan.interlocks.push_back({b, static_cast<int>(i), wait[i], e.robot,
                                       plan.end_visit[e.robot][e.interval], civ.is_static()});
          }
        }
        if (depart > arrive) push({arrive, depart, from, from}, static_cast<int>(i), start.hold_clear);
        t = depart + tau;
        if (t > depart) push({depart, t, from, to}, static_cast<int>((i + 1) % k), start.move_clear);
      }
      push({t, horizon, v[0], v[0]}, 0);
    }
    plan.robot_cycle_time[b] = t;
    plan.cycle_time = std::max(plan.cycle_time, t);
    if (checker && r + 1 < m) add_events(b, t, plan);
  }
  end_rests_at_cycle_time(m, plan);
}

std::vector<Interlock> coordinate(const Problem& problem, Schedule& s,
                                  const CollisionChecker* checker) {
  const int m = static_cast<int>(s.tours.size());
  std::vector<std::vector<int>> nodes(static_cast<std::size_t>(m));
  for (int b = 0; b < m; ++b)
    for (const Visit& v : s.tours[b].visits)
      nodes[b].push_back(problem.robot(b).node(v.task, v.config));
  std::unique_ptr<CollisionChecker> own;
  if (!checker && problem.cell().collision.enabled) {
    own = std::make_unique<CollisionChecker>(problem);
    checker = own.get();
  }
  WaitPlan plan;
  insert_waits(problem, checker, nodes, plan, s.priority);
  for (int b = 0; b < m; ++b)
    for (std::size_t i = 0; i < s.tours[b].visits.size(); ++i)
      s.tours[b].visits[i].wait = plan.wait[b][i];
  compute_times(problem, s);
  return plan.interlocks;
}

}  // namespace cellsched
