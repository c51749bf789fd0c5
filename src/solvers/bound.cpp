// The cycle-time lower bound of MODEL.md §7 (include/cellsched/solvers/bound.hpp).
#include "cellsched/solvers/bound.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include "cellsched/config_choice.hpp"

namespace cellsched::bound {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Multiplicative-weights steps per case of robots left out.
constexpr int kIterations = 200;
/// Subgradient steps on the node penalties π: on the split's Lagrangian, on each robot's weights.
constexpr int kJointIterations = 600;
constexpr int kEachRobotIterations = 300;
/// Steps without a better value before the step length halves.
constexpr int kPatience = 20;
/// The Polyak steps aim this far (relatively) above the best value so far.
constexpr double kTargetGap = 0.05;
/// The step-length factor below which the steps stop.
constexpr double kLeastTheta = 1e-3;
/// Above this many tasks the steps look only at each node's kCandidates nearest tasks (the
/// weights that count are recomputed over every task).
constexpr int kAllNeighbours = 40;
constexpr int kCandidates = 16;
/// Cases whose split penalties are tuned, the least first.
constexpr int kSplitRounds = 8;

/// Candidate neighbour tasks of one robot's nodes: [node·k + i], nearest first, −1 padding;
/// k = 0 means every task (the exact weights).
struct Candidates {
  int k = 0;
  std::vector<int> task;
};

/// The k tasks nearest to each valid node (p, c) of robot t by min over V(q) of τ.
Candidates nearest_tasks(const RobotTables& t, int k) {
  const int n = t.n_tasks;
  Candidates cand{k, std::vector<int>(static_cast<std::size_t>(n) * kConfigs * k, -1)};
  std::vector<std::pair<double, int>> row;
  for (int u = 0; u < n * kConfigs; ++u) {
    if (!t.valid[u]) continue;
    row.clear();
    for (int q = 0; q < n; ++q) {
      double v = kInf;
      for (int c = 0; q != u / kConfigs && c < kConfigs; ++c)
        if (t.valid[t.node(q, c)]) v = std::min(v, t.tau(u, t.node(q, c)));
      if (std::isfinite(v)) row.emplace_back(v, q);
    }
    const auto kept = std::min<std::size_t>(static_cast<std::size_t>(k), row.size());
    std::partial_sort(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(kept), row.end());
    for (std::size_t i = 0; i < kept; ++i)
      cand.task[static_cast<std::size_t>(u) * k + i] = row[i].second;
  }
  return cand;
}

/// One task's weight under node penalties π: min over c of dwell + ½(two least over distinct
/// tasks q of min over V(q) of τ((p, c), (q, c′)) + π(q, c′)) − π(p, c), with its choices.
struct Choice {
  double w = kInf;
  double size = 0;                         ///< the sum of its terms' magnitudes (round-off)
  int node = -1, first = -1, second = -1;  ///< (p, c) and the two neighbour nodes taken
};

Choice task_choice(const RobotTables& t, double dwell, const std::vector<double>& pi,
                   const Candidates& cand, int p) {
  const int n = t.n_tasks, k = cand.k > 0 ? cand.k : n;
  Choice best;
  for (int c = 0; c < kConfigs; ++c) {
    const int u = t.node(p, c);
    if (!t.valid[u]) continue;
    double m1 = kInf, m2 = kInf;
    int a1 = -1, a2 = -1;
    for (int i = 0; i < k; ++i) {
      const int q = cand.k > 0 ? cand.task[static_cast<std::size_t>(u) * k + i] : i;
      if (q < 0) break;
      if (q == p) continue;
      double v = kInf;
      int a = -1;
      for (int c2 = 0; c2 < kConfigs; ++c2) {
        const int x = t.node(q, c2);
        if (t.valid[x] && t.tau(u, x) + pi[x] < v) v = t.tau(u, x) + pi[x], a = x;
      }
      if (v < m1) {
        m2 = m1, a2 = a1, m1 = v, a1 = a;
      } else if (v < m2) {
        m2 = v, a2 = a;
      }
    }
    const double w = dwell + 0.5 * (m1 + m2) - pi[u];
    if (!(w < best.w)) continue;
    const auto size = [&](int x) { return t.tau(u, x) + std::abs(pi[x]); };
    best = {w, dwell + 0.5 * (size(a1) + size(a2)) + std::abs(pi[u]), u, a1, a2};
  }
  return best;
}

/// One robot's weights under π (+inf where it cannot reach p or reaches fewer than 3 tasks).
std::vector<Choice> robot_choices(const Problem& problem, int b, const std::vector<double>& pi,
                                  const Candidates& cand) {
  const RobotTables& t = problem.robot(b);
  const int n = t.n_tasks;
  std::vector<Choice> out(n);
  int reached = 0;
  for (int p = 0; p < n; ++p) reached += t.reachable(p) ? 1 : 0;
  for (int p = 0; reached >= 3 && p < n; ++p)
    if (t.reachable(p)) out[p] = task_choice(t, problem.dwell(p), pi, cand, p);
  return out;
}

/// The Lagrangian term of one case: tasks of the robots outside `left_out` priced at
/// min_β λ_β w_pβ, the 2·|left_out| dearest dropped; loads[β] gets each robot's priced weight.
double lagrangian(const std::vector<double>& w, int n, int m, std::uint32_t left_out,
                  const std::vector<double>& lambda, std::vector<double>& loads) {
  const int dropped = 2 * std::popcount(left_out);
  std::vector<std::pair<double, int>> price(n);  // (price, robot)
  for (int p = 0; p < n; ++p) {
    price[p] = {kInf, -1};
    for (int b = 0; b < m; ++b) {
      if (left_out >> b & 1U) continue;
      const double v = lambda[b] * w[static_cast<std::size_t>(b) * n + p];
      if (v < price[p].first) price[p] = {v, b};
    }
  }
  std::sort(price.begin(), price.end());
  const int kept = std::max(0, n - dropped);
  if (kept > 0 && !std::isfinite(price[kept - 1].first)) return kInf;  // infeasible case
  std::fill(loads.begin(), loads.end(), 0.0);
  double sum = 0;
  // The K robots' tasks are at most the `dropped` dearest; a dropped price below 0 stays in the
  // sum (penalties may make a price negative, and leaving it out would raise the sum).
  for (int i = 0; i < n && (i < kept || price[i].first < 0); ++i) {
    sum += price[i].first;
    const int b = price[i].second;
    loads[b] += price[i].first / lambda[b];
  }
  return sum;
}

/// max over λ (multiplicative weights on the loads) of one case, stopping once above `cap`.
double case_bound(const std::vector<double>& w, int n, int m, std::uint32_t left_out, double cap,
                  std::vector<double>& best_lambda) {
  std::vector<double> lambda(m, 0.0), loads(m, 0.0);
  const int active = m - std::popcount(left_out);
  for (int b = 0; b < m; ++b)
    if (!(left_out >> b & 1U)) lambda[b] = 1.0 / active;
  double best = -kInf, eta = 0.5;
  for (int it = 0; it < (active > 1 ? kIterations : 1); ++it, eta *= 0.98) {
    const double g = lagrangian(w, n, m, left_out, lambda, loads);
    if (g > best) {
      best = g;
      best_lambda = lambda;
    }
    if (best >= cap) break;
    double mean = 0;
    for (int b = 0; b < m; ++b) mean += lambda[b] > 0 ? loads[b] / active : 0.0;
    if (!(mean > 0)) break;
    double norm = 0;
    for (int b = 0; b < m; ++b) {
      if (lambda[b] <= 0) continue;
      lambda[b] *= std::exp(eta * (loads[b] / mean - 1.0));
      norm += lambda[b];
    }
    for (double& l : lambda) l /= norm;
  }
  return best;
}

using Penalties = std::vector<std::vector<double>>;  ///< π[robot][node]

/// Σ_p min_β λ_β w_βp over the robots not left out (each_robot: Σ_p Σ_β λ_β w_βp, every
/// robot with every task it reaches); loads[β] gets the weights priced at β and grad[β] the
/// subgradient in π_β: ½ at each neighbour node taken, −1 at each task's own.
double priced_split(const std::vector<std::vector<Choice>>& choices, Penalty mode,
                    std::uint32_t left_out, const std::vector<double>& lambda, Penalties& grad,
                    std::vector<double>& loads) {
  const int m = static_cast<int>(choices.size()), n = static_cast<int>(choices[0].size());
  for (std::vector<double>& g : grad) std::fill(g.begin(), g.end(), 0.0);
  std::fill(loads.begin(), loads.end(), 0.0);
  double sum = 0;
  const auto price = [&](const Choice& c, int b) {
    sum += lambda[b] * c.w;
    loads[b] += c.w;
    grad[b][c.first] += 0.5;
    grad[b][c.second] += 0.5;
    grad[b][c.node] -= 1.0;
  };
  std::vector<std::pair<double, int>> picks;  // (price, p·M + robot) of the split
  for (int p = 0; p < n; ++p) {
    int best = -1;
    for (int b = 0; b < m; ++b) {
      if (!std::isfinite(choices[b][p].w) || (left_out >> b & 1U)) continue;
      if (mode == Penalty::each_robot) price(choices[b][p], b);
      if (best < 0 || lambda[b] * choices[b][p].w < lambda[best] * choices[best][p].w) best = b;
    }
    if (best >= 0) picks.emplace_back(lambda[best] * choices[best][p].w, p * m + best);
  }  // a task no robot of three or more tasks reaches is left to the cases of §7
  if (mode != Penalty::split) return sum;
  const auto kept = static_cast<std::ptrdiff_t>(
      std::max<std::size_t>(picks.size(), 2 * std::popcount(left_out)) -
      2 * std::popcount(left_out));  // the case's 2|K| dearest tasks are dropped
  std::nth_element(picks.begin(), picks.begin() + kept, picks.end());
  for (auto it = picks.begin(); it != picks.begin() + kept; ++it)
    price(choices[it->second % m][it->second / m], it->second % m);
  return sum;
}

/// One multiplicative-weights step of λ on the robots' loads (those with a load only).
void reweigh(std::vector<double>& lambda, const std::vector<double>& loads, double eta) {
  double mean = 0, norm = 0;
  for (double l : loads) mean += l / static_cast<double>(loads.size());
  if (!(mean > 0)) return;
  for (std::size_t b = 0; b < lambda.size(); ++b)
    norm += lambda[b] *= std::exp(eta * (loads[b] / mean - 1.0));
  for (double& l : lambda) l /= norm;
}

/// Node penalties π by subgradient (Polyak) steps on the split's Lagrangian of one case of robots
/// left out, jointly with λ, from `pi` (each_robot: on each robot's weights of every task it
/// reaches, λ fixed): π_β(q, c) rises where the tasks priced at β take (q, c) as a neighbour more
/// often than twice the times a task of β sits at (q, c). Any π is valid (MODEL.md §7).
Penalties node_penalties(const Problem& problem, Penalty mode, std::uint32_t left_out,
                         Penalties pi) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  std::vector<Candidates> cand(m);
  for (int b = 0; b < m && n > kAllNeighbours; ++b)
    cand[b] = nearest_tasks(problem.robot(b), kCandidates);
  Penalties best_pi = pi, grad = pi;
  std::vector<std::vector<Choice>> choices(m);
  std::vector<double> lambda(m, 0.0), loads(m, 0.0);
  for (int b = 0; b < m; ++b)
    if (!(left_out >> b & 1U)) lambda[b] = 1.0 / (m - std::popcount(left_out));
  double best = -kInf, theta = 1.0, eta = 0.5;
  const int iterations = mode == Penalty::split ? kJointIterations : kEachRobotIterations;
  for (int it = 0, stale = 0; it < iterations; ++it, eta *= 0.99) {
    for (int b = 0; b < m; ++b) choices[b] = robot_choices(problem, b, pi[b], cand[b]);
    const double value = priced_split(choices, mode, left_out, lambda, grad, loads);
    if (value > best) {
      best = value, best_pi = pi, stale = 0;
    } else if (++stale >= kPatience) {
      theta *= 0.5, stale = 0;
      if (theta < kLeastTheta) break;  // the steps no longer move the value
    }
    double norm = 0;
    for (int b = 0; b < m; ++b)
      for (double g : grad[b]) norm += lambda[b] * lambda[b] * g * g;
    if (!(norm > 0) || !(best > 0)) break;  // a set of tours: no step raises it
    const double step = theta * ((1.0 + kTargetGap) * best - value) / norm;
    for (int b = 0; b < m; ++b)
      for (std::size_t x = 0; x < pi[b].size(); ++x) pi[b][x] += step * lambda[b] * grad[b][x];
    if (mode == Penalty::split) reweigh(lambda, loads, eta);
  }
  return best_pi;
}

