#include "cellsched/config_choice.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace cellsched {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Least move time of closed `order` through config c of order[0]; sets `pred` and `last` (−1:
/// none).
double closed_layered_path(const RobotTables& t, std::span<const int> order, int c,
                           std::vector<std::array<int, kConfigs>>& pred, int& last) {
  // pred[i][l]: the configuration of visit i − 1 on the best path to configuration l of visit i.
  const int m = static_cast<int>(order.size());
  std::array<double, kConfigs> dist;
  dist.fill(kInf);
  dist[c] = 0.0;
  for (int i = 1; i < m; ++i) {
    std::array<double, kConfigs> next;
    next.fill(kInf);
    pred[i].fill(-1);
    for (int l = 0; l < kConfigs; ++l) {
      if (!t.valid[t.node(order[i], l)]) continue;
      for (int k = 0; k < kConfigs; ++k) {
        if (dist[k] == kInf) continue;
        const double v = dist[k] + t.tau(t.node(order[i - 1], k), t.node(order[i], l));
        if (v < next[l]) {
          next[l] = v;
          pred[i][l] = k;
        }
      }
    }
    dist = next;
  }
  last = -1;
  double total = kInf;
  for (int l = 0; l < kConfigs; ++l) {
    if (dist[l] == kInf) continue;
    const double v = dist[l] + t.tau(t.node(order[m - 1], l), t.node(order[0], c));
    if (v < total) {
      total = v;
      last = l;
    }
  }
  return total;
}

}  // namespace

ConfigPlan choose_configs(const Problem& problem, int robot, std::span<const int> order) {
  const RobotTables& t = problem.robot(robot);
  const int m = static_cast<int>(order.size());
  ConfigPlan plan;
  for (int p : order) {
    if (!t.reachable(p))
      throw std::invalid_argument("choose_configs: task " + std::to_string(p) +
                                  " is not reachable by robot " + std::to_string(robot));
    plan.cycle_time += problem.dwell(p);
  }
  if (m == 0) return plan;
  if (m == 1) {
    for (int k = 0; k < kConfigs; ++k)
      if (t.valid[t.node(order[0], k)]) {
        plan.configs = {k};
        return plan;
      }
  }

  // One layered shortest path per start configuration c of order[0], closed back to (order[0], c).
  double best = kInf;
  std::vector<std::array<int, kConfigs>> pred(static_cast<std::size_t>(m));  // −1: none
  for (int c = 0; c < kConfigs; ++c) {
    if (!t.valid[t.node(order[0], c)]) continue;
    int last;
    const double total = closed_layered_path(t, order, c, pred, last);
    if (last >= 0 && total < best) {
      best = total;
      plan.configs.assign(static_cast<std::size_t>(m), 0);
      plan.configs[m - 1] = last;
      for (int i = m - 1; i > 0; --i) plan.configs[i - 1] = pred[i][plan.configs[i]];
    }
  }
  plan.cycle_time += best;
  return plan;
}

}  // namespace cellsched
