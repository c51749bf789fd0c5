// What the ranks of an MPI job send each other of an island after each epoch (docs/model.md §6b):
// its generation, the log rows and improvements recorded since the last exchange (to every rank),
// and the migrants it sends (to the ranks whose islands take them), in a compact binary form. Every rank of a job runs the same build, so the
// numbers go in their native byte order, doubles bit for bit.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/island.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::ga {

/// The members an island sends at a migration, best first, with their evaluations.
struct Migrants {
  std::vector<Chromosome> members;
  std::vector<Evaluation> evaluations;
};

/// The best `count` distinct members of an island, as migrate() sends them.
Migrants migrants_of(const Island& island, int count);

/// Appends to `out` the island's records after generation `after`.
void write_digest(const Island& island, int after, std::string& out);

/// Reads one digest from `bytes` at `at` (advanced past it) into the island (Island::follow).
void read_digest(std::string_view bytes, std::size_t& at, Island& island);

/// Appends to `out` an island's migrants (evaluations of `n_robots` robots).
void write_migrants(const Migrants& migrants, int n_robots, std::string& out);

/// Reads migrants that write_migrants wrote from `bytes` at `at` (advanced past them).
Migrants read_migrants(std::string_view bytes, std::size_t& at, int n_robots);

}  // namespace cellsched::ga
