// Migration topologies of the island model: who sends migrants to whom.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cellsched::ga {

/// How islands exchange migrants.
enum class Topology {
  ring,             ///< island i sends to island i + 1 (mod K)
  fully_connected,  ///< every island sends to every other
  none,             ///< no migration: K independent runs
};

/// The topology of that name (`ring`, `fully_connected`, `none`), if any.
std::optional<Topology> parse_topology(std::string_view name) noexcept;
/// The name of a topology.
std::string_view to_string(Topology t) noexcept;
/// "ring, fully_connected, none", for messages.
std::string topology_names();

/// For each island, the other islands it receives migrants from, in increasing index order.
std::vector<std::vector<int>> migration_sources(Topology t, int islands);

}  // namespace cellsched::ga
