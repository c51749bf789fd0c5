// Timelines of the robots' cycles (MODEL.md §3): intervals of dwells, moves and the final rest.
#include "cellsched/timeline.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cellsched {

double tour_cycle_time(const Problem& problem, int robot, std::span<const int> nodes,
                       std::span<const double> waits) {
  const RobotTables& tab = problem.robot(robot);
  double t = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (i > 0) t += tab.tau(nodes[i - 1], nodes[i]);
    t += problem.dwell(nodes[i] / kConfigs);
    if (!waits.empty() && waits[i] != 0.0) t += waits[i];
  }
  if (nodes.size() > 1) t += tab.tau(nodes.back(), nodes.front());
  return t;
}

double append_timeline(const Problem& problem, int robot, std::span<const int> nodes,
                       double cycle_time, Timeline& out, std::span<const double> waits) {
  const RobotTables& tab = problem.robot(robot);
  if (nodes.empty()) {
    if (cycle_time > 0.0) out.push_back({0.0, cycle_time, tab.home_node(), tab.home_node()});
    return 0.0;
  }
  double t = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (i > 0) {
      const double s = t;
      t += tab.tau(nodes[i - 1], nodes[i]);
      if (t > s) out.push_back({s, t, nodes[i - 1], nodes[i]});
    }
    const double s = t;
    t += problem.dwell(nodes[i] / kConfigs);
    if (!waits.empty() && waits[i] != 0.0) t += waits[i];  // one hold: dwell and wait
    if (t > s) out.push_back({s, t, nodes[i], nodes[i]});
  }
  if (nodes.size() > 1) {
    const double s = t;
    t += tab.tau(nodes.back(), nodes.front());
    if (t > s) out.push_back({s, t, nodes.back(), nodes.front()});
  }
  if (cycle_time > t) out.push_back({t, cycle_time, nodes.front(), nodes.front()});
  return t;
}

std::vector<Timeline> build_timelines(const Problem& problem, const Schedule& s) {
  const int robots = static_cast<int>(s.tours.size());
  if (robots > problem.n_robots())
    throw std::invalid_argument("schedule has " + std::to_string(robots) +
                                " tours but the cell has " + std::to_string(problem.n_robots()) +
                                " robots");
  std::vector<std::vector<int>> nodes(robots);
  std::vector<std::vector<double>> waits(robots);
  double T = 0.0;
  for (int r = 0; r < robots; ++r) {
    const RobotTables& tab = problem.robot(r);
    for (std::size_t v = 0; v < s.tours[r].visits.size(); ++v) {
      const Visit& visit = s.tours[r].visits[v];
      if (visit.task < 0 || visit.task >= problem.n_tasks() || visit.config < 0 ||
          visit.config >= kConfigs || !tab.valid[tab.node(visit.task, visit.config)])
        throw std::invalid_argument("robot " + std::to_string(r) + " visit " + std::to_string(v) +
                                    ": no valid configuration " + std::to_string(visit.config) +
                                    " at task index " + std::to_string(visit.task));
      nodes[r].push_back(tab.node(visit.task, visit.config));
      waits[r].push_back(visit.wait);
    }
    T = std::max(T, tour_cycle_time(problem, r, nodes[r], waits[r]));
  }
  std::vector<Timeline> out(robots);
  for (int r = 0; r < robots; ++r) append_timeline(problem, r, nodes[r], T, out[r], waits[r]);
  return out;
}

std::array<Vec3, kLinkPoints> world_link_points_at(const Problem& problem, int robot,
                                                   const TimelineInterval& iv, double t) {
  const Robot& r = problem.cell().robots[robot];
  const RobotTables& tab = problem.robot(robot);
  const Joints& qa = tab.joints[iv.from];
  const Joints& qb = tab.joints[iv.to];
  const double u =
      iv.is_static() ? 0.0 : std::clamp((t - iv.start) / (iv.end - iv.start), 0.0, 1.0);
  Joints q;
  for (int j = 0; j < kJoints; ++j) q[j] = qa[j] + u * (qb[j] - qa[j]);
  auto pts = link_points(r.model, q);
  for (Vec3& p : pts) p = r.base * p;
  return pts;
}

}  // namespace cellsched
