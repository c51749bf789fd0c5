// Private to src/solvers/exact_search.cpp: the enumeration of one robot's closed tours in
// increasing cycle time (TourStream) and of one split's tour pairs in increasing T (SplitStream).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <vector>

#include "cellsched/problem.hpp"
#include "cellsched/solvers/exact.hpp"
#include "exact_detail.hpp"

namespace cellsched::exact::detail {

/// A* enumeration of one robot's closed tours over S from s = min(S), in increasing cycle time.
class TourStream {
 public:
  TourStream(const Problem& problem, const HeldKarp& hk, int robot, std::uint32_t set)
      : hk_(hk),
        tables_(problem.robot(robot)),
        set_(set),
        start_(std::countr_zero(set)),
        size_(std::popcount(set)) {
    for (std::uint32_t b = set; b; b &= b - 1) dwell_ += problem.dwell(std::countr_zero(b));
    for (int c = 0; c < kConfigs; ++c) {
      if (!tables_.valid[tables_.node(start_, c)]) continue;
      if (size_ == 1) {
        push({dwell_, bit(start_), kNoParent, node(start_, c), static_cast<std::uint8_t>(c), 1},
             dwell_);
        continue;
      }
      const double h = hk_.closed_time(set_, c);
      if (h == kInf) continue;
      push({0.0, bit(start_), kNoParent, node(start_, c), static_cast<std::uint8_t>(c), 0},
           dwell_ + lower(h));
    }
  }

  /// Exact cycle time of the next tour; +inf when there is none.
  double peek() {
    while (!heap_.empty() && !nodes_[heap_.front().index].complete) {
      const std::uint32_t index = heap_.front().index;
      std::pop_heap(heap_.begin(), heap_.end(), LeastKeyFirst{});
      heap_.pop_back();
      expand(index);
    }
    return heap_.empty() ? kInf : heap_.front().key;
  }

  /// Removes the next tour (peek() must be finite) and writes its visits as task nodes p·8 + k.
  void take(std::vector<std::uint8_t>& visits) {
    const std::uint32_t index = heap_.front().index;
    std::pop_heap(heap_.begin(), heap_.end(), LeastKeyFirst{});
    heap_.pop_back();
    visits.resize(size_);
    int pos = size_;
    for (std::uint32_t i = index; i != kNoParent; i = nodes_[i].parent)
      visits[--pos] = nodes_[i].node;
  }

  int size() const noexcept { return size_; }
  std::size_t memory_bytes() const noexcept {
    return nodes_.capacity() * sizeof(SearchNode) + heap_.capacity() * sizeof(HeapEntry);
  }

 private:
  static constexpr std::uint32_t kNoParent = 0xFFFFFFFFu;

  struct SearchNode {
    double g;               ///< move time so far (complete: cycle time, dwell included)
    std::uint32_t visited;  ///< tasks visited, start included
    std::uint32_t parent;
    std::uint8_t node;  ///< current task node p·8 + k
    std::uint8_t start_config;
    std::uint8_t complete;
  };
  struct HeapEntry {
    double key;
    std::uint32_t index;
  };

  static std::uint8_t node(int task, int config) noexcept {
    return static_cast<std::uint8_t>(task * kConfigs + config);
  }

  void push(const SearchNode& n, double key) {
    nodes_.push_back(n);
    heap_.push_back({key, static_cast<std::uint32_t>(nodes_.size() - 1)});
    std::push_heap(heap_.begin(), heap_.end(), LeastKeyFirst{});
  }

  void expand(std::uint32_t index) {
    const SearchNode cur = nodes_[index];
    const int from = cur.node;
    const int c = cur.start_config;
    const int start_node = start_ * kConfigs + c;
    const std::uint32_t remaining = set_ & ~cur.visited;
    for (std::uint32_t ts = remaining; ts; ts &= ts - 1) {
      const int t = std::countr_zero(ts);
      const std::uint32_t visited = cur.visited | bit(t);
      for (int m = 0; m < kConfigs; ++m) {
        const int to = tables_.node(t, m);
        if (!tables_.valid[to] || hk_.excluded(from, to)) continue;
        const double g = cur.g + tables_.tau(from, to);
        if (visited == set_) {
          if (hk_.excluded(to, start_node)) continue;
          const double total = g + tables_.tau(to, start_node) + dwell_;
          push({total, visited, index, node(t, m), cur.start_config, 1}, total);
        } else {
          // Completion bound: τ is symmetric, so the cheapest way back from (t, m) through the
          // unvisited tasks to (s, c) is a Held–Karp path from s, reversed.
          const float h = hk_.path_time((set_ & ~visited) | bit(start_) | bit(t), t, m, c);
          if (h == kInfF) continue;
          push({g, visited, index, node(t, m), cur.start_config, 0}, g + dwell_ + lower(h));
        }
      }
    }
  }

  const HeldKarp& hk_;
  const RobotTables& tables_;
  std::uint32_t set_;
  int start_;
  int size_;
  double dwell_ = 0.0;
  std::vector<SearchNode> nodes_;
  std::vector<HeapEntry> heap_;
};

/// One split (robot 0 takes `set0`): pairs of tours, with their rotations, in increasing T.
class SplitStream {
 public:
  SplitStream(const Problem& problem, const HeldKarp& hk0, const HeldKarp& hk1, std::uint32_t set0,
              std::uint32_t set1)
      : set0_(set0),
        streams_{TourStream(problem, hk0, 0, set0), TourStream(problem, hk1, 1, set1)} {}

  /// Lower bound on T of every pair not yet yielded; +inf when none is left.
  double key() {
    const double n0 = streams_[0].peek(), n1 = streams_[1].peek();
    double k = std::min(n0, n1);
    if (seen_[0].empty()) k = std::max(k, n0);
    if (seen_[1].empty()) k = std::max(k, n1);
    return k;
  }

  /// Takes robot b's next tour (b sooner, returned): its rotations pair with seen(1 − b) at T = t.
  int advance(std::vector<std::uint8_t>& rotations, double& t) {
    const double n0 = streams_[0].peek(), n1 = streams_[1].peek();
    const int b = n0 <= n1 ? 0 : 1;
    t = b == 0 ? n0 : n1;
    streams_[b].take(tour_);
    const int m = streams_[b].size();
    rotations.resize(static_cast<std::size_t>(m) * m);
    for (int r = 0; r < m; ++r)
      for (int i = 0; i < m; ++i) rotations[r * m + i] = tour_[(r + i) % m];
    return b;
  }

  /// Records the rotations of robot b as given.
  void keep(int b, const std::vector<std::uint8_t>& rotations) {
    seen_[b].insert(seen_[b].end(), rotations.begin(), rotations.end());
  }

  const std::vector<std::uint8_t>& seen(int b) const noexcept { return seen_[b]; }
  int size(int b) const noexcept { return streams_[b].size(); }
  std::uint32_t set0() const noexcept { return set0_; }
  std::size_t memory_bytes() const noexcept {
    return sizeof(*this) + streams_[0].memory_bytes() + streams_[1].memory_bytes() +
           seen_[0].capacity() + seen_[1].capacity() + tour_.capacity();
  }

 private:
  std::uint32_t set0_;
  std::array<TourStream, 2> streams_;
  std::array<std::vector<std::uint8_t>, 2> seen_;
  std::vector<std::uint8_t> tour_;
};

}  // namespace cellsched::exact::detail