/// One weight table (the weights under π, over every task) with the bound on its round-off.
struct Table {
  std::vector<double> w;
  double round_off = 0;
  Penalties pi;
};

Table weights_under(const Problem& problem, Penalties pi) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  Table t{std::vector<double>(static_cast<std::size_t>(m) * n, kInf), 0.0, std::move(pi)};
  std::vector<double> size(n, 0.0);
  for (int b = 0; b < m; ++b) {
    const std::vector<Choice> choices = robot_choices(problem, b, t.pi[b], Candidates{});
    for (int p = 0; p < n; ++p) {
      t.w[static_cast<std::size_t>(b) * n + p] = choices[p].w;
      if (std::isfinite(choices[p].w)) size[p] = std::max(size[p], choices[p].size);
    }
  }
  // Each weight is a few roundings of terms of at most size[p]; a case sums at most N of them
  // times λ ≤ 1, so its error is below (N + 8)·u·Σ size (MODEL.md §7).
  constexpr double kUnitRoundOff = std::numeric_limits<double>::epsilon() / 2;
  t.round_off = (n + 8) * kUnitRoundOff * std::accumulate(size.begin(), size.end(), 0.0);
  return t;
}

Penalties no_penalties(const Problem& problem) {
  return Penalties(problem.n_robots(),
                   std::vector<double>(static_cast<std::size_t>(problem.n_tasks()) * kConfigs));
}

}  // namespace

