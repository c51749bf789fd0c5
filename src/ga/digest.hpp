// What the ranks of an MPI job send each other of an island after each epoch (docs/model.md §6b):
// its generation, the log rows and improvements recorded since the last exchange, and the
// migrants it sends, in a compact binary form. Every rank of a job runs the same build, so the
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

/// Appends to `out` the island's records after generation `after` and its migrants.
void write_digest(const Island& island, int after, const Migrants& migrants, std::string& out);

/// Reads one digest from `bytes` at `at` (advanced past it) into the island (Island::follow)
/// and returns its migrants.
Migrants read_digest(std::string_view bytes, std::size_t& at, Island& island);

}  // namespace cellsched::ga
