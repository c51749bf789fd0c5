// The config's `search` block, read through the settings table (ga/settings.hpp).
#pragma once

#include "cellsched/ga/settings.hpp"
#include "json_node.hpp"

namespace cellsched::io {

/// The validated settings of a `search` block for a cell of `n_tasks` tasks (docs/model.md §8).
ga::SearchSettings read_search(const Node& n, int n_tasks);

}  // namespace cellsched::io
