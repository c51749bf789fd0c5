#include "cellsched/problem.hpp"

#include <array>
#include <limits>
#include <stdexcept>
#include <string>

namespace cellsched {

Problem::Problem(const Cell& cell) : cell_(cell) {
  const int n = n_tasks();
  if (n > kMaxTasks)
    throw std::length_error("Problem: " + std::to_string(n) + " tasks, at most " +
                            std::to_string(kMaxTasks) + " (the move-time tables would take " +
                            std::to_string(move_table_bytes(n) >> 20) + " MiB per robot)");
  const int nodes = n * kConfigs;
  for (std::size_t b = 0; b < cell_.robots.size(); ++b) {
    const Robot& robot = cell_.robots[b];
    RobotTables t;
    t.n_tasks = n;
    t.valid.assign(static_cast<std::size_t>(nodes), 0);
    t.resolve.assign(nodes, kNoConfig);
    t.joints.assign(nodes + 1, Joints{});
    t.n_valid.assign(n, 0);
    t.blocked_by.assign(static_cast<std::size_t>(nodes), -1);
    const Environment& env = cell_.environment;
    const double clearance = cell_.collision.enabled ? cell_.collision.clearance : 0.0;
    for (int p = 0; p < n; ++p) {
      // A task the robot may not do (tasks[].robots) is one it cannot reach (MODEL.md §2).
      if (!cell_.tasks[p].allows(static_cast<int>(b))) continue;
      const IkSolutions s = ik(robot.model, task_in_base(robot, cell_.tasks[p]));
      std::array<bool, kConfigs> valid = s.valid;
      for (int k = 0; k < kConfigs; ++k) {
        // A configuration whose pose touches an obstacle is not in V(β, p) (MODEL.md §3a).
        if (valid[k] && !env.empty()) {
          std::array<Vec3, kLinkPoints> pts = link_points(robot.model, s.joints[k]);
          for (Vec3& x : pts) x = robot.base * x;
          const int o = env.blocking(pts, robot.model.link_radius, clearance);
          t.blocked_by[t.node(p, k)] = static_cast<std::int16_t>(o);
          valid[k] = o < 0;
        }
        t.valid[t.node(p, k)] = valid[k];
        t.joints[t.node(p, k)] = s.joints[k];
        t.n_valid[p] += valid[k];
      }
      for (int g = 0; g < kConfigs; ++g) {
        for (int step = 0; step < kConfigs; ++step) {
          const int k = (g + step) % kConfigs;
          if (valid[k]) {
            t.resolve[t.node(p, g)] = static_cast<std::uint8_t>(k);
            break;
          }
        }
      }
    }
    t.joints[t.home_node()] = robot.home;
    t.move_time.assign(static_cast<std::size_t>(nodes) * nodes,
                       std::numeric_limits<double>::infinity());
    for (int a = 0; a < nodes; ++a) {
      if (!t.valid[a]) continue;
      for (int b = 0; b < nodes; ++b) {
        if (t.valid[b]) {
          t.move_time[static_cast<std::size_t>(a) * nodes + b] =
              move_time(robot.model, t.joints[a], t.joints[b]);
        }
      }
    }
    tables_.push_back(std::move(t));
  }
  for (const Task& task : cell_.tasks) {
    dwell_.push_back(task.dwell);
    total_dwell_ += task.dwell;
  }
  const int m = n_robots();
  robot_resolve_.assign(static_cast<std::size_t>(n) * kMaxRobots, 0);
  for (int p = 0; p < n; ++p)
    for (int g = 0; g < m; ++g) {
      int robot = g;
      for (int step = 0; step < m; ++step)
        if (tables_[(g + step) % m].reachable(p)) {
          robot = (g + step) % m;
          break;
        }
      robot_resolve_[static_cast<std::size_t>(p) * kMaxRobots + g] =
          static_cast<std::uint8_t>(robot);
    }
}

}  // namespace cellsched
