// Reading the `obstacles` list and the `floor` of a cell config (MODEL.md §3a, §8), with binary
// and ASCII STL meshes. Private to the config reader.
#pragma once

#include <string>
#include <vector>

#include "cellsched/cell.hpp"
#include "json_node.hpp"

namespace cellsched::io {

/// Triangles of an STL file (binary or ASCII), in file units; errors name `at`, the file, the
/// triangle.
std::vector<Triangle> read_stl(const std::string& path, const Node& at);
/// The `obstacles` list; mesh paths are relative to the directory of `source`.
std::vector<Obstacle> read_obstacles(const Node& list, const std::string& source);
/// Refuses base columns that touch an obstacle and tasks every allowed robot reaches only through
/// one (MODEL.md §8).
void check_obstacles(const Node& root, const Cell& cell);

}  // namespace cellsched::io