std::vector<double> task_weights(const Problem& problem, Penalty mode, double* round_off,
                                 std::uint32_t left_out) {
  Table t = weights_under(problem, mode == Penalty::none ? no_penalties(problem)
                                                         : node_penalties(problem, mode, left_out,
                                                                          no_penalties(problem)));
  if (round_off != nullptr) *round_off = t.round_off;
  return std::move(t.w);
}

/// min over the cases of robots left out of max_λ L for one weight table (before the slack).
double split_bound(const std::vector<double>& w, int n, int m, std::vector<double>& lambda) {
  double least = n <= 2 * m ? 0.0 : kInf;  // every robot may take at most two tasks
  for (std::uint32_t left_out = 0; left_out < (1U << m) - 1; ++left_out) {
    std::vector<double> case_lambda;
    const double g = case_bound(w, n, m, left_out, least, case_lambda);
    if (g < least) {
      least = g;
      lambda = case_lambda;
    }
  }
  return std::isfinite(least) ? least : 0.0;  // finite: the case of T*'s split is feasible
}

namespace {

/// max over λ of one case's L from one table, less its round-off (stops once above `cap`).
double safe_case(const Table& t, int n, int m, std::uint32_t left_out, double cap,
                 std::vector<double>& lambda) {
  const double g = case_bound(t.w, n, m, left_out, cap, lambda);
  return std::isfinite(g) ? g - std::max(kSlack * std::abs(g), t.round_off) : g;
}

/// Each case's value (§7: π may differ between cases): the larger of the tables without and
/// with each robot's penalties, then the split's penalties for the least cases, a few rounds.
std::vector<double> case_values(const Problem& problem, std::vector<std::vector<double>>& lambdas) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  const std::uint32_t cases = (1U << m) - 1;
  const Table plain = weights_under(problem, no_penalties(problem));
  const Table each =
      weights_under(problem, node_penalties(problem, Penalty::each_robot, 0, plain.pi));
  std::vector<double> value(cases, kInf);
  lambdas.assign(cases, {});
  double least = kInf;
  for (std::uint32_t k = 0; k < cases; ++k) {
    value[k] = safe_case(plain, n, m, k, least, lambdas[k]);
    std::vector<double> lambda;
    if (value[k] < least)
      if (const double v = safe_case(each, n, m, k, least, lambda); v > value[k])
        value[k] = v, lambdas[k] = lambda;
    least = std::min(least, value[k]);
  }
  std::vector<std::uint8_t> tuned(cases, 0);
  for (int round = 0; round < kSplitRounds; ++round) {
    const auto k =
        static_cast<std::uint32_t>(std::min_element(value.begin(), value.end()) - value.begin());
    if (tuned[k] || !std::isfinite(value[k])) break;
    tuned[k] = 1;
    // Start: with no robot left out from π = 0, else from each robot's π (the better on the cells
    // of tests/test_bound.cpp and configs/; any start is valid).
    const Penalties& start = k == 0 ? plain.pi : each.pi;
    std::vector<double> lambda;
    const Table split = weights_under(problem, node_penalties(problem, Penalty::split, k, start));
    const double v = safe_case(split, n, m, k, kInf, lambda);
    if (v > value[k]) value[k] = v, lambdas[k] = lambda;
  }
  return value;
}

}  // namespace

