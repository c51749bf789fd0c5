// The Held–Karp tables of one robot (MODEL.md §7): D[S][j][l][c] by the recurrence over sets in
// increasing size, f(S) from them, and one optimal tour read back out of D.
//
// D[S][j][l][c] is the least move time of a path that starts at task min(S) in configuration c,
// visits every task of S once and ends at task j in configuration l (single precision); f(S) is
// the least closed-tour cycle time over S, dwell included. Only tasks the robot can reach and
// their valid configurations take part, so a set S with start s holds Σ_{j ∈ S∖s} |V(j)|·|V(s)|
// values; the public interface takes global task masks.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include "cellsched/collision.hpp"
#include "cellsched/collision_obstacles.hpp"
#include "cellsched/parallel.hpp"
#include "cellsched/solvers/exact.hpp"
#include "exact_detail.hpp"

namespace cellsched::exact {

using detail::bit;
using detail::kInf;
using detail::kInfF;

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

/// The 2^n local sets ordered by size, and where each size starts in that order ([n + 1]: 2^n),
/// so that each layer of the recurrence only reads the one below.
struct SetsBySize {
  std::vector<std::uint32_t> sets;
  std::vector<std::size_t> layer_start;
};

SetsBySize sets_by_size(int n) {
  const std::uint32_t n_sets = bit(n);
  SetsBySize out{std::vector<std::uint32_t>(n_sets), std::vector<std::size_t>(n + 2, 0)};
  std::vector<std::size_t>& layer_start = out.layer_start;
  for (std::uint32_t set = 0; set < n_sets; ++set) ++layer_start[std::popcount(set) + 1];
  for (int k = 1; k <= n + 1; ++k) layer_start[k] += layer_start[k - 1];
  std::vector<std::size_t> fill(layer_start.begin(), layer_start.end() - 1);
  for (std::uint32_t set = 0; set < n_sets; ++set) out.sets[fill[std::popcount(set)]++] = set;
  return out;
}

}  // namespace

HeldKarp::HeldKarp(const Problem& problem, int robot, int threads) : robot_(robot) {
  std::vector<int> tasks;
  for (int p = 0; p < problem.n_tasks(); ++p)
    if (problem.robot(robot).reachable(p)) tasks.push_back(p);
  index_tasks(problem, tasks);
  for (const int p : global_of_) reachable_ |= bit(p);
  tbb::task_arena arena(threads > 0 ? threads : tbb::info::default_concurrency());
  arena.execute([&] { exclude_obstacle_moves(problem); });
  fill_move_times(problem.robot(robot));
  allocate_tables();
  arena.execute([&] {
    run_recurrence();
    fill_tour_times();
  });
}

HeldKarp::HeldKarp(const Problem& problem, int robot, std::span<const int> tasks)
    : robot_(robot) {
  index_tasks(problem, tasks);
  n_task_nodes_ = problem.n_tasks() * kConfigs;
  fill_move_times(problem.robot(robot));
  allocate_tables();
  run_recurrence(false);
}

void HeldKarp::index_tasks(const Problem& problem, std::span<const int> tasks) {
  const RobotTables& t = problem.robot(robot_);
  local_of_.assign(problem.n_tasks(), -1);
  for (const int p : tasks) {
    local_of_[p] = static_cast<int>(global_of_.size());
    global_of_.push_back(p);
  }
  const int n = n_local_ = static_cast<int>(global_of_.size());
  lane_of_.assign(static_cast<std::size_t>(n) * kConfigs, -1);
  for (int p = 0; p < n; ++p) {
    first_node_.push_back(static_cast<int>(config_of_.size()));
    for (int k = 0; k < kConfigs; ++k) {
      if (!t.valid[t.node(global_of_[p], k)]) continue;
      lane_of_[p * kConfigs + k] =
          static_cast<std::int16_t>(config_of_.size() - first_node_.back());
      config_of_.push_back(static_cast<std::uint8_t>(k));
    }
    dwell_.push_back(problem.dwell(global_of_[p]));
  }
  first_node_.push_back(static_cast<int>(config_of_.size()));
}

