#include "cellsched/ga/topology.hpp"

#include <algorithm>

namespace cellsched::ga {

std::optional<Topology> parse_topology(std::string_view name) noexcept {
  if (name == "ring") return Topology::ring;
  if (name == "fully_connected") return Topology::fully_connected;
  if (name == "none") return Topology::none;
  return std::nullopt;
}

std::string_view to_string(Topology t) noexcept {
  switch (t) {
    case Topology::ring: return "ring";
    case Topology::fully_connected: return "fully_connected";
    case Topology::none: return "none";
  }
  return "none";
}

std::string topology_names() { return "ring, fully_connected, none"; }

std::vector<std::vector<int>> migration_sources(Topology t, int islands) {
  std::vector<std::vector<int>> sources(static_cast<std::size_t>(std::max(islands, 0)));
  if (islands < 2) return sources;
  for (int i = 0; i < islands; ++i) {
    switch (t) {
      case Topology::ring: sources[i].push_back((i + islands - 1) % islands); break;
      case Topology::fully_connected:
        for (int j = 0; j < islands; ++j)
          if (j != i) sources[i].push_back(j);
        break;
      case Topology::none: break;
    }
  }
  return sources;
}

}  // namespace cellsched::ga
