// Exact configuration choice for a fixed tour (MODEL.md §7, two-phase phase 2; the memetic
// decoder): the least cycle time over every choice of one valid configuration per visit is a
// shortest path over the layered graph of configurations, one pass per start configuration since
// the tour is closed.
#pragma once

#include <span>
#include <vector>

#include "cellsched/problem.hpp"

namespace cellsched {

/// The configuration of every visit of one robot's tour and the cycle time t_β they give.
struct ConfigPlan {
  std::vector<int> configs;  ///< configs[i] for order[i]
  double cycle_time = 0;     ///< t_β (s), dwell included
};

/// Configurations of least t_β for closed `order` (std::invalid_argument: unreachable); O(m·8³).
ConfigPlan choose_configs(const Problem& problem, int robot, std::span<const int> order);

}  // namespace cellsched