void HeldKarp::exclude_obstacle_moves(const Problem& problem) {
  const Cell& cell = problem.cell();
  n_task_nodes_ = problem.n_tasks() * kConfigs;
  if (!cell.collision.enabled || cell.environment.empty()) return;
  const RobotTables& t = problem.robot(robot_);
  const CollisionChecker collisions(problem);
  const ObstacleChecker obstacles(problem, collisions);
  const int nodes = n_task_nodes_;
  std::vector<std::uint8_t> touches(static_cast<std::size_t>(nodes) * nodes, 0);
  const auto usable = [&](int u) { return t.reachable(u / kConfigs) && t.valid[u]; };
  parallel_for_index(0, nodes, [&](int u) {
    if (!usable(u)) return;
    for (int v = 0; v < nodes; ++v)
      if (v / kConfigs != u / kConfigs && usable(v))
        touches[static_cast<std::size_t>(u) * nodes + v] =
            obstacles.interval_count(robot_, u, v) > 0;
  });
  // Both ways, so the tables stay symmetric (the tour search's completion bound runs paths
  // backwards) and every excluded move really touches.
  bool any = false;
  for (int u = 0; u < nodes; ++u)
    for (int v = 0; v < nodes; ++v) {
      const std::size_t uv = static_cast<std::size_t>(u) * nodes + v;
      const std::size_t vu = static_cast<std::size_t>(v) * nodes + u;
      if (!touches[uv] || !touches[vu]) continue;
      const double cycle =
          t.tau(u, v) + t.tau(v, u) + problem.dwell(u / kConfigs) + problem.dwell(v / kConfigs);
      excluded_floor_ = std::min(excluded_floor_, cycle);
      any = true;
    }
  if (!any) return;
  excluded_.assign(touches.size(), 0);
  for (int u = 0; u < nodes; ++u)
    for (int v = 0; v < nodes; ++v)
      excluded_[static_cast<std::size_t>(u) * nodes + v] =
          touches[static_cast<std::size_t>(u) * nodes + v] &&
          touches[static_cast<std::size_t>(v) * nodes + u];
}

void HeldKarp::fill_move_times(const RobotTables& t) {
  const int nodes = first_node_.back();
  auto global_node = [&](int v) {
    const int p = static_cast<int>(std::upper_bound(first_node_.begin(), first_node_.end(), v) -
                                   first_node_.begin()) -
                  1;
    return t.node(global_of_[p], config_of_[v]);
  };
  tau_.assign(static_cast<std::size_t>(nodes) * nodes, kInfF);
  for (int a = 0; a < nodes; ++a)
    for (int b = 0; b < nodes; ++b) {
      const int u = global_node(a), v = global_node(b);
      tau_[static_cast<std::size_t>(a) * nodes + b] =
          excluded(u, v) ? kInfF : static_cast<float>(t.tau(u, v));
    }
}

void HeldKarp::allocate_tables() {
  const std::uint32_t n_sets = bit(n_local_);
  offset_.assign(n_sets, 0);
  std::uint64_t next = 0;
  for (std::uint32_t set = 1; set < n_sets; ++set) {
    offset_[set] = next;
    const int s = std::countr_zero(set);
    std::uint64_t rows = 0;
    for (std::uint32_t js = set & ~bit(s); js; js &= js - 1)
      rows += n_configs(std::countr_zero(js));
    next += rows * n_configs(s);
  }
  path_.assign(next, kInfF);
  tour_.assign(n_sets, kInf);
}

void HeldKarp::run_recurrence(bool parallel) {
  const int n = n_local_;
  const SetsBySize order = sets_by_size(n);
  const std::vector<std::uint32_t>& by_size = order.sets;
  const Recurrence recurrence{first_node_.data(), tau_.data(), first_node_.back(), offset_.data(),
                              path_.data()};
  if (!parallel) {
    for (std::size_t i = order.layer_start[2]; i < order.layer_start[n + 1]; ++i)
      recurrence(by_size[i], n_configs(std::countr_zero(by_size[i])));
    return;
  }
  for (int k = 2; k <= n; ++k) {
    parallel_for_range(
        tbb::blocked_range<std::size_t>(order.layer_start[k], order.layer_start[k + 1], 64),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const std::uint32_t set = by_size[i];
            recurrence(set, n_configs(std::countr_zero(set)));
          }
        });
  }
}

