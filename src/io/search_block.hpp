// The config's `search` block, read through the settings table (ga/settings.hpp).
#pragma once

#include "cellsched/ga/settings.hpp"
#include "json_node.hpp"

namespace cellsched::io {

/// The settings of a `search` block: a given preset first sets its defaults, then every other key
/// given wins; validated for a cell of `n_tasks` tasks (ga::validate), naming /search/KEY.
ga::SearchSettings read_search(const Node& n, int n_tasks);

}  // namespace cellsched::io
