// The subset DP over robots of MODEL.md §7 (M > 2 robots): f_β over every task set from the
// Held–Karp tables, the suffix minima rest_k(U) = min over S ⊆ U of max(f_k(S), rest_{k+1}(U∖S)),
// and the partitions of the tasks in increasing bound, walked depth first with those minima.
#include "exact_robots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/task_arena.h>

#include "cellsched/parallel.hpp"

namespace cellsched::exact::detail {

namespace {

/// Batches holding more partitions than this halve the next batch's width; fewer than a
/// sixteenth of it double it.
constexpr std::size_t kBatchTarget = std::size_t{1} << 16;
/// A walk that collects more than this many partitions is redone with a narrower batch (unless
/// the batch is already within round-off of its start: ties cannot be split).
constexpr std::size_t kBatchMax = std::size_t{1} << 22;

/// The set a robot's rest table is read at: rest[k], or f of the last robot.
const std::vector<double>& suffix(const RobotDp& dp, int k) {
  return k + 1 == static_cast<int>(dp.tour.size()) ? dp.tour[k] : dp.rest[k];
}

/// min over S ⊆ U ∩ allowed of max(f(S), next(U∖S)).
double least_split(const std::vector<double>& f, const std::vector<double>& next,
                   std::uint32_t allowed, std::uint32_t tasks) noexcept {
  const std::uint32_t avail = tasks & allowed;
  double best = kInf;
  for (std::uint32_t s = avail;; s = (s - 1) & avail) {
    best = std::min(best, std::max(f[s], next[tasks ^ s]));
    if (s == 0) break;
  }
  return best;
}

}  // namespace

double robot_dp_steps(int n_robots, int n_tasks) noexcept {
  return (n_robots - 2) * std::pow(3.0, n_tasks) + (n_robots + 1) * std::ldexp(1.0, n_tasks);
}

std::size_t robot_dp_bytes(int n_robots, int n_tasks) noexcept {
  return static_cast<std::size_t>(2 * n_robots - 2) * (std::size_t{1} << n_tasks) * sizeof(double);
}

RobotDp robot_dp(const std::vector<HeldKarp>& hk, int n_tasks, bool drop_unreachable, int threads) {
  RobotDp dp;
  const int m = static_cast<int>(hk.size());
  const std::uint32_t full = bit(n_tasks) - 1, n_sets = bit(n_tasks);
  dp.drop_unreachable = drop_unreachable;
  for (const HeldKarp& h : hk) dp.reach.push_back(drop_unreachable ? full : h.reachable_mask());
  dp.tour.assign(m, std::vector<double>(n_sets, kInf));
  dp.rest.resize(m);
  tbb::task_arena arena(threads);
  arena.execute([&] {
    for (int b = 0; b < m; ++b) {
      const std::uint32_t r = hk[b].reachable_mask();
      parallel_for_range(tbb::blocked_range<std::uint32_t>(0, n_sets, 1024),
                         [&](const tbb::blocked_range<std::uint32_t>& range) {
                           for (std::uint32_t s = range.begin(); s != range.end(); ++s)
                             dp.tour[b][s] = hk[b].tour_time(drop_unreachable ? s & r : s);
                         });
    }
    for (int k = m - 2; k >= 1; --k) {
      dp.rest[k].assign(n_sets, kInf);
      const std::vector<double>& next = suffix(dp, k + 1);
      parallel_for_range(tbb::blocked_range<std::uint32_t>(0, n_sets, 64),
                         [&](const tbb::blocked_range<std::uint32_t>& range) {
                           for (std::uint32_t u = range.begin(); u != range.end(); ++u)
                             dp.rest[k][u] = least_split(dp.tour[k], next, dp.reach[k], u);
                         });
    }
  });
  dp.optimum = least_split(dp.tour[0], suffix(dp, 1), dp.reach[0], full);
  return dp;
}

PartitionBatches::PartitionBatches(const RobotDp& dp, int n_tasks)
    : dp_(dp),
      robots_(static_cast<int>(dp.tour.size())),
      full_(bit(n_tasks) - 1),
      width_(std::max(1e-2 * dp.optimum, 1e-3)),
      beyond_(dp.optimum),
      path_(dp.tour.size(), 0) {}

double PartitionBatches::key() const noexcept {
  if (ready()) return lower(bounds_[next_]);
  return beyond_ < kInf ? lower(beyond_) : kInf;
}

void PartitionBatches::next_batch() {
  lo_ = hi_;
  const double start = beyond_;
  while (true) {
    hi_ = start + width_;
    beyond_ = kInf;
    bounds_.clear();
    sets_.clear();
    next_ = 0;
    capped_ = width_ > 1e-12 * start;
    collect(0, full_, 0.0);
    if (!overflow_) break;
    overflow_ = false;
    width_ *= 1.0 / 16;
  }
  const std::size_t n = bounds_.size();
  if (n > kBatchTarget) {
    width_ *= 0.5;
  } else if (n < kBatchTarget / 16) {
    width_ *= 2;
  }
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0u);
  std::stable_sort(order_.begin(), order_.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return bounds_[a] < bounds_[b]; });
  std::vector<double> bounds(n);
  std::vector<std::uint32_t> sets(sets_.size());
  for (std::size_t i = 0; i < n; ++i) {
    bounds[i] = bounds_[order_[i]];
    std::copy_n(&sets_[std::size_t{order_[i]} * robots_], robots_, &sets[i * robots_]);
  }
  bounds_ = std::move(bounds);
  sets_ = std::move(sets);
}

void PartitionBatches::collect(int k, std::uint32_t tasks, double so_far) {
  if (overflow_) return;
  if (k + 1 == robots_) {
    path_[k] = tasks;
    emit(std::max(so_far, dp_.tour[k][tasks]));
    return;
  }
  const std::vector<double>& f = dp_.tour[k];
  const std::vector<double>& next = suffix(dp_, k + 1);
  const std::uint32_t avail = tasks & dp_.reach[k];
  for (std::uint32_t s = avail;; s = (s - 1) & avail) {
    const double mine = std::max(so_far, f[s]);
    const double bound = std::max(mine, next[tasks ^ s]);
    if (bound < hi_) {
      path_[k] = s;
      collect(k + 1, tasks ^ s, mine);
    } else if (bound < kInf) {
      beyond_ = std::min(beyond_, bound);
    }
    if (s == 0) break;
  }
}

void PartitionBatches::emit(double bound) {
  if (bound < lo_) return;  // produced by an earlier batch
  if (!(bound < hi_)) {
    if (bound < kInf) beyond_ = std::min(beyond_, bound);
    return;
  }
  bounds_.push_back(bound);
  sets_.insert(sets_.end(), path_.begin(), path_.end());
  if (capped_ && bounds_.size() > kBatchMax) overflow_ = true;
}

}  // namespace cellsched::exact::detail
