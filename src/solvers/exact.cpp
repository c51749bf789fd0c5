#include "cellsched/solvers/exact.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "cellsched/error.hpp"
#include "cellsched/solvers/two_phase.hpp"
#include "cellsched/parallel.hpp"

namespace cellsched::exact {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();
/// Relative tolerance when comparing objectives that went through different summation orders.
constexpr double kObjectiveTolerance = 1e-12;
/// Pairs whose collisions are counted in one parallel batch.
constexpr std::size_t kPairBatch = 256;

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr std::uint32_t bit(int i) noexcept { return std::uint32_t{1} << i; }

/// A single-precision value turned into a lower bound on the exact one.
double lower(double v) noexcept { return v * (1.0 - kBoundSlack); }

/// Valid configuration counts |V(β, p)| of the tasks robot β reaches, in task order.
std::vector<int> config_counts(const Problem& problem, int robot) {
  std::vector<int> counts;
  for (int p = 0; p < problem.n_tasks(); ++p)
    if (problem.robot(robot).reachable(p)) counts.push_back(problem.robot(robot).n_valid[p]);
  return counts;
}

/// Bytes of one robot's tables. D[S] holds Σ_{j ∈ S∖s} |V(j)|·|V(s)| values (s = min S), and the
/// sets with minimum s that hold j > s number 2^(n−2−s).
std::size_t robot_bytes(const std::vector<int>& nv) noexcept {
  const int n = static_cast<int>(nv.size());
  double values = 0;
  for (int s = 0; s < n; ++s)
    for (int j = s + 1; j < n; ++j) values += double(nv[s]) * nv[j] * std::ldexp(1.0, n - 2 - s);
  const double sets = std::ldexp(1.0, n);
  int nodes = 0;
  for (int k : nv) nodes += k;
  const double bytes = values * sizeof(float)                       // D
                       + sets * (sizeof(std::uint64_t)              // offsets
                                 + sizeof(double)                   // f(S)
                                 + sizeof(std::uint32_t))           // sets ordered by size
                       + double(nodes) * nodes * sizeof(float);     // τ
  return bytes >= 0x1p62 ? std::numeric_limits<std::size_t>::max() : static_cast<std::size_t>(bytes);
}

/// "1.50 GiB", "24.0 MiB" or "512 bytes".
std::string gib(std::size_t bytes) {
  char buf[48];
  const double b = static_cast<double>(bytes);
  if (b >= double(1u << 30)) {
    std::snprintf(buf, sizeof buf, "%.2f GiB", b / double(1u << 30));
  } else if (b >= double(1u << 20)) {
    std::snprintf(buf, sizeof buf, "%.1f MiB", b / double(1u << 20));
  } else {
    std::snprintf(buf, sizeof buf, "%zu bytes", bytes);
  }
  return buf;
}

}  // namespace

std::string to_string(StopReason r) {
  switch (r) {
    case StopReason::Optimal: return "optimal";
    case StopReason::Exhausted: return "exhausted";
    case StopReason::Budget: return "budget";
    case StopReason::Memory: return "memory";
  }
  return "unknown";
}

std::size_t dp_memory_bytes(const Problem& problem) noexcept {
  std::size_t total = 0;
  for (int b = 0; b < problem.n_robots(); ++b) {
    const std::vector<int> nv = config_counts(problem, b);
    if (static_cast<int>(nv.size()) > kMaxTasks) return std::numeric_limits<std::size_t>::max();
    const std::size_t bytes = robot_bytes(nv);
    if (bytes > std::numeric_limits<std::size_t>::max() - total) return std::numeric_limits<std::size_t>::max();
    total += bytes;
  }
  return total;
}

void check_solvable(const Problem& problem, std::size_t max_memory) {
  const std::string& name = problem.cell().name;
  const std::string where = "exact" + (name.empty() ? std::string() : " (cell \"" + name + "\")");
  if (problem.n_robots() != 2)
    throw InputError(where + ": the solver splits tasks between exactly two robots, the cell has " +
                         std::to_string(problem.n_robots()));
  if (problem.n_tasks() > kMaxTasks)
    throw InputError(where + ": " + std::to_string(problem.n_tasks()) +
                         " tasks is more than the exact solver handles (at most " +
                         std::to_string(kMaxTasks) + ")");
  for (int b = 0; b < 2; ++b) {
    bool any = false;
    for (int p = 0; p < problem.n_tasks(); ++p) any = any || problem.robot(b).reachable(p);
    if (!any)
      throw InputError(where + ": robot \"" + problem.cell().robots[b].name +
                           "\" reaches no task, so every schedule assigns it an unreachable one");
  }
  const std::size_t need = dp_memory_bytes(problem);
  if (need > max_memory)
    throw InputError(where + ": the Held-Karp tables for " + std::to_string(problem.n_tasks()) +
                         " tasks need " + gib(need) + ", more than --max-memory " + gib(max_memory) +
                         " (raise --max-memory or use fewer tasks)");
}

