#include "cellsched/schedule.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cellsched {

int Chromosome::n1() const noexcept {
  return 1 + static_cast<int>(std::count(split.begin(), split.end(), std::uint8_t{1}));
}

double Schedule::cycle_time() const noexcept {
  double t = 0.0;
  for (const RobotTour& tour : tours) t = std::max(t, tour.cycle_time);
  return t;
}

namespace {

void compute_tour_times(const Problem& problem, const RobotTables& tables, RobotTour& tour) {
  double t = 0.0;
  const std::size_t m = tour.visits.size();
  for (std::size_t i = 0; i < m; ++i) {
    Visit& v = tour.visits[i];
    if (i > 0) {
      const Visit& prev = tour.visits[i - 1];
      t += tables.tau(tables.node(prev.task, prev.config), tables.node(v.task, v.config));
    }
    v.arrive = t;
    t += problem.dwell(v.task);
    if (v.wait != 0.0) t += v.wait;  // penalty mode: no wait, t unchanged bit for bit
  }
  if (m > 1) {
    const Visit& last = tour.visits.back();
    const Visit& first = tour.visits.front();
    t += tables.tau(tables.node(last.task, last.config), tables.node(first.task, first.config));
  }
  tour.cycle_time = t;
}

}  // namespace

int priority_length(const Problem& problem) noexcept {
  const Cell& cell = problem.cell();
  return cell.coordination == Coordination::wait && cell.collision.enabled ? problem.n_robots() - 1
                                                                            : 0;
}

void priority_order(std::span<const std::uint8_t> genes, std::span<int> order) {
  const int m = static_cast<int>(order.size());
  for (int b = 0; b < m; ++b) order[b] = b;
  if (genes.empty()) return;
  if (static_cast<int>(genes.size()) != m - 1)
    throw std::invalid_argument("priority: " + std::to_string(genes.size()) + " genes for " +
                                std::to_string(m) + " robots");
  // Lehmer code: digit j picks one of the m − j robots not yet placed (order[j…m) holds them, in
  // index order).
  for (int j = 0; j + 1 < m; ++j) {
    const int k = j + genes[j] % (m - j);
    std::rotate(order.begin() + j, order.begin() + k, order.begin() + k + 1);
  }
}

std::vector<int> priority_order(std::span<const std::uint8_t> genes, int n_robots) {
  std::vector<int> order(static_cast<std::size_t>(n_robots));
  priority_order(genes, order);
  return order;
}

std::vector<std::uint8_t> priority_genes(std::span<const int> order) {
  const int m = static_cast<int>(order.size());
  std::vector<int> left(static_cast<std::size_t>(m));
  for (int b = 0; b < m; ++b) left[b] = b;
  std::vector<std::uint8_t> genes;
  for (int j = 0; j + 1 < m; ++j) {
    const auto it = std::find(left.begin(), left.end(), order[j]);
    if (it == left.end()) throw std::invalid_argument("priority: not an order of the robots");
    genes.push_back(static_cast<std::uint8_t>(it - left.begin()));
    left.erase(it);
  }
  if (m > 0 && order[m - 1] != left.front())
    throw std::invalid_argument("priority: not an order of the robots");
  return genes;
}

void compute_times(const Problem& problem, Schedule& s) {
  for (std::size_t b = 0; b < s.tours.size(); ++b)
    compute_tour_times(problem, problem.robot(static_cast<int>(b)), s.tours[b]);
}

Schedule decode(const Problem& problem, const Chromosome& c) {
  const int n = problem.n_tasks();
  const int m = problem.n_robots();
  const int n1 = m == 2 ? c.n1() : 0;
  Schedule s;
  s.tours.resize(static_cast<std::size_t>(m));
  for (int i = 0; i < n; ++i) {
    const int task = c.seq[i];
    const int b = m == 2 ? (i < n1 ? 0 : 1) : problem.resolve_robot(task, c.split[i]);
    const RobotTables& tables = problem.robot(b);
    const std::uint8_t k = tables.resolve[tables.node(task, c.cfg[i])];
    if (k == kNoConfig) {
      s.tours[b].unreachable_tasks.push_back(task);
    } else {
      s.tours[b].visits.push_back({task, k, 0.0});
    }
  }
  if (!c.priority.empty()) s.priority = priority_order(c.priority, m);
  compute_times(problem, s);
  return s;
}

Chromosome encode(const Problem& problem, const Schedule& s) {
  const int m = problem.n_robots();
  if (static_cast<int>(s.tours.size()) != m)
    throw std::invalid_argument("encode: the schedule has " + std::to_string(s.tours.size()) +
                                " tours, the cell " + std::to_string(m) + " robots");
  Chromosome c;
  std::size_t n1 = 0;
  std::vector<std::uint8_t> robot_of;
  for (std::size_t b = 0; b < s.tours.size(); ++b) {
    const RobotTour& tour = s.tours[b];
    for (const Visit& v : tour.visits) {
      c.seq.push_back(v.task);
      c.cfg.push_back(static_cast<std::uint8_t>(v.config));
    }
    for (int task : tour.unreachable_tasks) {
      c.seq.push_back(task);
      c.cfg.push_back(0);
    }
    robot_of.resize(c.seq.size(), static_cast<std::uint8_t>(b));
    if (b == 0) n1 = c.seq.size();
  }
  const std::size_t n = static_cast<std::size_t>(problem.n_tasks());
  if (c.seq.size() != n) throw std::invalid_argument("encode: the tours must hold all tasks once");
  if (priority_length(problem) > 0) {
    if (s.priority.empty()) {
      c.priority.assign(static_cast<std::size_t>(m - 1), 0);
    } else {
      if (static_cast<int>(s.priority.size()) != m)
        throw std::invalid_argument("encode: the priority order must name every robot once");
      c.priority = priority_genes(s.priority);
    }
  }
  if (m != 2) {
    c.split = std::move(robot_of);
    return c;
  }
  if (n1 < 1 || n1 > n - 1)
    throw std::invalid_argument("encode: each robot needs at least one task and all tasks once");
  c.split.assign(n - 2, 0);
  std::fill(c.split.begin(), c.split.begin() + static_cast<std::ptrdiff_t>(n1 - 1), 1);
  return c;
}

}  // namespace cellsched
