// The bounded history (docs/model.md §8): what is kept depends only on the rows pushed, so a run
// resumed from a checkpoint keeps the rows the uninterrupted run keeps.
#include "cellsched/ga/history.hpp"

#include <utility>

namespace cellsched::ga {

bool BoundedHistory::kept(std::size_t i) const {
  return improvement_[i] || rows_[i].generation % stride_ == 0 || i + 1 == rows_.size();
}

void BoundedHistory::push(GenerationRecord row) {
  const bool improved = !rows_.empty() && row.best < rows_.back().best;
  // The previous row was kept only as the last one.
  if (!rows_.empty() && !improvement_.back() && rows_.back().generation % stride_ != 0) {
    rows_.pop_back();
    improvement_.pop_back();
  }
  rows_.push_back(std::move(row));
  improvement_.push_back(improved);
  while (rows_.size() > kMaxRows) thin();
}

void BoundedHistory::thin() {
  std::size_t improvements = 0;
  for (const bool b : improvement_) improvements += b ? 1 : 0;
  if (improvements > kMaxRows / 2) {
    // Every second improvement row, counted from the newest (which stays), becomes a plain row.
    bool drop = false;
    for (std::size_t i = improvement_.size(); i-- > 0;) {
      if (!improvement_[i]) continue;
      if (drop) improvement_[i] = false;
      drop = !drop;
    }
  } else {
    stride_ *= 2;
  }
  std::size_t out = 0;
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    if (!kept(i)) continue;
    if (out != i) {
      rows_[out] = std::move(rows_[i]);
      improvement_[out] = improvement_[i];
    }
    ++out;
  }
  rows_.resize(out);
  improvement_.resize(out);
}

bool BoundedHistory::restore(std::vector<GenerationRecord> rows, std::vector<bool> improvement,
                             int stride) {
  if (rows.empty() || rows.size() > kMaxRows || improvement.size() != rows.size()) return false;
  if (stride < 1 || (stride & (stride - 1)) != 0 || rows.front().generation != 0) return false;
  rows_ = std::move(rows);
  improvement_ = std::move(improvement);
  stride_ = stride;
  std::size_t on_grid = 0;
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    if (!kept(i) || (i > 0 && rows_[i].generation <= rows_[i - 1].generation)) return false;
    on_grid += rows_[i].generation % stride_ == 0 ? 1 : 0;
  }
  // Every multiple of the stride up to the last row is there.
  return on_grid == static_cast<std::size_t>(rows_.back().generation / stride_) + 1;
}

std::vector<GenerationRecord> BoundedHistory::take_rows() {
  improvement_.clear();
  stride_ = 1;
  return std::exchange(rows_, {});
}

}  // namespace cellsched::ga