// ---- Held–Karp ---------------------------------------------------------------------------------

namespace {

/// The Held–Karp recurrence for the sets whose start s has L valid configurations (the lanes):
/// D[S][j][l][·] = min over i ∈ S∖{s, j}, k of D[S∖{j}][i][k][·] + τ(i k → j l). One (S, j) block
/// of |V(j)| × L values is accumulated at once; each predecessor row is read once, and the lane
/// loop has a fixed length, so it unrolls and vectorises.
struct Recurrence {
  const int* first_node;
  const float* tau;
  int nodes;
  const std::uint64_t* offset;
  float* path;

  template <int L>
  void compute(std::uint32_t set) const noexcept {
    const int s = std::countr_zero(set);
    const int vs = first_node[s];
    const std::uint32_t rest = set & ~bit(s);
    float* dst = path + offset[set];
    for (std::uint32_t js = rest; js; js &= js - 1) {
      const int j = std::countr_zero(js);
      const int vj = first_node[j], nj = first_node[j + 1] - vj;
      const std::uint32_t prev = set & ~bit(j);
      const std::uint32_t prev_rest = prev & ~bit(s);
      alignas(32) float acc[kConfigs * L];
      if (prev_rest == 0) {
        for (int lj = 0; lj < nj; ++lj)
          for (int c = 0; c < L; ++c)
            acc[lj * L + c] = tau[static_cast<std::size_t>(vs + c) * nodes + vj + lj];
      } else {
        std::fill(acc, acc + nj * L, std::numeric_limits<float>::infinity());
        const float* src = path + offset[prev];
        for (std::uint32_t is = prev_rest; is; is &= is - 1) {
          const int i = std::countr_zero(is);
          const int vi = first_node[i], ni = first_node[i + 1] - vi;
          for (int ki = 0; ki < ni; ++ki, src += L) {
            const float* step = tau + static_cast<std::size_t>(vi + ki) * nodes + vj;
            for (int lj = 0; lj < nj; ++lj) {
              const float t = step[lj];
              float* a = acc + lj * L;
              for (int c = 0; c < L; ++c) a[c] = std::min(a[c], src[c] + t);
            }
          }
        }
      }
      const std::ptrdiff_t filled = static_cast<std::ptrdiff_t>(nj) * L;
      std::copy(acc, acc + filled, dst);
      dst += filled;
    }
  }

  void operator()(std::uint32_t set, int lanes) const noexcept {
    switch (lanes) {
      case 1: compute<1>(set); break;
      case 2: compute<2>(set); break;
      case 3: compute<3>(set); break;
      case 4: compute<4>(set); break;
      case 5: compute<5>(set); break;
      case 6: compute<6>(set); break;
      case 7: compute<7>(set); break;
      default: compute<8>(set); break;
    }
  }
};

}  // namespace

