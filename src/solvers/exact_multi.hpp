// Private to src/solvers/exact*.cpp, cells of M > 2 robots (MODEL.md §7): one partition's
// schedules (M tours, with their rotations) in increasing T (MultiStream), and the best-first
// merge of the partitions' streams (MultiSearch), the M-robot twin of exact_search.cpp's
// SplitStream and PairSearch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "cellsched/problem.hpp"
#include "cellsched/schedule.hpp"
#include "cellsched/solvers/exact.hpp"
#include "exact_robots.hpp"
#include "exact_tours.hpp"

namespace cellsched::exact::detail {

/// One partition (robot β takes sets[β], possibly none): schedules in increasing T.
class MultiStream {
 public:
  MultiStream(const Problem& problem, const std::vector<HeldKarp>& hk, const std::uint32_t* sets);

  /// Lower bound on T of every schedule not yet yielded; +inf when none is left.
  double key();
  /// Takes robot b's next tour (b sooner, returned) as its rotations (m·m nodes; none for an
  /// empty tour), which pair with every tour the other robots have given, at T = t.
  int advance(std::vector<std::uint8_t>& rotations, double& t);
  /// Records robot b's rotations as given.
  void keep(int b, const std::vector<std::uint8_t>& rotations);

  int robots() const noexcept { return static_cast<int>(robots_.size()); }
  int size(int b) const noexcept { return robots_[b].size; }
  /// Tours (rotations) robot b has given.
  std::size_t n_seen(int b) const noexcept { return robots_[b].n_seen; }
  /// Robot b's rotations, m nodes each.
  const std::vector<std::uint8_t>& seen(int b) const noexcept { return robots_[b].seen; }
  std::size_t memory_bytes() const noexcept;

 private:
  struct Robot {
    std::unique_ptr<TourStream> stream;  ///< null for an empty set
    bool empty_taken = false;            ///< an empty set's one (empty) tour was given
    int size = 0;
    std::size_t n_seen = 0;
    std::vector<std::uint8_t> seen;
  };
  double peek(int b);

  std::vector<Robot> robots_;
  std::vector<std::uint8_t> tour_;
};

/// One step: the next tour (T = t) of robot b in one partition, with every combination of the
/// tours the other robots have given there.
struct MultiStep {
  std::size_t index = 0;         ///< the partition's stream
  std::size_t bytes_before = 0;  ///< its memory before the step
  double t = 0.0;
  int b = 0;
  std::size_t n_new = 0;  ///< rotations of robot b's tour
  std::size_t n_old = 0;  ///< combinations of the other robots' tours
  std::size_t n_pairs = 0;
  double key = kInf;  ///< the partition's key after the step
};

/// Best-first merge of the partitions' streams; a partition opens when the least key reaches it.
class MultiSearch {
 public:
  MultiSearch(const Problem& problem, const std::vector<HeldKarp>& hk, const RobotDp& dp);

  /// Opens the partitions due; returns the least T of any schedule not yet given (+inf: none).
  double open_splits();
  /// Takes the next tour of the partition with the least key (one must be open).
  MultiStep take();
  /// The schedule of one combination of the step.
  Schedule pair_schedule(const MultiStep& step, std::size_t pair) const;
  /// Keeps the step's tours and sets its key; the memory follows.
  void finish(MultiStep& step);
  /// Puts the partition back in the queue, or drops it when it has nothing left.
  void requeue(const MultiStep& step);
  std::size_t memory() const noexcept { return streams_bytes_ + batches_.memory_bytes(); }
  /// Writes the counters and the peak memory into the result.
  void report(Result& result) const;

 private:
  struct Open {
    double key;
    std::size_t index;
  };
  void open_next();
  void push(double key, std::size_t index);
  void note_peak() noexcept;

  const Problem& problem_;
  const std::vector<HeldKarp>& hk_;
  PartitionBatches batches_;
  std::vector<std::unique_ptr<MultiStream>> streams_;
  std::vector<Open> open_;
  std::vector<std::uint8_t> rotations_;
  std::size_t streams_bytes_ = 0;
  std::size_t peak_memory_ = 0;
  std::uint64_t partitions_opened_ = 0;
  std::uint64_t tours_enumerated_ = 0;
};

}  // namespace cellsched::exact::detail
