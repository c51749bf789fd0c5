// The enumeration of MODEL.md §7 for M > 2 robots: partitions opened in increasing relaxed bound
// (exact_robots.hpp), each partition's schedules in increasing T, merged best-first.
#include "exact_multi.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace cellsched::exact::detail {

MultiStream::MultiStream(const Problem& problem, const std::vector<HeldKarp>& hk,
                         const std::uint32_t* sets)
    : robots_(hk.size()) {
  for (std::size_t b = 0; b < hk.size(); ++b) {
    Robot& r = robots_[b];
    r.size = std::popcount(sets[b]);
    if (sets[b] != 0)
      r.stream = std::make_unique<TourStream>(problem, hk[b], static_cast<int>(b), sets[b]);
  }
}

double MultiStream::peek(int b) {
  Robot& r = robots_[b];
  if (r.stream) return r.stream->peek();
  return r.empty_taken ? kInf : 0.0;
}

double MultiStream::key() {
  double least = kInf;
  for (int b = 0; b < robots(); ++b) least = std::min(least, peek(b));
  // A robot that has given no tour yet must give one for any schedule.
  double k = least;
  for (int b = 0; b < robots(); ++b)
    if (robots_[b].n_seen == 0) k = std::max(k, peek(b));
  return k;
}

int MultiStream::advance(std::vector<std::uint8_t>& rotations, double& t) {
  int b = 0;
  t = kInf;
  for (int c = 0; c < robots(); ++c) {
    const double p = peek(c);
    if (p < t) {
      t = p;
      b = c;
    }
  }
  Robot& r = robots_[b];
  const int m = r.size;
  if (!r.stream) {
    r.empty_taken = true;
    rotations.clear();
    return b;
  }
  r.stream->take(tour_);
  rotations.resize(static_cast<std::size_t>(m) * m);
  for (int k = 0; k < m; ++k)
    for (int i = 0; i < m; ++i) rotations[k * m + i] = tour_[(k + i) % m];
  return b;
}

void MultiStream::keep(int b, const std::vector<std::uint8_t>& rotations) {
  Robot& r = robots_[b];
  r.seen.insert(r.seen.end(), rotations.begin(), rotations.end());
  r.n_seen += r.size == 0 ? 1 : static_cast<std::size_t>(r.size);
}

std::size_t MultiStream::memory_bytes() const noexcept {
  std::size_t bytes = sizeof(*this) + tour_.capacity() + robots_.capacity() * sizeof(Robot);
  for (const Robot& r : robots_) {
    bytes += r.seen.capacity();
    if (r.stream) bytes += sizeof(TourStream) + r.stream->memory_bytes();
  }
  return bytes;
}

MultiSearch::MultiSearch(const Problem& problem, const std::vector<HeldKarp>& hk, const RobotDp& dp)
    : problem_(problem), hk_(hk), batches_(dp, problem.n_tasks()) {}

double MultiSearch::open_splits() {
  while (true) {
    const double closed_key = batches_.key();
    const double open_key = open_.empty() ? kInf : open_.front().key;
    if (!(closed_key <= open_key && closed_key < kInf)) return std::min(closed_key, open_key);
    if (batches_.ready()) {
      open_next();
    } else {
      batches_.next_batch();
      note_peak();
    }
  }
}

void MultiSearch::open_next() {
  streams_.push_back(std::make_unique<MultiStream>(problem_, hk_, batches_.pop()));
  const double key = streams_.back()->key();
  streams_bytes_ += streams_.back()->memory_bytes();
  if (key < kInf) {
    push(key, streams_.size() - 1);
  } else {
    streams_bytes_ -= streams_.back()->memory_bytes();
    streams_.back().reset();
  }
  ++partitions_opened_;
  note_peak();
}

void MultiSearch::push(double key, std::size_t index) {
  open_.push_back({key, index});
  std::push_heap(open_.begin(), open_.end(), LeastKeyFirst{});
}

void MultiSearch::note_peak() noexcept { peak_memory_ = std::max(peak_memory_, memory()); }

MultiStep MultiSearch::take() {
  std::pop_heap(open_.begin(), open_.end(), LeastKeyFirst{});
  MultiStep step;
  step.index = open_.back().index;
  open_.pop_back();
  MultiStream& stream = *streams_[step.index];
  step.bytes_before = stream.memory_bytes();
  step.b = stream.advance(rotations_, step.t);
  ++tours_enumerated_;
  const int m = stream.size(step.b);
  step.n_new = m == 0 ? 1 : rotations_.size() / m;
  step.n_old = 1;
  for (int c = 0; c < stream.robots(); ++c)
    if (c != step.b) step.n_old *= stream.n_seen(c);
  step.n_pairs = step.n_new * step.n_old;
  return step;
}

Schedule MultiSearch::pair_schedule(const MultiStep& step, std::size_t pair) const {
  const MultiStream& stream = *streams_[step.index];
  Schedule s;
  s.tours.resize(stream.robots());
  auto add = [&](int b, const std::uint8_t* nodes) {
    for (int i = 0; i < stream.size(b); ++i)
      s.tours[b].visits.push_back({nodes[i] / kConfigs, nodes[i] % kConfigs, 0.0});
  };
  add(step.b, rotations_.data() + (pair / step.n_old) * stream.size(step.b));
  // The other robots' tours: a mixed-radix index, the last robot fastest.
  std::size_t rest = pair % step.n_old;
  for (int c = stream.robots() - 1; c >= 0; --c) {
    if (c == step.b) continue;
    const std::size_t n = stream.n_seen(c);
    add(c, stream.seen(c).data() + (rest % n) * stream.size(c));
    rest /= n;
  }
  compute_times(problem_, s);
  return s;
}

void MultiSearch::finish(MultiStep& step) {
  MultiStream& stream = *streams_[step.index];
  stream.keep(step.b, rotations_);
  step.key = stream.key();
  streams_bytes_ += stream.memory_bytes() - step.bytes_before;  // capacities only grow
  note_peak();
}

void MultiSearch::requeue(const MultiStep& step) {
  if (step.key < kInf) {
    push(step.key, step.index);
  } else {
    streams_bytes_ -= streams_[step.index]->memory_bytes();
    streams_[step.index].reset();
  }
}

void MultiSearch::report(Result& result) const {
  result.partitions_opened = partitions_opened_;
  result.tours_enumerated = tours_enumerated_;
  result.search_memory_bytes = std::max(peak_memory_, memory());
}

}  // namespace cellsched::exact::detail