HeldKarp::HeldKarp(const Problem& problem, int robot, int threads) : robot_(robot) {
  const RobotTables& t = problem.robot(robot);
  const int n_global = problem.n_tasks();
  local_of_.assign(n_global, -1);
  for (int p = 0; p < n_global; ++p) {
    if (!t.reachable(p)) continue;
    local_of_[p] = static_cast<int>(global_of_.size());
    global_of_.push_back(p);
    reachable_ |= bit(p);
  }
  const int n = n_local_ = static_cast<int>(global_of_.size());
  lane_of_.assign(static_cast<std::size_t>(n) * kConfigs, -1);
  for (int p = 0; p < n; ++p) {
    first_node_.push_back(static_cast<int>(config_of_.size()));
    for (int k = 0; k < kConfigs; ++k) {
      if (!t.valid[t.node(global_of_[p], k)]) continue;
      lane_of_[p * kConfigs + k] = static_cast<std::int16_t>(config_of_.size() - first_node_.back());
      config_of_.push_back(static_cast<std::uint8_t>(k));
    }
    dwell_.push_back(problem.dwell(global_of_[p]));
  }
  const int nodes = static_cast<int>(config_of_.size());
  first_node_.push_back(nodes);
  auto global_node = [&](int v) {
    const int p = static_cast<int>(std::upper_bound(first_node_.begin(), first_node_.end(), v) -
                                   first_node_.begin()) - 1;
    return t.node(global_of_[p], config_of_[v]);
  };
  tau_.assign(static_cast<std::size_t>(nodes) * nodes, kInfF);
  for (int a = 0; a < nodes; ++a)
    for (int b = 0; b < nodes; ++b)
      tau_[static_cast<std::size_t>(a) * nodes + b] = static_cast<float>(t.tau(global_node(a), global_node(b)));

  const std::uint32_t n_sets = bit(n);
  offset_.assign(n_sets, 0);
  std::uint64_t next = 0;
  for (std::uint32_t set = 1; set < n_sets; ++set) {
    offset_[set] = next;
    const int s = std::countr_zero(set);
    std::uint64_t rows = 0;
    for (std::uint32_t js = set & ~bit(s); js; js &= js - 1) rows += n_configs(std::countr_zero(js));
    next += rows * n_configs(s);
  }
  path_.assign(next, kInfF);
  tour_.assign(n_sets, kInf);

  // Sets ordered by size, so that each layer only reads the one below.
  std::vector<std::uint32_t> by_size(n_sets);
  std::vector<std::size_t> layer_start(n + 2, 0);
  for (std::uint32_t set = 0; set < n_sets; ++set) ++layer_start[std::popcount(set) + 1];
  for (int k = 1; k <= n + 1; ++k) layer_start[k] += layer_start[k - 1];
  {
    std::vector<std::size_t> fill(layer_start.begin(), layer_start.end() - 1);
    for (std::uint32_t set = 0; set < n_sets; ++set) by_size[fill[std::popcount(set)]++] = set;
  }

  const Recurrence recurrence{first_node_.data(), tau_.data(), nodes, offset_.data(), path_.data()};
  tbb::task_arena arena(threads > 0 ? threads : tbb::info::default_concurrency());
  arena.execute([&] {
    for (int k = 2; k <= n; ++k) {
      parallel_for_range(tbb::blocked_range<std::size_t>(layer_start[k], layer_start[k + 1], 64),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                            const std::uint32_t set = by_size[i];
                            recurrence(set, n_configs(std::countr_zero(set)));
                          }
                        });
    }
    parallel_for_range(tbb::blocked_range<std::uint32_t>(0, n_sets, 256),
                      [&](const tbb::blocked_range<std::uint32_t>& r) {
                        for (std::uint32_t set = r.begin(); set != r.end(); ++set) {
                          double dwell = 0.0;
                          for (std::uint32_t b = set; b; b &= b - 1) dwell += dwell_[std::countr_zero(b)];
                          if (set == 0) {
                            tour_[set] = 0.0;
                          } else if (std::popcount(set) == 1) {
                            tour_[set] = dwell;
                          } else {
                            double best = kInf;
                            const int s = std::countr_zero(set);
                            for (int c = 0; c < kConfigs; ++c)
                              if (lane_of_[s * kConfigs + c] >= 0)
                                best = std::min(best, closed_local(set, c));
                            tour_[set] = best + dwell;
                          }
                        }
                      });
  });
}

std::uint32_t HeldKarp::to_local(std::uint32_t set) const noexcept {
  std::uint32_t local = 0;
  for (std::uint32_t b = set; b; b &= b - 1) local |= bit(local_of_[std::countr_zero(b)]);
  return local;
}

std::size_t HeldKarp::block(std::uint32_t local_set, int local_last) const noexcept {
  const int s = std::countr_zero(local_set);
  std::size_t rows = 0;
  for (std::uint32_t js = local_set & ~bit(s) & (bit(local_last) - 1); js; js &= js - 1)
    rows += n_configs(std::countr_zero(js));
  return offset_[local_set] + rows * n_configs(s);
}

double HeldKarp::closed_local(std::uint32_t local, int start_config) const noexcept {
  const int s = std::countr_zero(local);
  const int lane = lane_of_[s * kConfigs + start_config];
  if (lane < 0) return kInf;
  if (std::popcount(local) == 1) return 0.0;
  const int nodes = first_node_.back();
  const int lanes = n_configs(s);
  const int vs = first_node_[s] + lane;
  const float* row = &path_[offset_[local]];
  double best = kInf;
  for (std::uint32_t js = local & ~bit(s); js; js &= js - 1) {
    const int j = std::countr_zero(js);
    for (int v = first_node_[j]; v < first_node_[j + 1]; ++v, row += lanes) {
      const float d = row[lane];
      if (d == kInfF) continue;
      best = std::min(best, double(d) + double(tau_[static_cast<std::size_t>(v) * nodes + vs]));
    }
  }
  return best;
}

