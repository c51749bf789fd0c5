// Dense-sampling collision oracle (MODEL.md §3): slow and deliberately plain, for tests and
// benchmarks of the fast check. Timelines are rebuilt from the schedule's arrival times and waits;
// arms are placed with kinematics' link_points and compared with geometry's capsule_distance.
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "cellsched/collision.hpp"
#include "cellsched/timeline.hpp"

namespace cellsched {

namespace {

/// Timeline of one tour from its (recomputed) arrival times.
Timeline dense_timeline(const Problem& problem, int robot, const RobotTour& tour, double T) {
  const RobotTables& tab = problem.robot(robot);
  Timeline out;
  const auto& v = tour.visits;
  if (v.empty()) {
    if (T > 0) out.push_back({0.0, T, tab.home_node(), tab.home_node()});
    return out;
  }
  auto node = [&](std::size_t i) { return tab.node(v[i].task, v[i].config); };
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) {
      const double leave = v[i - 1].depart(problem);
      if (v[i].arrive > leave) out.push_back({leave, v[i].arrive, node(i - 1), node(i)});
    }
    const double leave = v[i].depart(problem);
    if (leave > v[i].arrive) out.push_back({v[i].arrive, leave, node(i), node(i)});
  }
  const double leave = v.back().depart(problem);
  if (v.size() > 1 && tour.cycle_time > leave)
    out.push_back({leave, tour.cycle_time, node(v.size() - 1), node(0)});
  if (T > tour.cycle_time) out.push_back({tour.cycle_time, T, node(0), node(0)});
  return out;
}

/// World capsules of a robot during interval `iv` at time t.
std::array<Capsule, kLinks> capsules_at(const Problem& problem, int robot,
                                        const TimelineInterval& iv, double t) {
  const auto pts = world_link_points_at(problem, robot, iv, t);
  const RobotModel& m = problem.cell().robots[robot].model;
  std::array<Capsule, kLinks> caps;
  for (int l = 0; l < kLinks; ++l) caps[l] = {pts[l], pts[l + 1], m.link_radius[l]};
  return caps;
}

/// Smallest surface distance between the capsules of two arms.
double arm_distance(const std::array<Capsule, kLinks>& a, const std::array<Capsule, kLinks>& b) {
  double d = std::numeric_limits<double>::infinity();
  for (const Capsule& ca : a)
    for (const Capsule& cb : b) d = std::min(d, capsule_distance(ca, cb));
  return d;
}

}  // namespace

DenseCollisionResult collisions_dense(const Problem& problem, const Schedule& s, int a, int b,
                                      double dt, double extra_clearance) {
  if (!(dt > 0)) throw std::invalid_argument("collisions_dense: dt must be positive");
  if (a < 0 || b < 0 || a == b || a >= static_cast<int>(s.tours.size()) ||
      b >= static_cast<int>(s.tours.size()))
    throw std::invalid_argument("collisions_dense: robots " + std::to_string(a) + " and " +
                                std::to_string(b) + " are not two tours of the schedule");
  Schedule timed = s;
  compute_times(problem, timed);
  const double T = timed.cycle_time();
  DenseCollisionResult res;
  res.timeline_a = dense_timeline(problem, a, timed.tours[a], T);
  res.timeline_b = dense_timeline(problem, b, timed.tours[b], T);
  const double clearance = problem.cell().collision.clearance;
  for (int i = 0; i < static_cast<int>(res.timeline_a.size()); ++i) {
    for (int j = 0; j < static_cast<int>(res.timeline_b.size()); ++j) {
      const TimelineInterval& ia = res.timeline_a[i];
      const TimelineInterval& ib = res.timeline_b[j];
      const double lo = std::max(ia.start, ib.start);
      const double hi = std::min(ia.end, ib.end);
      if (!(hi > lo)) continue;
      // A standing arm is placed once; two standing arms are compared once.
      const auto fixed_a = capsules_at(problem, a, ia, lo);
      const auto fixed_b = capsules_at(problem, b, ib, lo);
      double min_gap = std::numeric_limits<double>::infinity();
      for (long k = 0; min_gap >= extra_clearance; ++k) {
        const double t = std::min(lo + static_cast<double>(k) * dt, hi);
        const double d = arm_distance(ia.is_static() ? fixed_a : capsules_at(problem, a, ia, t),
                                      ib.is_static() ? fixed_b : capsules_at(problem, b, ib, t));
        min_gap = std::min(min_gap, d - clearance);
        if (t >= hi || (ia.is_static() && ib.is_static())) break;
      }
      res.overlaps.push_back({{i, j}, min_gap});
      if (min_gap < extra_clearance) res.pairs.push_back({i, j});
    }
  }
  return res;
}

int count_collisions_dense(const Problem& problem, const Schedule& s, double dt,
                           double extra_clearance) {
  int total = 0;
  const int robots = static_cast<int>(s.tours.size());
  for (int a = 0; a < robots; ++a)
    for (int b = a + 1; b < robots; ++b)
      total +=
          static_cast<int>(collisions_dense(problem, s, a, b, dt, extra_clearance).pairs.size());
  return total;
}

}  // namespace cellsched
