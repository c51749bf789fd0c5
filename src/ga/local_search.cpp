#include "cellsched/ga/local_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cellsched/config_choice.hpp"

namespace cellsched::ga {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Longest segment or-opt moves.
constexpr int kOrOptMaxLength = 3;

// A candidate's fields by MoveKind: two_opt robot, i, j; or_opt robot, i, len, j = q, reversed;
// relocate robot (from), i (visit), j (insert after, in the other robot), config_a; swap i (robot
// 0 visit), j (robot 1 visit), config_a (robot 0), config_b (robot 1); rotate robot, i (new first
// visit), reversed; reconfig robot, i (visit), config_a.

int at(int i, int m) noexcept { return ((i % m) + m) % m; }

/// Collisions and unreachable tasks: what a move must not add.
int penalties(const Evaluation& e) noexcept { return e.collisions + e.unreachable; }

/// Unreachable tasks go to the other robot where it reaches them, keeping a task on each robot.
void hand_over_unreachable(const Problem& problem, Schedule& s) {
  for (int a = 0; a < 2; ++a) {
    RobotTour& from = s.tours[a];
    RobotTour& to = s.tours[1 - a];
    const RobotTables& tb = problem.robot(1 - a);
    for (std::size_t k = 0; k < from.unreachable_tasks.size();) {
      const int task = from.unreachable_tasks[k];
      if (tb.reachable(task) && from.visits.size() + from.unreachable_tasks.size() > 1) {
        to.visits.push_back({task, 0, 0.0});
        from.unreachable_tasks.erase(from.unreachable_tasks.begin() +
                                     static_cast<std::ptrdiff_t>(k));
      } else {
        ++k;
      }
    }
  }
}

}  // namespace

LocalSearchStats& LocalSearchStats::operator+=(const LocalSearchStats& o) noexcept {
  screened += o.screened;
  checked += o.checked;
  accepted += o.accepted;
  rejected += o.rejected;
  return *this;
}

double tour_move_time(const RobotTables& t, std::span<const int> nodes) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (m < 2) return 0.0;
  double sum = 0.0;
  for (int i = 0; i < m; ++i) sum += t.tau(nodes[i], nodes[(i + 1) % m]);
  return sum;
}

double two_opt_delta(const RobotTables& t, std::span<const int> nodes, int i, int j) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (i == 0 && j == m - 1) return 0.0;  // the whole tour reversed: the same closed tour
  const int prev = nodes[at(i - 1, m)], next = nodes[at(j + 1, m)];
  return t.tau(prev, nodes[j]) + t.tau(nodes[i], next) - t.tau(prev, nodes[i]) -
         t.tau(nodes[j], next);
}

// The segment nodes[i…i+len−1] (i + len ≤ m, len < m − 1) is cut out and put back between r_q and
// r_{q+1} of the remaining tour r = nodes[i+len], nodes[i+len+1], … (cyclic), 0 ≤ q < m − len − 1.
double or_opt_delta(const RobotTables& t, std::span<const int> nodes, int i, int len, int q,
                    bool reversed) noexcept {
  const int m = static_cast<int>(nodes.size());
  const int first = nodes[i], last = nodes[i + len - 1];
  const int prev = nodes[at(i - 1, m)], next = nodes[at(i + len, m)];
  const double removal = t.tau(prev, next) - t.tau(prev, first) - t.tau(last, next);
  const int u = nodes[at(i + len + q, m)], v = nodes[at(i + len + q + 1, m)];
  const double insertion = reversed ? t.tau(u, last) + t.tau(first, v) - t.tau(u, v)
                                    : t.tau(u, first) + t.tau(last, v) - t.tau(u, v);
  return removal + insertion;
}

std::vector<int> apply_or_opt(std::span<const int> nodes, int i, int len, int q, bool reversed) {
  const int m = static_cast<int>(nodes.size());
  std::vector<int> out;
  out.reserve(nodes.size());
  // The remaining tour from r_0 to r_q, the segment, then r_{q+1} onwards.
  for (int r = 0; r <= q; ++r) out.push_back(nodes[at(i + len + r, m)]);
  for (int s = 0; s < len; ++s) out.push_back(nodes[reversed ? i + len - 1 - s : i + s]);
  for (int r = q + 1; r < m - len; ++r) out.push_back(nodes[at(i + len + r, m)]);
  return out;
}

double removal_delta(const RobotTables& t, std::span<const int> nodes, int i) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (m < 2) return 0.0;
  const int prev = nodes[at(i - 1, m)], next = nodes[at(i + 1, m)];
  return t.tau(prev, next) - t.tau(prev, nodes[i]) - t.tau(nodes[i], next);
}