double HeldKarp::tour_time(std::uint32_t set) const noexcept {
  if (set & ~reachable_) return kInf;
  return tour_[to_local(set)];
}

float HeldKarp::path_time(std::uint32_t set, int last_task, int last_config,
                          int start_config) const noexcept {
  if (set & ~reachable_) return kInfF;
  const std::uint32_t local = to_local(set);
  const int s = std::countr_zero(local);
  const int j = local_of_[last_task];
  const int lane = lane_of_[s * kConfigs + start_config];
  const int row = lane_of_[j * kConfigs + last_config];
  if (lane < 0 || row < 0) return kInfF;
  return path_[block(local, j) + static_cast<std::size_t>(row) * n_configs(s) + lane];
}

double HeldKarp::closed_time(std::uint32_t set, int start_config) const noexcept {
  if ((set & ~reachable_) || set == 0) return kInf;
  return closed_local(to_local(set), start_config);
}

RobotTour HeldKarp::optimal_tour(const Problem& problem, std::uint32_t set) const {
  RobotTour tour;
  if (set == 0 || (set & ~reachable_)) return tour;
  const std::uint32_t local = to_local(set);
  const int s = std::countr_zero(local);
  const int nodes = first_node_.back();
  const int lanes = n_configs(s);
  auto tau = [&](int a, int b) { return tau_[static_cast<std::size_t>(a) * nodes + b]; };
  // Start configuration as tour_time chose it (first least), then the closing node.
  int best_c = -1;
  double best = kInf;
  for (int c = 0; c < kConfigs; ++c) {
    const double v = closed_local(local, c);
    if (v < best) {
      best = v;
      best_c = c;
    }
  }
  if (best_c < 0) return tour;
  const int lane = lane_of_[s * kConfigs + best_c];
  const int vs = first_node_[s] + lane;
  std::vector<Visit> reversed;
  if (std::popcount(local) > 1) {
    // Closing node (j, l): argmin of D[S][j][l][c] + τ(j l → s c).
    int j = -1, v_j = -1;
    float least = kInfF;
    for (std::uint32_t js = local & ~bit(s); js; js &= js - 1) {
      const int t = std::countr_zero(js);
      const std::size_t b = block(local, t);
      for (int v = first_node_[t]; v < first_node_[t + 1]; ++v) {
        const float d = path_[b + static_cast<std::size_t>(v - first_node_[t]) * lanes + lane];
        const float total = d + tau(v, vs);
        if (total < least) {
          least = total;
          j = t;
          v_j = v;
        }
      }
    }
    std::uint32_t cur = local;
    while (j >= 0) {
      reversed.push_back({global_of_[j], config_of_[v_j], 0.0});
      const std::uint32_t prev = cur & ~bit(j);
      if (prev == bit(s)) break;
      int pi = -1, pv = -1;
      float best_v = kInfF;
      for (std::uint32_t is = prev & ~bit(s); is; is &= is - 1) {
        const int i = std::countr_zero(is);
        const std::size_t b = block(prev, i);
        for (int v = first_node_[i]; v < first_node_[i + 1]; ++v) {
          const float d = path_[b + static_cast<std::size_t>(v - first_node_[i]) * lanes + lane] + tau(v, v_j);
          if (d < best_v) {
            best_v = d;
            pi = i;
            pv = v;
          }
        }
      }
      cur = prev;
      j = pi;
      v_j = pv;
    }
  }
  reversed.push_back({global_of_[s], best_c, 0.0});
  tour.visits.assign(reversed.rbegin(), reversed.rend());
  Schedule sched;
  sched.tours.resize(std::max(problem.n_robots(), robot_ + 1));
  sched.tours[robot_] = tour;
  compute_times(problem, sched);
  return sched.tours[robot_];
}

std::size_t HeldKarp::memory_bytes() const noexcept {
  return path_.capacity() * sizeof(float) + offset_.capacity() * sizeof(std::uint64_t) +
         tour_.capacity() * sizeof(double) + tau_.capacity() * sizeof(float);
}

