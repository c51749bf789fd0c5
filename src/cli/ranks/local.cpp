// `cellsched`: every island runs in this process.
#include "ranks.hpp"

namespace cellsched::cli {

std::unique_ptr<ga::Ranks> make_ranks() { return std::make_unique<ga::Ranks>(); }

}  // namespace cellsched::cli