double insertion_delta(const RobotTables& t, std::span<const int> nodes, int j, int node) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (m == 0) return 0.0;
  const int u = nodes[j], v = nodes[(j + 1) % m];
  return t.tau(u, node) + t.tau(node, v) - t.tau(u, v);
}

double replacement_delta(const RobotTables& t, std::span<const int> nodes, int i,
                         int node) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (m < 2) return 0.0;
  const int prev = nodes[at(i - 1, m)], next = nodes[at(i + 1, m)];
  return t.tau(prev, node) + t.tau(node, next) - t.tau(prev, nodes[i]) - t.tau(nodes[i], next);
}

bool better_times(double max_a, double sum_a, double max_b, double sum_b) noexcept {
  if (max_a < max_b - kLocalSearchEpsilon) return true;
  if (max_a > max_b + kLocalSearchEpsilon) return false;
  return sum_a < sum_b - kLocalSearchEpsilon;
}

bool better(const Evaluation& a, const Evaluation& b) noexcept {
  if (a.objective != b.objective) return a.objective < b.objective;
  return a.robot_cycle_time[0] + a.robot_cycle_time[1] <
         b.robot_cycle_time[0] + b.robot_cycle_time[1];
}

LocalSearch::LocalSearch(const BatchEvaluator& evaluator)
    : evaluator_(evaluator), problem_(evaluator.problem()) {}

Evaluation LocalSearch::evaluate(const Schedule& s) const { return evaluator_.evaluate(s); }

void LocalSearch::choose_all_configs(Schedule& s) const {
  std::vector<int> order;
  for (int b = 0; b < 2; ++b) {
    RobotTour& tour = s.tours[b];
    order.clear();
    for (const Visit& v : tour.visits) order.push_back(v.task);
    const ConfigPlan plan = choose_configs(problem_, b, order);
    for (std::size_t i = 0; i < order.size(); ++i) tour.visits[i].config = plan.configs[i];
  }
  compute_times(problem_, s);
}

void LocalSearch::screen(const Schedule& s, const Evaluation& e) {
  candidates_.clear();
  const Times now{{e.robot_cycle_time[0], e.robot_cycle_time[1]},
                  std::max(e.robot_cycle_time[0], e.robot_cycle_time[1]),
                  e.robot_cycle_time[0] + e.robot_cycle_time[1]};
  for (int b = 0; b < 2; ++b) {
    const RobotTables& tab = problem_.robot(b);
    nodes_[b].clear();
    for (const Visit& v : s.tours[b].visits) nodes_[b].push_back(tab.node(v.task, v.config));
  }
  for (int b = 0; b < 2; ++b) screen_within(b, now);
  for (int a = 0; a < 2; ++a) screen_relocations(s, a, now);
  screen_swaps(s, now);
  sort_candidates();
}

void LocalSearch::offer(double t0, double t1, const Candidate& c, const Times& now) {
  ++screened_;
  const double mx = std::max(t0, t1), sm = t0 + t1;
  if (!better_times(mx, sm, now.max, now.sum)) return;
  Candidate& taken = candidates_.emplace_back(c);
  taken.max_time = mx;
  taken.sum_time = sm;
}

void LocalSearch::screen_within(int b, const Times now) {
  const RobotTables& tab = problem_.robot(b);
  const std::span<const int> nodes(nodes_[b]);
  const int m = static_cast<int>(nodes.size());
  const auto with = [&](double delta, double& t0, double& t1) {
    t0 = now.robot[0];
    t1 = now.robot[1];
    (b == 0 ? t0 : t1) += delta;
  };
  double t0, t1;
  // 2-opt within the robot.
  for (int i = 0; i + 1 < m; ++i)
    for (int j = i + 1; j < m; ++j) {
      if (i == 0 && j == m - 1) continue;
      with(two_opt_delta(tab, nodes, i, j), t0, t1);
      offer(t0, t1, {0, 0, MoveKind::two_opt, static_cast<std::uint8_t>(b), 0, 0, 0, i, j, 0}, now);
    }
  // Or-opt: segments of 1…3 visits moved elsewhere in the tour, either way round.
  for (int len = 1; len <= kOrOptMaxLength && len < m - 1; ++len)
    for (int i = 0; i + len <= m; ++i)
      for (int q = 0; q < m - len - 1; ++q)
        for (int r = 0; r < (len > 1 ? 2 : 1); ++r) {
          with(or_opt_delta(tab, nodes, i, len, q, r != 0), t0, t1);
          offer(t0, t1,
                {0, 0, MoveKind::or_opt, static_cast<std::uint8_t>(b), 0, 0,
                 static_cast<std::uint8_t>(r), i, q, len},
                now);
        }
}