Result relaxed_lower_bound(const Problem& problem) {
  const auto start = std::chrono::steady_clock::now();
  const int n = problem.n_tasks(), m = problem.n_robots();
  Result r;
  for (int p = 0; p < n; ++p) r.dwell_bound = std::max(r.dwell_bound, problem.dwell(p));
  std::vector<std::vector<double>> lambdas;
  const std::vector<double> value = case_values(problem, lambdas);
  const auto k = std::min_element(value.begin(), value.end()) - value.begin();
  // n ≤ 2M: every robot may take at most two tasks; +inf: no case is feasible, which the case of
  // T*'s split is, so it does not occur.
  const double least = n <= 2 * m || !std::isfinite(value[k]) ? 0.0 : value[k];
  r.multipliers = lambdas[k];
  if (r.multipliers.empty() || least <= 0) r.multipliers.assign(m, 0.0);
  r.cycle_time = std::max(r.dwell_bound, std::max(0.0, least));
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

Schedule balanced_schedule(const Problem& problem) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  std::vector<double> w = task_weights(problem, Penalty::none), load(m, 0.0);
  std::vector<std::vector<int>> orders(m);
  const auto weight = [&](int b, int p) {
    const double wp = w[static_cast<std::size_t>(b) * n + p];
    return std::isfinite(wp) ? wp : problem.dwell(p);
  };
  for (int p = 0; p < n; ++p) {
    int best = -1;
    for (int b = 0; b < m; ++b)
      if (problem.robot(b).reachable(p) &&
          (best < 0 || load[b] + weight(b, p) < load[best] + weight(best, p)))
        best = b;
    orders[best].push_back(p);
    load[best] += weight(best, p);
  }
  for (int b = 0; m == 2 && b < 2; ++b) {  // the paper's rule: each of two robots keeps a task
    std::vector<int>& other = orders[1 - b];
    for (std::size_t k = 0; orders[b].empty() && k < other.size() && other.size() > 1; ++k)
      if (problem.robot(b).reachable(other[k])) {
        orders[b].push_back(other[k]);
        other.erase(other.begin() + static_cast<std::ptrdiff_t>(k));
      }
  }
  Schedule s;
  s.tours.resize(m);
  for (int b = 0; b < m; ++b) {
    const ConfigPlan plan = choose_configs(problem, b, orders[b]);
    for (std::size_t i = 0; i < orders[b].size(); ++i)
      s.tours[b].visits.push_back({orders[b][i], plan.configs[i], 0.0});
  }
  compute_times(problem, s);
  return s;
}

}  // namespace cellsched::bound
