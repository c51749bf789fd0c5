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

/// Half the two cheapest moves from (p, c) to distinct other tasks robot t reaches (+inf: < 2).
double half_two_cheapest(const RobotTables& t, int p, int c) {
  double m1 = kInf, m2 = kInf;
  for (int q = 0; q < t.n_tasks; ++q) {
    if (q == p || !t.reachable(q)) continue;
    double d = kInf;
    for (int k = 0; k < kConfigs; ++k)
      if (t.valid[t.node(q, k)]) d = std::min(d, t.tau(t.node(p, c), t.node(q, k)));
    if (d < m1) {
      m2 = m1;
      m1 = d;
    } else if (d < m2) {
      m2 = d;
    }
  }
  return 0.5 * (m1 + m2);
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

std::vector<double> task_weights(const Problem& problem) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  std::vector<double> w(static_cast<std::size_t>(m) * n, kInf);
  for (int b = 0; b < m; ++b) {
    const RobotTables& t = problem.robot(b);
    int reached = 0;
    for (int p = 0; p < n; ++p) reached += t.reachable(p) ? 1 : 0;
    if (reached < 3) continue;
    for (int p = 0; p < n; ++p) {
      if (!t.reachable(p)) continue;
      double least = kInf;
      for (int c = 0; c < kConfigs; ++c)
        if (t.valid[t.node(p, c)]) least = std::min(least, half_two_cheapest(t, p, c));
      w[static_cast<std::size_t>(b) * n + p] = problem.dwell(p) + least;
    }
  }
  return w;
}

Result relaxed_lower_bound(const Problem& problem) {
  const auto start = std::chrono::steady_clock::now();
  const int n = problem.n_tasks(), m = problem.n_robots();
  Result r;
  for (int p = 0; p < n; ++p) r.dwell_bound = std::max(r.dwell_bound, problem.dwell(p));
  const std::vector<double> w = task_weights(problem);
  double least = n <= 2 * m ? 0.0 : kInf;  // every robot may take at most two tasks
  std::vector<double> lambda;
  for (std::uint32_t left_out = 0; left_out < (1U << m) - 1; ++left_out) {
    std::vector<double> case_lambda;
    const double g = case_bound(w, n, m, left_out, least, case_lambda);
    if (g < least) {
      least = g;
      lambda = case_lambda;
    }
  }
  if (!std::isfinite(least)) least = 0;  // unreachable: the case of T*'s split is feasible
  r.cycle_time = std::max(r.dwell_bound, std::max(0.0, least) * (1.0 - kSlack));
  r.multipliers = lambda.empty() ? std::vector<double>(m, 0.0) : lambda;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

Schedule balanced_schedule(const Problem& problem) {
  const int n = problem.n_tasks(), m = problem.n_robots();
  std::vector<double> w = task_weights(problem), load(m, 0.0);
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