void LocalSearch::screen_relocations(const Schedule& s, int a, const Times now) {
  // A visit of robot a to robot b, in each valid configuration there.
  const int b = 1 - a;
  const RobotTour& from = s.tours[a];
  if (from.visits.size() + from.unreachable_tasks.size() < 2) return;
  const RobotTables& ta = problem_.robot(a);
  const RobotTables& tb = problem_.robot(b);
  const std::span<const int> na(nodes_[a]), nb(nodes_[b]);
  const int ma = static_cast<int>(na.size()), mb = static_cast<int>(nb.size());
  for (int i = 0; i < ma; ++i) {
    const int task = from.visits[i].task;
    if (!tb.reachable(task)) continue;
    const double dwell = problem_.dwell(task);
    const double da = removal_delta(ta, na, i) - dwell;
    for (int l = 0; l < kConfigs; ++l) {
      if (!tb.valid[tb.node(task, l)]) continue;
      const int node = tb.node(task, l);
      for (int j = 0; j < std::max(mb, 1); ++j) {
        const double db = insertion_delta(tb, nb, j, node) + dwell;
        const double t0 = a == 0 ? now.robot[0] + da : now.robot[0] + db;
        const double t1 = a == 0 ? now.robot[1] + db : now.robot[1] + da;
        offer(t0, t1,
              {0, 0, MoveKind::relocate, static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(l),
               0, 0, i, j, 0},
              now);
      }
    }
  }
}

void LocalSearch::screen_swaps(const Schedule& s, const Times now) {
  // A visit of robot 0 with one of robot 1, each in its best configuration at the new place.
  const RobotTables& t0tab = problem_.robot(0);
  const RobotTables& t1tab = problem_.robot(1);
  const std::span<const int> n0(nodes_[0]), n1(nodes_[1]);
  for (int i = 0; i < static_cast<int>(n0.size()); ++i) {
    const int p = s.tours[0].visits[i].task;
    if (!t1tab.reachable(p)) continue;
    for (int j = 0; j < static_cast<int>(n1.size()); ++j) {
      const int q = s.tours[1].visits[j].task;
      if (!t0tab.reachable(q)) continue;
      double best0 = kInf, best1 = kInf;
      int l0 = 0, l1 = 0;
      for (int l = 0; l < kConfigs; ++l) {
        if (t0tab.valid[t0tab.node(q, l)]) {
          const double d = replacement_delta(t0tab, n0, i, t0tab.node(q, l));
          if (d < best0) best0 = d, l0 = l;
        }
        if (t1tab.valid[t1tab.node(p, l)]) {
          const double d = replacement_delta(t1tab, n1, j, t1tab.node(p, l));
          if (d < best1) best1 = d, l1 = l;
        }
      }
      const double dw = problem_.dwell(q) - problem_.dwell(p);
      offer(now.robot[0] + best0 + dw, now.robot[1] + best1 - dw,
            {0, 0, MoveKind::swap, 0, static_cast<std::uint8_t>(l0), static_cast<std::uint8_t>(l1),
             0, i, j, 0},
            now);
    }
  }
}

void LocalSearch::sort_candidates() {
  std::stable_sort(
      candidates_.begin(), candidates_.end(), [](const Candidate& x, const Candidate& y) {
        return x.max_time < y.max_time || (x.max_time == y.max_time && x.sum_time < y.sum_time);
      });
}

Schedule LocalSearch::apply(const Schedule& s, const Candidate& c) const {
  Schedule out = s;
  const auto visit_of = [&](int b, int node) {
    (void)b;
    return Visit{node / kConfigs, node % kConfigs, 0.0};
  };
  switch (c.kind) {
    case MoveKind::two_opt: {
      auto& v = out.tours[c.robot].visits;
      std::reverse(v.begin() + c.i, v.begin() + c.j + 1);
      break;
    }
    case MoveKind::or_opt: {
      const std::vector<int> nodes = apply_or_opt(nodes_[c.robot], c.i, c.len, c.j, c.reversed);
      auto& v = out.tours[c.robot].visits;
      for (std::size_t k = 0; k < nodes.size(); ++k) v[k] = visit_of(c.robot, nodes[k]);
      break;
    }
    case MoveKind::relocate: {
      auto& from = out.tours[c.robot].visits;
      auto& to = out.tours[1 - c.robot].visits;
      const Visit moved{from[c.i].task, c.config_a, 0.0};
      from.erase(from.begin() + c.i);
      to.insert(to.empty() ? to.end() : to.begin() + c.j + 1, moved);
      break;
    }
    case MoveKind::swap: {
      auto& a = out.tours[0].visits[c.i];
      auto& b = out.tours[1].visits[c.j];
      std::swap(a.task, b.task);
      a.config = c.config_a;
      b.config = c.config_b;
      break;
    }
    case MoveKind::rotate: {
      auto& v = out.tours[c.robot].visits;
      std::rotate(v.begin(), v.begin() + c.i, v.end());
      if (c.reversed) std::reverse(v.begin() + 1, v.end());
      break;
    }
    case MoveKind::reconfig: out.tours[c.robot].visits[c.i].config = c.config_a; break;
    default: break;
  }
  compute_times(problem_, out);
  return out;
}

