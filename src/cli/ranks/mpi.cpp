// `cellsched-mpi`: the islands spread over the ranks of the Open MPI job this process is in
// (`mpirun -np R cellsched-mpi solve …`; started alone it is a job of one rank). The thread that
// runs the search calls the collectives of ga::Ranks between epochs; the islands' threads look
// for stop requests every generation. A mutex keeps the calls one at a time
// (MPI_THREAD_SERIALIZED).
#include <mpi.h>

#include <atomic>
#include <climits>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "cellsched/error.hpp"
#include "ranks.hpp"

namespace cellsched::cli {

namespace {

/// The tag of a stop request (its one int is unused).
constexpr int kStopTag = 20;
/// The tag of the migrants one rank sends another after an epoch.
constexpr int kMigrantTag = 21;

class MpiRanks final : public ga::Ranks {
 public:
  MpiRanks() {
    // A rank waits at the exchanges for the slowest (milliseconds, not microseconds): it yields
    // its core while it polls, to the other ranks and threads on it, unless told otherwise
    // (`mpirun --mca mpi_yield_when_idle 0`). Open MPI reads this at MPI_Init; others ignore it.
    setenv("OMPI_MCA_mpi_yield_when_idle", "1", 0);
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    // A failed call ends the job with Open MPI's message (the default handler): no rank waits on
    // one that is gone.
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    if (provided < MPI_THREAD_SERIALIZED) {
      MPI_Finalize();
      throw std::runtime_error("this MPI library cannot take calls from several threads one at a "
                               "time (MPI_THREAD_SERIALIZED), which cellsched-mpi needs");
    }
  }
  ~MpiRanks() override {
    if (!settled_)  // a run that ended by an error: no rank waits for these sends
      for (MPI_Request& r : requests_)
        if (r != MPI_REQUEST_NULL) MPI_Request_free(&r);
    MPI_Finalize();
  }

  int rank() const noexcept override { return rank_; }
  int size() const noexcept override { return size_; }

  std::vector<std::string> all_gather(const std::string& mine) const override {
    return collect(mine, true);
  }

  std::vector<std::string> gather_to_first(const std::string& mine) const override {
    return collect(mine, false);
  }

  std::vector<std::string> send_receive(const std::vector<std::string>& to_each,
                                        const std::vector<char>& from) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t n = static_cast<std::size_t>(size_);
    std::vector<MPI_Request> sends;
    for (std::size_t r = 0; r < n; ++r) {
      if (to_each[r].empty()) continue;
      if (to_each[r].size() > static_cast<std::size_t>(INT_MAX))
        throw InputError("the migrants of one rank exceed 2 GiB: use fewer migrants");
      sends.emplace_back();
      MPI_Isend(to_each[r].data(), static_cast<int>(to_each[r].size()), MPI_BYTE,
                static_cast<int>(r), kMigrantTag, MPI_COMM_WORLD, &sends.back());
    }
    std::vector<std::string> got(n);
    for (std::size_t r = 0; r < n; ++r) {
      if (from[r] == 0) continue;
      MPI_Status status;
      MPI_Probe(static_cast<int>(r), kMigrantTag, MPI_COMM_WORLD, &status);
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      got[r].resize(static_cast<std::size_t>(count));
      MPI_Recv(got[r].data(), count, MPI_BYTE, static_cast<int>(r), kMigrantTag, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
    }
    MPI_Waitall(static_cast<int>(sends.size()), sends.data(), MPI_STATUSES_IGNORE);
    return got;
  }

  bool any(bool mine) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    int in = mine ? 1 : 0, out = 0;
    MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return out != 0;
  }

  void ask_stop() const override {
    if (asked_.exchange(true)) return;
    const std::lock_guard<std::mutex> lock(mutex_);
    requests_.resize(static_cast<std::size_t>(size_), MPI_REQUEST_NULL);
    for (int r = 0; r < size_; ++r)
      if (r != rank_)
        MPI_Isend(&stop_word_, 1, MPI_INT, r, kStopTag, MPI_COMM_WORLD,
                  &requests_[static_cast<std::size_t>(r)]);
  }

  bool stop_asked() const override {
    if (heard_.load(std::memory_order_relaxed) > 0) return true;
    const std::lock_guard<std::mutex> lock(mutex_);
    int found = 0;
    MPI_Iprobe(MPI_ANY_SOURCE, kStopTag, MPI_COMM_WORLD, &found, MPI_STATUS_IGNORE);
    if (found) receive_stop();
    return found != 0;
  }

  void settle_stops() const override {
    if (settled_) return;
    settled_ = true;
    // Every rank that asked sent one request to each other rank: take in the ones not yet heard,
    // and complete this rank's own sends.
    int asked = asked_.load() ? 1 : 0, askers = 0;
    const std::lock_guard<std::mutex> lock(mutex_);
    MPI_Allreduce(&asked, &askers, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    while (heard_.load() < askers - asked) receive_stop();
    if (!requests_.empty())
      MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE);
  }

 private:
  /// Every rank's bytes in rank order: to every rank (`everyone`) or to rank 0 alone (the others
  /// get an empty list).
  std::vector<std::string> collect(const std::string& mine, bool everyone) const {
    if (mine.size() > static_cast<std::size_t>(INT_MAX))
      throw InputError("the islands of one rank exceed 2 GiB of state: use fewer per rank");
    const std::lock_guard<std::mutex> lock(mutex_);
    int count = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size_)), starts(counts.size());
    if (everyone)
      MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    else
      MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    const bool receives = everyone || rank_ == 0;
    long long total = 0;
    for (std::size_t r = 0; receives && r < counts.size(); ++r) {
      if (total > INT_MAX) throw InputError("the islands' states exceed 2 GiB: use fewer islands");
      starts[r] = static_cast<int>(total);
      total += counts[r];
    }
    std::string all(static_cast<std::size_t>(total), '\0');
    if (everyone)
      MPI_Allgatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), starts.data(),
                     MPI_BYTE, MPI_COMM_WORLD);
    else
      MPI_Gatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), starts.data(), MPI_BYTE,
                  0, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (std::size_t r = 0; receives && r < counts.size(); ++r)
      out.push_back(
          all.substr(static_cast<std::size_t>(starts[r]), static_cast<std::size_t>(counts[r])));
    return out;
  }

  /// One stop request, from any rank (the mutex held).
  void receive_stop() const {
    int word = 0;
    MPI_Recv(&word, 1, MPI_INT, MPI_ANY_SOURCE, kStopTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    heard_.fetch_add(1);
  }

  int rank_ = 0;
  int size_ = 1;
  mutable std::mutex mutex_;                ///< one MPI call at a time
  mutable std::atomic<bool> asked_{false};  ///< this rank sent its stop requests
  mutable std::atomic<int> heard_{0};       ///< stop requests received
  mutable std::vector<MPI_Request> requests_;
  mutable bool settled_ = false;
  const int stop_word_ = 1;
};

}  // namespace

std::unique_ptr<ga::Ranks> make_ranks() { return std::make_unique<MpiRanks>(); }

}  // namespace cellsched::cli
