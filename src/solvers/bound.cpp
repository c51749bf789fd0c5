// The cycle-time lower bound of MODEL.md §7 (include/cellsched/solvers/bound.hpp).
#include "cellsched/solvers/bound.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>

#include "cellsched/config_choice.hpp"

namespace cellsched::bound {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Multiplicative-weights steps per case of robots left out.
constexpr int kIterations = 200;
/// Subgradient steps on the node penalties π of each robot's weights, up to this many tasks.
constexpr int kPenaltyIterations = 100;
constexpr int kPenaltyMaxTasks = 150;

/// One robot's cheapest moves d[(p·8 + c)·N + q] = min over V(q) of τ((p, c), (q, ·)); +inf
/// where q = p, q is out of reach or c is not valid at p.
std::vector<double> cheapest_moves(const RobotTables& t) {
  const int n = t.n_tasks;
  std::vector<double> d(static_cast<std::size_t>(n) * kConfigs * n, kInf);
  for (int p = 0; p < n; ++p)
    for (int c = 0; c < kConfigs; ++c) {
      if (!t.valid[t.node(p, c)]) continue;
      double* row = &d[static_cast<std::size_t>(t.node(p, c)) * n];
      for (int q = 0; q < n; ++q)
        for (int k = 0; q != p && k < kConfigs; ++k)
          if (t.valid[t.node(q, k)]) row[q] = std::min(row[q], t.tau(t.node(p, c), t.node(q, k)));
    }
  return d;
}

/// Σ_p of one robot's weights under node penalties π (moves priced τ + π_p + π_q): w[p] =
/// dwell + min_c ½(two least d + π_q) − π_p; chosen[q] counts the tasks whose two least take q.
double penalised_weights(const Problem& problem, const std::vector<double>& d,
                         const std::vector<double>& pi, std::vector<double>& w,
                         std::vector<int>& chosen) {
  const int n = static_cast<int>(w.size());
  std::fill(chosen.begin(), chosen.end(), 0);
  double sum = 0;
  for (int p = 0; p < n; ++p) {
    if (!std::isfinite(w[p])) continue;
    double least = kInf;
    int q1 = -1, q2 = -1;
    for (int c = 0; c < kConfigs; ++c) {
      const double* row = &d[(static_cast<std::size_t>(p) * kConfigs + c) * n];
      double m1 = kInf, m2 = kInf;
      int a1 = -1, a2 = -1;
      for (int q = 0; q < n; ++q) {
        const double v = row[q] + pi[q];
        if (v < m1) {
          m2 = m1, a2 = a1, m1 = v, a1 = q;
        } else if (v < m2) {
          m2 = v, a2 = q;
        }
      }
      if (0.5 * (m1 + m2) < least) least = 0.5 * (m1 + m2), q1 = a1, q2 = a2;
    }
    w[p] = problem.dwell(p) + least - pi[p];
    if (q1 >= 0) ++chosen[q1];
    if (q2 >= 0) ++chosen[q2];
    sum += w[p];
  }
  return sum;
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
  for (int i = 0; i < kept; ++i) {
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

}  // namespace

std::vector<double> task_weights(const Problem& problem, bool penalised) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  std::vector<double> w(static_cast<std::size_t>(m) * n, kInf);
  for (int b = 0; b < m; ++b) {
    const RobotTables& t = problem.robot(b);
    int reached = 0;
    for (int p = 0; p < n; ++p) reached += t.reachable(p) ? 1 : 0;
    if (reached < 3) continue;
    const std::vector<double> d = cheapest_moves(t);
    std::vector<double> pi(n, 0.0), wb(n, kInf), best;
    std::vector<int> chosen(n, 0);
    double best_sum = -kInf, step = 0;
    for (int it = 0; it < (penalised && n <= kPenaltyMaxTasks ? kPenaltyIterations : 1); ++it) {
      for (int p = 0; p < n; ++p) wb[p] = t.reachable(p) ? 0.0 : kInf;
      const double sum = penalised_weights(problem, d, pi, wb, chosen);
      if (sum > best_sum) best_sum = sum, best = wb;
      if (it == 0) step = 0.05 * sum / reached;  // a twentieth of the mean weight
      step *= 0.97;
      for (int p = 0; p < n; ++p)
        if (t.reachable(p)) pi[p] += step * (0.5 * chosen[p] - 1.0);
    }
    std::copy(best.begin(), best.end(), w.begin() + static_cast<std::ptrdiff_t>(b) * n);
  }
  return w;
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

Result relaxed_lower_bound(const Problem& problem) {
  const auto start = std::chrono::steady_clock::now();
  const int n = problem.n_tasks(), m = problem.n_robots();
  Result r;
  for (int p = 0; p < n; ++p) r.dwell_bound = std::max(r.dwell_bound, problem.dwell(p));
  double least = -kInf;
  for (bool penalised : {false, true}) {  // both valid: the larger counts
    std::vector<double> lambda;
    const double b = split_bound(task_weights(problem, penalised), n, m, lambda);
    if (b > least) least = b, r.multipliers = lambda;
  }
  if (r.multipliers.empty()) r.multipliers.assign(m, 0.0);
  r.cycle_time = std::max(r.dwell_bound, std::max(0.0, least) * (1.0 - kSlack));
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

Schedule balanced_schedule(const Problem& problem) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  std::vector<double> w = task_weights(problem, false), load(m, 0.0);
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
