// The processes a run's islands are spread over (docs/model.md §6b). In-process (the default) one
// rank holds every island; over MPI (cellsched-mpi, src/mpi/) island i runs on rank i mod R and
// the ranks exchange the states of their islands at every epoch boundary.
#pragma once

#include <string>
#include <vector>

namespace cellsched::ga {

/// The ranks of a run, and the collectives and stop requests the island model needs. Every rank
/// calls the collectives in the same order, from the thread that runs Archipelago::run.
class Ranks {
 public:
  Ranks() = default;
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;
  virtual ~Ranks() = default;

  /// This process's rank in [0, size()).
  virtual int rank() const noexcept { return 0; }
  /// Number of ranks.
  virtual int size() const noexcept { return 1; }
  /// The rank that runs island i.
  int owner(int island) const noexcept { return island % size(); }
  /// Whether this rank runs island i.
  bool owns(int island) const noexcept { return owner(island) == rank(); }
  /// Every rank's bytes, in rank order (this rank's `mine` at rank()).
  virtual std::vector<std::string> all_gather(const std::string& mine) const { return {mine}; }
  /// Every rank's bytes, in rank order, on rank 0; an empty list on the other ranks.
  virtual std::vector<std::string> gather_to_first(const std::string& mine) const { return {mine}; }
  /// Point to point: to_each[r] goes to rank r where it is not empty (one entry per rank), and
  /// what each rank r with from[r] set sent this one is returned at r (the rest empty). Every
  /// rank calls it at the same point; from[r] must be set exactly where rank r sends this one
  /// bytes.
  virtual std::vector<std::string> send_receive(const std::vector<std::string>& to_each,
                                                const std::vector<char>& from) const {
    (void)from;
    return to_each;
  }
  /// Whether any rank passes true.
  virtual bool any(bool mine) const { return mine; }

  /// Asks every other rank to stop its islands (any thread; the later calls do nothing).
  virtual void ask_stop() const {}
  /// Whether another rank asked to stop (any thread; cheap enough for every generation).
  virtual bool stop_asked() const { return false; }
  /// Takes in every stop request still on its way, so that the job ends clean: every rank calls
  /// it once, at the same point, after its last ask_stop.
  virtual void settle_stops() const {}
};

}  // namespace cellsched::ga
