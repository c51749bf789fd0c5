// The ranks `solve` spreads its islands over: this process alone (cellsched) or the ranks of the
// Open MPI job it was started in (cellsched-mpi). The binary decides, by the file it links from
// src/cli/ranks/ (docs/model.md §6b).
#pragma once

#include <memory>

#include "cellsched/ga/ranks.hpp"

namespace cellsched::cli {

/// This process's ranks, for one `solve` (MPI is finalised when the last of them goes).
std::unique_ptr<ga::Ranks> make_ranks();

}  // namespace cellsched::cli