void HeldKarp::fill_tour_times() {
  parallel_for_range(tbb::blocked_range<std::uint32_t>(0, bit(n_local_), 256),
                     [&](const tbb::blocked_range<std::uint32_t>& r) {
                       for (std::uint32_t set = r.begin(); set != r.end(); ++set)
                         tour_[set] = tour_local(set);
                     });
}

double HeldKarp::tour_local(std::uint32_t set) const noexcept {
  double dwell = 0.0;
  for (std::uint32_t b = set; b; b &= b - 1) dwell += dwell_[std::countr_zero(b)];
  if (set == 0) return 0.0;
  if (std::popcount(set) == 1) return dwell;
  double best = kInf;
  const int s = std::countr_zero(set);
  for (int c = 0; c < kConfigs; ++c)
    if (lane_of_[s * kConfigs + c] >= 0) best = std::min(best, closed_local(set, c));
  return best + dwell;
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

// ---- One optimal tour out of the tables ---------------------------------------------------------

int HeldKarp::least_start_config(std::uint32_t local) const noexcept {
  int best_c = -1;
  double best = kInf;
  for (int c = 0; c < kConfigs; ++c) {
    const double v = closed_local(local, c);
    if (v < best) {
      best = v;
      best_c = c;
    }
  }
  return best_c;
}

std::pair<int, int> HeldKarp::best_predecessor(std::uint32_t local, int lane,
                                               int to) const noexcept {
  const int s = std::countr_zero(local);
  const int lanes = n_configs(s);
  int j = -1, v_j = -1;
  float least = kInfF;
  for (std::uint32_t js = local & ~bit(s); js; js &= js - 1) {
    const int t = std::countr_zero(js);
    const std::size_t b = block(local, t);
    for (int v = first_node_[t]; v < first_node_[t + 1]; ++v) {
      const float d = path_[b + static_cast<std::size_t>(v - first_node_[t]) * lanes + lane];
      const float total = d + move_time(v, to);
      if (total < least) {
        least = total;
        j = t;
        v_j = v;
      }
    }
  }
  return {j, v_j};
}

void HeldKarp::trace_back(std::uint32_t local, int lane, int j, int v_j,
                          std::vector<Visit>& reversed) const {
  const int s = std::countr_zero(local);
  std::uint32_t cur = local;
  while (j >= 0) {
    reversed.push_back({global_of_[j], config_of_[v_j], 0.0});
    const std::uint32_t prev = cur & ~bit(j);
    if (prev == bit(s)) break;
    cur = prev;
    std::tie(j, v_j) = best_predecessor(prev, lane, v_j);
  }
}

RobotTour HeldKarp::optimal_tour(const Problem& problem, std::uint32_t set) const {
  if (set == 0 || (set & ~reachable_)) return {};
  return local_tour(problem, to_local(set));
}

RobotTour HeldKarp::tour(const Problem& problem) const {
  if (n_local_ == 0) return {};
  return local_tour(problem, bit(n_local_) - 1);
}

RobotTour HeldKarp::local_tour(const Problem& problem, std::uint32_t local) const {
  RobotTour tour;
  const int s = std::countr_zero(local);
  const int best_c = least_start_config(local);  // as tour_time chose it (first least)
  if (best_c < 0) return tour;
  const int lane = lane_of_[s * kConfigs + best_c];
  std::vector<Visit> reversed;
  if (std::popcount(local) > 1) {
    // Closing node (j, l): argmin of D[S][j][l][c] + τ(j l → s c).
    const auto [j, v_j] = best_predecessor(local, lane, first_node_[s] + lane);
    trace_back(local, lane, j, v_j, reversed);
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
         tour_.capacity() * sizeof(double) + tau_.capacity() * sizeof(float) + excluded_.capacity();
}

}  // namespace cellsched::exact