// Unreachable tasks are first handed to the other robot where it reaches them (keeping one task per
// robot), each tour gets its best configurations, then moves are taken until none improves or
// `max_checks` full evaluations are spent: never worse than the decoded input with optimal
// configurations.
Evaluation LocalSearch::improve(Chromosome& c, int max_checks, LocalSearchStats* stats) {
  LocalSearchStats st;
  screened_ = 0;
  Schedule s = decode(problem_, c);
  hand_over_unreachable(problem_, s);
  choose_all_configs(s);  // the decoder: no effort on configuration genes
  Evaluation e = evaluate(s);
  ++st.checked;
  const auto improves = [](const Evaluation& ne, const Evaluation& cur) {
    return penalties(ne) <= penalties(cur) &&
           better_times(ne.cycle_time, ne.robot_cycle_time[0] + ne.robot_cycle_time[1],
                        cur.cycle_time, cur.robot_cycle_time[0] + cur.robot_cycle_time[1]);
  };
  const auto repairs = [](const Evaluation& ne, const Evaluation& cur) {
    return ne.objective < cur.objective;
  };
  while (st.checked < max_checks) {
    screen(s, e);
    if (take_first(s, e, max_checks, st, improves)) {
      reoptimise_configs(s, e, max_checks, st);
      continue;
    }
    if (e.collisions == 0) break;
    screen_repairs(e);
    if (!take_first(s, e, max_checks, st, repairs)) break;
  }
  st.screened = screened_;
  c = encode(problem_, s);
  if (stats) *stats += st;
  return e;
}

template <class Accept>
bool LocalSearch::take_first(Schedule& s, Evaluation& e, int max_checks, LocalSearchStats& st,
                             const Accept& accept) {
  for (const Candidate& cand : candidates_) {
    if (st.checked >= max_checks) break;
    Schedule next = apply(s, cand);
    const Evaluation ne = evaluate(next);
    ++st.checked;
    if (accept(ne, e)) {
      s = std::move(next);
      e = ne;
      ++st.accepted;
      return true;
    }
    ++st.rejected;
  }
  return false;
}

void LocalSearch::reoptimise_configs(Schedule& s, Evaluation& e, int max_checks,
                                     LocalSearchStats& st) {
  Schedule next = s;
  choose_all_configs(next);
  if (!better_times(next.cycle_time(), next.tours[0].cycle_time + next.tours[1].cycle_time,
                    e.cycle_time, e.robot_cycle_time[0] + e.robot_cycle_time[1]) ||
      st.checked >= max_checks)
    return;
  const Evaluation ne = evaluate(next);
  ++st.checked;
  if (penalties(ne) <= penalties(e)) {
    s = std::move(next);
    e = ne;
    ++st.accepted;
  } else {
    ++st.rejected;
  }
}

void LocalSearch::screen_repairs(const Evaluation& e) {
  // Other start visits and directions (same cycle time, other timeline) and other configurations
  // of one visit, cheapest in time first.
  candidates_.clear();
  for (int b = 0; b < 2; ++b) {
    const RobotTables& tab = problem_.robot(b);
    const std::span<const int> nodes(nodes_[b]);
    const int m = static_cast<int>(nodes.size());
    for (int i = 0; i < m; ++i)
      for (int r = 0; r < (m > 2 ? 2 : 1); ++r) {
        if (i == 0 && r == 0) continue;
        candidates_.push_back({e.cycle_time, e.robot_cycle_time[0] + e.robot_cycle_time[1],
                               MoveKind::rotate, static_cast<std::uint8_t>(b), 0, 0,
                               static_cast<std::uint8_t>(r), i, 0, 0});
      }
    for (int i = 0; i < m; ++i) {
      const int task = nodes[i] / kConfigs;
      for (int l = 0; l < kConfigs; ++l) {
        const int node = tab.node(task, l);
        if (!tab.valid[node] || node == nodes[i]) continue;
        double t2[2] = {e.robot_cycle_time[0], e.robot_cycle_time[1]};
        t2[b] += replacement_delta(tab, nodes, i, node);
        ++screened_;
        candidates_.push_back({std::max(t2[0], t2[1]), t2[0] + t2[1], MoveKind::reconfig,
                               static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(l), 0, 0, i,
                               0, 0});
      }
    }
  }
  sort_candidates();
}

}  // namespace cellsched::ga
