// The run's history, one row per generation merged, kept bounded: every improvement of the best,
// the rest thinned evenly on a power-of-two grid of generations (docs/model.md §8, "History").
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cellsched::ga {

/// One row of the history: the archipelago after a generation.
struct GenerationRecord {
  int generation = 0;               ///< 0 = initial populations
  std::int64_t evaluations = 0;     ///< evaluator calls so far, all islands
  std::int64_t cache_hits = 0;      ///< members taken from the caches so far
  double best = 0.0;                ///< best-ever E so far
  double mean = 0.0;                ///< mean E over all members
  std::vector<double> island_best;  ///< least E of each island's population
  std::vector<double> island_mean;  ///< mean E of each island's population
};

/// At most kMaxRows rows of generations 0…last; the same rows whatever checkpoints came between.
class BoundedHistory {
 public:
  /// The most rows kept.
  static constexpr std::size_t kMaxRows = 2000;

  /// Appends the next generation's row (generation = the last one's + 1) and thins.
  void push(GenerationRecord row);
  /// Puts back a saved state: rows, their improvement flags and the grid stride; false if invalid.
  bool restore(std::vector<GenerationRecord> rows, std::vector<bool> improvement, int stride);

  const std::vector<GenerationRecord>& rows() const noexcept { return rows_; }
  /// Whether row i was kept as an improvement of the best.
  bool improvement(std::size_t i) const { return improvement_[i]; }
  /// The grid: rows at multiples of it are kept.
  int stride() const noexcept { return stride_; }
  bool empty() const noexcept { return rows_.empty(); }
  const GenerationRecord& back() const { return rows_.back(); }
  /// Takes the rows out (the history is empty afterwards).
  std::vector<GenerationRecord> take_rows();

 private:
  /// Whether row i stays: an improvement, on the grid, or the last row.
  bool kept(std::size_t i) const;
  /// One thinning step: halve the improvement rows if they hold over half the rows, else the grid.
  void thin();

  std::vector<GenerationRecord> rows_;
  std::vector<bool> improvement_;
  int stride_ = 1;
};

}  // namespace cellsched::ga