// ---- Enumeration of closed tours in increasing cycle time ----------------------------------------

namespace {

/// Best-first (A*) enumeration of one robot's closed tours over a task set S, all starting at
/// s = min(S), in both directions and every configuration choice, in increasing cycle time. The
/// completion bound is the Held–Karp value D[(S∖V) ∪ {s, j}][j][l][c]: by the symmetry of τ, the
/// cheapest way back from (j, l) through the unvisited tasks to (s, c) is the reverse of a path that
/// starts at s. Rotations to other start tasks are added by the caller.
class TourStream {
 public:
  TourStream(const Problem& problem, const HeldKarp& hk, int robot, std::uint32_t set)
      : hk_(hk), tables_(problem.robot(robot)), set_(set), start_(std::countr_zero(set)),
        size_(std::popcount(set)) {
    for (std::uint32_t b = set; b; b &= b - 1) dwell_ += problem.dwell(std::countr_zero(b));
    for (int c = 0; c < kConfigs; ++c) {
      if (!tables_.valid[tables_.node(start_, c)]) continue;
      if (size_ == 1) {
        push({dwell_, bit(start_), kNoParent, node(start_, c), static_cast<std::uint8_t>(c), 1}, dwell_);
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
      std::pop_heap(heap_.begin(), heap_.end(), HeapOrder{});
      heap_.pop_back();
      expand(index);
    }
    return heap_.empty() ? kInf : heap_.front().key;
  }

  /// Removes the next tour (peek() must be finite) and writes its visits as task nodes p·8 + k.
  void take(std::vector<std::uint8_t>& visits) {
    const std::uint32_t index = heap_.front().index;
    std::pop_heap(heap_.begin(), heap_.end(), HeapOrder{});
    heap_.pop_back();
    visits.resize(size_);
    int pos = size_;
    for (std::uint32_t i = index; i != kNoParent; i = nodes_[i].parent) visits[--pos] = nodes_[i].node;
  }

  int size() const noexcept { return size_; }
  std::size_t memory_bytes() const noexcept {
    return nodes_.capacity() * sizeof(SearchNode) + heap_.capacity() * sizeof(HeapEntry);
  }

 private:
  static constexpr std::uint32_t kNoParent = 0xFFFFFFFFu;

  struct SearchNode {
    double g;                  ///< move time so far (complete: cycle time, dwell included)
    std::uint32_t visited;     ///< tasks visited, start included
    std::uint32_t parent;
    std::uint8_t node;         ///< current task node p·8 + k
    std::uint8_t start_config;
    std::uint8_t complete;
  };
  struct HeapEntry {
    double key;
    std::uint32_t index;
  };
  /// Min-heap on key; ties by creation order, so the enumeration is deterministic.
  struct HeapOrder {
    bool operator()(const HeapEntry& a, const HeapEntry& b) const noexcept {
      return a.key != b.key ? a.key > b.key : a.index > b.index;
    }
  };

  static std::uint8_t node(int task, int config) noexcept {
    return static_cast<std::uint8_t>(task * kConfigs + config);
  }

  void push(const SearchNode& n, double key) {
    nodes_.push_back(n);
    heap_.push_back({key, static_cast<std::uint32_t>(nodes_.size() - 1)});
    std::push_heap(heap_.begin(), heap_.end(), HeapOrder{});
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
        if (!tables_.valid[to]) continue;
        const double g = cur.g + tables_.tau(from, to);
        if (visited == set_) {
          const double total = g + tables_.tau(to, start_node) + dwell_;
          push({total, visited, index, node(t, m), cur.start_config, 1}, total);
        } else {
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

/// One split of the tasks (robot 0 takes `set0`), with both robots' tour streams. Yields pairs of
/// tours in increasing T = max(t_0, t_1): the tours of both robots are taken in increasing order,
/// each new tour (with all its rotations) pairs with every tour the other robot has given so far.
class SplitStream {
 public:
  SplitStream(const Problem& problem, const HeldKarp& hk0, const HeldKarp& hk1, std::uint32_t set0,
              std::uint32_t set1)
      : set0_(set0), streams_{TourStream(problem, hk0, 0, set0), TourStream(problem, hk1, 1, set1)} {}

  /// Lower bound on T of every pair not yet yielded; +inf when none is left.
  double key() {
    const double n0 = streams_[0].peek(), n1 = streams_[1].peek();
    double k = std::min(n0, n1);
    if (seen_[0].empty()) k = std::max(k, n0);
    if (seen_[1].empty()) k = std::max(k, n1);
    return k;
  }

  /// Takes the next tour of the robot whose next one is sooner; returns that robot, fills
  /// `rotations` with the tour's rotations (task nodes, `size(robot)` each) and the cycle time.
  /// The new pairs are rotations × seen(other robot), all with T = `t`.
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

Schedule make_schedule(const Problem& problem, const std::uint8_t* tour0, int m0,
                       const std::uint8_t* tour1, int m1) {
  Schedule s;
  s.tours.resize(2);
  for (int i = 0; i < m0; ++i) s.tours[0].visits.push_back({tour0[i] / kConfigs, tour0[i] % kConfigs, 0.0});
  for (int i = 0; i < m1; ++i) s.tours[1].visits.push_back({tour1[i] / kConfigs, tour1[i] % kConfigs, 0.0});
  compute_times(problem, s);
  return s;
}

int count_unreachable(const Schedule& s) {
  int u = 0;
  for (const RobotTour& t : s.tours) u += static_cast<int>(t.unreachable_tasks.size());
  return u;
}

/// A complete two-robot schedule: every task exactly once, visited in a valid configuration or
/// listed as unreachable by a robot that cannot reach it.
bool is_complete_schedule(const Problem& problem, const Schedule& s) {
  if (s.tours.size() != 2) return false;
  std::vector<int> seen(problem.n_tasks(), 0);
  for (int b = 0; b < 2; ++b) {
    const RobotTables& t = problem.robot(b);
    for (const Visit& v : s.tours[b].visits) {
      if (v.task < 0 || v.task >= problem.n_tasks() || v.config < 0 || v.config >= kConfigs) return false;
      if (!t.valid[t.node(v.task, v.config)]) return false;
      ++seen[v.task];
    }
    for (int p : s.tours[b].unreachable_tasks) {
      if (p < 0 || p >= problem.n_tasks() || t.reachable(p)) return false;
      ++seen[p];
    }
  }
  return std::all_of(seen.begin(), seen.end(), [](int k) { return k == 1; });
}

struct Split {
  double bound;
  std::uint32_t set0;
};

enum class Mode { Relaxed, Exact };

Result run(const Problem& problem, const Options& options, Mode mode) {
  const auto t0 = Clock::now();
  check_solvable(problem, options.max_memory);
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  const double ct = problem.cell().collision.penalty;
  const int n = problem.n_tasks();
  const std::uint32_t full = bit(n) - 1;

  Result result;
  result.threads = threads;
  const HeldKarp hk0(problem, 0, threads);
  const HeldKarp hk1(problem, 1, threads);
  result.dp_memory_bytes = hk0.memory_bytes() + hk1.memory_bytes();
  result.dp_time_s = seconds_since(t0);
  const auto t_search = Clock::now();

  // Collision counter: the cell's evaluator unless one is given.
  // The relaxed mode counts none.
  std::unique_ptr<BatchEvaluator> evaluator;
  CollisionCount collisions = options.collisions;
  if (mode == Mode::Relaxed) {
    collisions = [](const Schedule&) { return 0; };
  } else if (!collisions) {
    evaluator = std::make_unique<BatchEvaluator>(problem);
    collisions = [ev = evaluator.get()](const Schedule& s) { return ev->evaluate(s).collisions; };
  }
  auto objective = [&](const Schedule& s, int n_coll) {
    return penalised_objective(ct, n_coll + count_unreachable(s), s.cycle_time());
  };

  // Splits ordered by their bound max(f_0(S), f_1(S̄)); T_drop bounds schedules that assign a task
  // to a robot that cannot reach it (only possible when some task is reachable by one robot only).
  std::vector<Split> splits;
  const bool all_shared = (hk0.reachable_mask() & hk1.reachable_mask()) == full;
  double t_drop = kInf;
  for (std::uint32_t s0 = 1; s0 < full; ++s0) {
    const std::uint32_t s1 = full ^ s0;
    const double bound = std::max(hk0.tour_time(s0), hk1.tour_time(s1));
    if (bound < kInf) splits.push_back({lower(bound), s0});
    if (!all_shared) {
      const double drop = std::max(hk0.tour_time(s0 & hk0.reachable_mask()),
                                   hk1.tour_time(s1 & hk1.reachable_mask()));
      t_drop = std::min(t_drop, lower(drop));
    }
  }
  std::sort(splits.begin(), splits.end(), [](const Split& a, const Split& b) {
    return a.bound != b.bound ? a.bound < b.bound : a.set0 < b.set0;
  });
  const double penalised_bound = std::exp(ct) * t_drop;

  // Incumbents: schedules known before the search.
  Schedule best;
  double best_e = kInf;
  int best_coll = 0;
  if (mode == Mode::Exact) {
    std::vector<Schedule> incumbents = options.incumbents;
    if (options.use_two_phase_incumbent) incumbents.push_back(two_phase::schedule(problem));
    for (Schedule& s : incumbents) {
      if (!is_complete_schedule(problem, s)) continue;
      compute_times(problem, s);
      const int c = collisions(s);
      const double e = objective(s, c);
      if (e < best_e) {
        best_e = e;
        best = s;
        best_coll = c;
      }
    }
  }

  // Open splits, a min-heap on their key.
  struct Open {
    double key;
    std::size_t index;
  };
  auto open_order = [](const Open& a, const Open& b) {
    return a.key != b.key ? a.key > b.key : a.index > b.index;
  };
  std::vector<std::unique_ptr<SplitStream>> streams;
  std::vector<Open> open;
  std::size_t next_split = 0;
  const std::size_t search_memory_limit =
      options.max_memory > result.dp_memory_bytes ? options.max_memory - result.dp_memory_bytes : 0;
  std::size_t search_memory = 0;

  bool have_relaxed = false;
  double lower_bound = 0.0;
  std::vector<std::uint8_t> rotations;
  std::vector<Schedule> batch;
  std::vector<int> batch_collisions;
  tbb::task_arena arena(threads);

  while (true) {
    const double closed_key = next_split < splits.size() ? splits[next_split].bound : kInf;
    const double open_key = open.empty() ? kInf : open.front().key;
    if (closed_key <= open_key && closed_key < kInf) {
      const Split& sp = splits[next_split];
      streams.push_back(std::make_unique<SplitStream>(problem, hk0, hk1, sp.set0, full ^ sp.set0));
      const double key = streams.back()->key();
      search_memory += streams.back()->memory_bytes();
      if (key < kInf) {
        open.push_back({key, streams.size() - 1});
        std::push_heap(open.begin(), open.end(), open_order);
      } else {
        streams.back().reset();
      }
      ++next_split;
      ++result.partitions_opened;
      continue;
    }
    lower_bound = std::min(closed_key, open_key);
    if (lower_bound == kInf) {
      result.stop = StopReason::Exhausted;
      break;
    }
    if (have_relaxed && best_e <= lower_bound * (1 + kObjectiveTolerance)) {
      result.stop = StopReason::Optimal;
      break;
    }
    if (have_relaxed && options.budget_s > 0 && seconds_since(t0) > options.budget_s) {
      result.stop = StopReason::Budget;
      break;
    }
    if (have_relaxed && search_memory > search_memory_limit) {
      result.stop = StopReason::Memory;
      break;
    }

    std::pop_heap(open.begin(), open.end(), open_order);
    const std::size_t index = open.back().index;
    open.pop_back();
    SplitStream& split = *streams[index];
    const std::size_t bytes_before = split.memory_bytes();
    double t = 0.0;
    const int b = split.advance(rotations, t);
    ++result.tours_enumerated;
    const int m_new = split.size(b), m_old = split.size(1 - b);
    const std::vector<std::uint8_t>& others = split.seen(1 - b);
    const std::size_t n_new = rotations.size() / m_new;
    const std::size_t n_old = others.size() / m_old;
    const std::size_t n_pairs = n_new * n_old;

    bool found = false, out_of_time = false;
    for (std::size_t first = 0; first < n_pairs && !found; first += kPairBatch) {
      // A step can pair one tour with many; the budget is checked between batches. Stopping here
      // keeps the bound: every pair with T below this step's t was checked before it.
      if (have_relaxed && options.budget_s > 0 && seconds_since(t0) > options.budget_s) {
        out_of_time = true;
        break;
      }
      const std::size_t count = std::min(kPairBatch, n_pairs - first);
      batch.resize(count);
      batch_collisions.assign(count, 0);
      auto build = [&](std::size_t k) {
        const std::size_t pair = first + k;
        const std::uint8_t* mine = &rotations[(pair / n_old) * m_new];
        const std::uint8_t* theirs = &others[(pair % n_old) * m_old];
        batch[k] = b == 0 ? make_schedule(problem, mine, m_new, theirs, m_old)
                          : make_schedule(problem, theirs, m_old, mine, m_new);
      };
      if (mode == Mode::Relaxed) {
        build(0);
        batch.resize(1);
      } else {
        arena.execute([&] {
          parallel_for_index(std::size_t{0}, count, [&](std::size_t k) {
            build(k);
            batch_collisions[k] = collisions(batch[k]);
          });
        });
      }
      for (std::size_t k = 0; k < batch.size(); ++k) {
        ++result.schedules_checked;
        if (!have_relaxed) {
          have_relaxed = true;
          result.relaxed_schedule = batch[k];
          result.relaxed_optimum = batch[k].cycle_time();
        }
        const double e = objective(batch[k], batch_collisions[k]);
        if (e < best_e * (1 - kObjectiveTolerance)) {
          best_e = e;
          best = batch[k];
          best_coll = batch_collisions[k];
        }
        if (batch_collisions[k] == 0) {
          found = true;
          break;
        }
      }
    }
    split.keep(b, rotations);
    const double key = split.key();
    search_memory += split.memory_bytes() - bytes_before;  // capacities only grow
    result.search_memory_bytes = std::max(result.search_memory_bytes, search_memory);
    if (out_of_time) {
      result.stop = StopReason::Budget;
      break;
    }
    if (found) {
      // Every unchecked pair has T ≥ t, and this one is collision-free with T = t.
      lower_bound = std::min(t, best.cycle_time());
      result.stop = StopReason::Optimal;
      break;
    }
    if (key < kInf) {
      open.push_back({key, index});
      std::push_heap(open.begin(), open.end(), open_order);
    } else {
      search_memory -= split.memory_bytes();
      streams[index].reset();
    }
  }
  result.search_memory_bytes = std::max(result.search_memory_bytes, search_memory);

  if (!have_relaxed) {
    // No split lets both robots take only tasks they reach (check_solvable excludes this for
    // two robots that reach something, so only a cell with one-task robots ends here).
    result.relaxed_optimum = kInf;
  }
  if (best_e == kInf) best = result.relaxed_schedule;
  result.schedule = best;
  result.evaluation = BatchEvaluator(problem, false).evaluate(best);
  result.evaluation.collisions = best_e == kInf ? collisions(best) : best_coll;
  result.evaluation.objective = penalised_objective(
      ct, result.evaluation.collisions + result.evaluation.unreachable, result.evaluation.cycle_time);
  result.lower_bound = lower_bound;
  // Unchecked schedules have T ≥ lower_bound (so E ≥ lower_bound) or assign an unreachable task
  // (E ≥ e^ct·T_drop); checked ones have E ≥ the written one's.
  result.objective_lower_bound =
      std::min({lower_bound, result.evaluation.objective, penalised_bound});
  const bool search_complete =
      result.stop == StopReason::Optimal || result.stop == StopReason::Exhausted;
  result.certified = search_complete &&
                     result.evaluation.objective <= penalised_bound * (1 + kObjectiveTolerance);
  result.search_time_s = seconds_since(t_search);
  return result;
}

}  // namespace

Result relaxed_optimum(const Problem& problem, const Options& options) {
  Options o = options;
  o.incumbents.clear();
  o.use_two_phase_incumbent = false;
  Result r = run(problem, o, Mode::Relaxed);
  // The relaxed schedule with its real collision count: when it has none it is the exact optimum.
  CollisionCount collisions = options.collisions;
  std::unique_ptr<BatchEvaluator> evaluator;
  if (!collisions) {
    evaluator = std::make_unique<BatchEvaluator>(problem);
    collisions = [ev = evaluator.get()](const Schedule& s) { return ev->evaluate(s).collisions; };
  }
  r.schedule = r.relaxed_schedule;
  r.evaluation = BatchEvaluator(problem, false).evaluate(r.schedule);
  r.evaluation.collisions = collisions(r.schedule);
  r.evaluation.objective =
      penalised_objective(problem.cell().collision.penalty,
                          r.evaluation.collisions + r.evaluation.unreachable, r.evaluation.cycle_time);
  r.lower_bound = r.relaxed_optimum;
  r.certified = r.evaluation.collisions == 0 && r.stop == StopReason::Optimal &&
                r.evaluation.objective <= r.objective_lower_bound * (1 + kObjectiveTolerance);
  return r;
}

Result solve(const Problem& problem, const Options& options) {
  return run(problem, options, Mode::Exact);
}

}  // namespace cellsched::exact
