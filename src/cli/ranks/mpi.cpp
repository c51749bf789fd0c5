// `cellsched-mpi`: the islands spread over the ranks of the Open MPI job this process is in
// (`mpirun -np R cellsched-mpi solve …`; started alone it is a job of one rank). Only the thread
// that runs the search calls MPI (MPI_THREAD_FUNNELED): the two collectives of ga::Ranks.
#include <mpi.h>

#include <climits>
#include <string>
#include <vector>

#include "cellsched/error.hpp"
#include "ranks.hpp"

namespace cellsched::cli {

namespace {

class MpiRanks final : public ga::Ranks {
 public:
  MpiRanks() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    // A failed call ends the job with Open MPI's message (the default handler): no rank waits on
    // one that is gone.
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiRanks() override { MPI_Finalize(); }

  int rank() const noexcept override { return rank_; }
  int size() const noexcept override { return size_; }

  std::vector<std::string> all_gather(const std::string& mine) const override {
    if (mine.size() > static_cast<std::size_t>(INT_MAX))
      throw InputError("the islands of one rank exceed 2 GiB of state: use fewer per rank");
    int count = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size_)), starts(counts.size());
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    long long total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      if (total > INT_MAX) throw InputError("the islands' states exceed 2 GiB: use fewer islands");
      starts[r] = static_cast<int>(total);
      total += counts[r];
    }
    std::string all(static_cast<std::size_t>(total), '\0');
    MPI_Allgatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), starts.data(), MPI_BYTE,
                   MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (std::size_t r = 0; r < counts.size(); ++r)
      out.push_back(
          all.substr(static_cast<std::size_t>(starts[r]), static_cast<std::size_t>(counts[r])));
    return out;
  }

  bool any(bool mine) const override {
    int in = mine ? 1 : 0, out = 0;
    MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return out != 0;
  }

 private:
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace

std::unique_ptr<ga::Ranks> make_ranks() { return std::make_unique<MpiRanks>(); }

}  // namespace cellsched::cli
