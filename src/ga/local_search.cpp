#include "cellsched/ga/local_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "cellsched/config_choice.hpp"

namespace cellsched::ga {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Longest segment or-opt moves.
constexpr int kOrOptMaxLength = 3;
/// Candidates one round evaluates in full at most from kNeighbourListMinTasks tasks on.
constexpr int kLargeCellTries = 8;
/// Full evaluations rescue_rejected may spend repairing one refused move (within max_checks).
constexpr int kRescueChecks = 24;

// A candidate's fields by MoveKind: two_opt robot, i, j; or_opt robot, i, len, j = q, reversed;
// relocate robot (from), to (the robot it goes to), i (visit), j (insert after, in `to`),
// config_a; swap robot and to (the two robots), i (robot's visit), j (to's visit), config_a (at
// robot), config_b (at to); rotate robot, i (new first visit), reversed; reconfig robot, i
// (visit), config_a.

/// Collisions (robot and obstacle) and unreachable tasks: what a move must not add.
int penalties(const Evaluation& e) noexcept { return e.penalties(); }

/// Unreachable tasks go to the next robot (a + 1, a + 2, … mod M) that reaches them; with two
/// robots each keeps a task.
void hand_over_unreachable(const Problem& problem, Schedule& s) {
  const int robots = problem.n_robots();
  const std::size_t keep = robots == 2 ? 1 : 0;
  for (int a = 0; a < robots; ++a) {
    RobotTour& from = s.tours[a];
    for (std::size_t k = 0; k < from.unreachable_tasks.size();) {
      const int task = from.unreachable_tasks[k];
      int b = -1;
      for (int step = 1; step < robots && b < 0; ++step)
        if (problem.robot((a + step) % robots).reachable(task)) b = (a + step) % robots;
      if (b >= 0 && from.visits.size() + from.unreachable_tasks.size() > keep) {
        s.tours[b].visits.push_back({task, 0, 0.0});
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

bool better_times(double max_a, double sum_a, double max_b, double sum_b) noexcept {
  if (max_a < max_b - kLocalSearchEpsilon) return true;
  if (max_a > max_b + kLocalSearchEpsilon) return false;
  return sum_a < sum_b - kLocalSearchEpsilon;
}

bool better(const Evaluation& a, const Evaluation& b) noexcept {
  if (a.objective != b.objective) return a.objective < b.objective;
  return a.robot_time_sum() < b.robot_time_sum();
}

LocalSearch::LocalSearch(const BatchEvaluator& evaluator)
    : evaluator_(evaluator), problem_(evaluator.problem()), robots_(problem_.n_robots()) {
  const int n = problem_.n_tasks();
  if (n < kNeighbourListMinTasks) return;
  near_.assign(static_cast<std::size_t>(n) * n, 0);
  std::vector<std::pair<double, int>> by_distance(n);
  for (int p = 0; p < n; ++p) {
    for (int q = 0; q < n; ++q)
      by_distance[q] = {(problem_.cell().tasks[p].xyz - problem_.cell().tasks[q].xyz).norm(), q};
    std::partial_sort(by_distance.begin(), by_distance.begin() + kNeighbours + 1,
                      by_distance.end());
    for (int k = 0; k <= kNeighbours; ++k) {
      const int q = by_distance[k].second;
      near_[static_cast<std::size_t>(p) * n + q] = near_[static_cast<std::size_t>(q) * n + p] = 1;
    }
  }
  near_list_.resize(n);
  for (int p = 0; p < n; ++p)
    for (int q = 0; q < n; ++q)
      if (near_[static_cast<std::size_t>(p) * n + q] != 0) near_list_[p].push_back(q);
  position_.assign(n, -1);
  robot_of_.assign(n, -1);
  queued_.assign(n, 0);
  sig_.assign(n, {-2, -2, -2});
  frozen_.assign(n, 0);
  places_.resize(static_cast<std::size_t>(robots_) * n);
  places_loaded_.assign(static_cast<std::size_t>(robots_) * n, 0);
}

LocalSearch::Times LocalSearch::times_of(const Evaluation& e) const noexcept {
  Times now{};
  now.max = e.robot_cycle_time[0];
  for (int r = 0; r < robots_; ++r) {
    now.robot[r] = e.robot_cycle_time[r];
    now.max = std::max(now.max, now.robot[r]);
    now.sum += now.robot[r];
  }
  return now;
}

Evaluation LocalSearch::evaluate(const Schedule& s) const { return evaluator_.evaluate(s); }

Evaluation LocalSearch::evaluate_against(const Schedule& s, const Evaluation& current) const {
  if (near_.empty()) return evaluator_.evaluate(s);
  return evaluator_.evaluate(s, current.penalties() + 1);
}

void LocalSearch::choose_all_configs(Schedule& s) const {
  std::vector<int> order;
  for (int b = 0; b < robots_; ++b) {
    RobotTour& tour = s.tours[b];
    order.clear();
    for (const Visit& v : tour.visits) order.push_back(v.task);
    const ConfigPlan plan = choose_configs(problem_, b, order);
    for (std::size_t i = 0; i < order.size(); ++i) tour.visits[i].config = plan.configs[i];
  }
  compute_times(problem_, s);
}

LocalSearch::Times LocalSearch::times_of(const Schedule& s) const noexcept {
  Times now{};
  now.max = s.tours[0].cycle_time;
  for (int r = 0; r < robots_; ++r) {
    now.robot[r] = s.tours[r].cycle_time;
    now.max = std::max(now.max, now.robot[r]);
    now.sum += now.robot[r];
  }
  return now;
}

void LocalSearch::load(const Schedule& s) {
  ++loads_;
  if (!near_.empty()) std::fill(robot_of_.begin(), robot_of_.end(), -1);
  for (int b = 0; b < robots_; ++b) {
    const RobotTables& tab = problem_.robot(b);
    nodes_[b].clear();
    for (const Visit& v : s.tours[b].visits) nodes_[b].push_back(tab.node(v.task, v.config));
    if (!near_.empty())
      for (std::size_t k = 0; k < s.tours[b].visits.size(); ++k) {
        position_[s.tours[b].visits[k].task] = static_cast<int>(k);
        robot_of_[s.tours[b].visits[k].task] = b;
      }
  }
}

void LocalSearch::screen(const Schedule& s, const Evaluation& e) { screen(s, times_of(e)); }

void LocalSearch::screen(const Schedule& s, const Times& now) {
  candidates_.clear();
  load(s);
  screen_moves(s, now);
  sort_candidates();
}

void LocalSearch::screen_moves(const Schedule& s, const Times& now) {
  for (int b = 0; b < robots_; ++b) screen_within(s, b, now);
  for (int a = 0; a < robots_; ++a)
    for (int b = 0; b < robots_; ++b)
      if (b != a) screen_relocations(s, a, b, now);
  for (int a = 0; a < robots_; ++a)
    for (int b = a + 1; b < robots_; ++b) screen_swaps(s, a, b, now);
}

std::pair<double, double> LocalSearch::max_and_sum(const Times& now, int a, double ta, int b,
                                                   double tb) const noexcept {
  // In robot order, as Evaluation's T and robot_time_sum() (bit for bit t_1 + t_2 for two).
  double mx = 0.0, sm = 0.0;
  for (int r = 0; r < robots_; ++r) {
    const double t = r == a ? ta : r == b ? tb : now.robot[r];
    mx = r == 0 ? t : std::max(mx, t);
    sm += t;
  }
  return {mx, sm};
}

void LocalSearch::offer(const Times& now, int a, double ta, int b, double tb, const Candidate& c) {
  ++screened_;
  const auto [mx, sm] = max_and_sum(now, a, ta, b, tb);
  // Repairs (small cells) keep every move that does not lengthen T; otherwise it must improve.
  if (repairing_ ? mx > now.max + kLocalSearchEpsilon : !better_times(mx, sm, now.max, now.sum))
    return;
  Candidate& taken = candidates_.emplace_back(c);
  taken.max_time = mx;
  taken.sum_time = sm;
}

// From kNeighbourListMinTasks on (near_ set) the screens below visit only the moves that join
// neighbours, found from each task's neighbour list, in the same order as the full loops (which
// skip every other move): the same candidates, in O(m · neighbours) instead of O(m²) per tour.

void LocalSearch::screen_within(const Schedule& s, int b, const Times now, int only) {
  const RobotTables& tab = problem_.robot(b);
  const std::span<const int> nodes(nodes_[b]);
  const int m = static_cast<int>(nodes.size());
  const auto robot = static_cast<std::uint8_t>(b);
  const bool listed = this->listed();
  const auto two_opt = [&](int i, int j) {
    if (i == 0 && j == m - 1) return;
    offer(now, b, now.robot[b] + two_opt_delta(tab, nodes, i, j), -1, 0.0,
          {0, 0, MoveKind::two_opt, robot, 0, 0, 0, 0, i, j, 0});
  };
  // 2-opt within the robot: reversing nodes[i…j] joins nodes[i] and nodes[j + 1].
  const int i_end = only >= 0 ? std::min(only + 1, m - 1) : m - 1;
  for (int i = std::max(only, 0); i < i_end; ++i) {
    if (listed) {
      const int before[] = {-1};
      neighbour_positions(b, nodes[i] / kConfigs, before);
      for (const int j : scratch_)
        if (j > i) two_opt(i, j);
      continue;
    }
    for (int j = i + 1; j < m; ++j)
      if (joins(nodes[i], nodes[cyclic_index(j + 1, m)])) two_opt(i, j);
  }
  if (only >= 0 && listed && m > 2) {
    // Anchored at nodes[only] as nodes[j + 1]: j = only − 1 (mod m), i at its neighbours' places.
    const int j = cyclic_index(only - 1, m);
    const int here[] = {0};
    neighbour_positions(b, nodes[only] / kConfigs, here);
    for (const int i : scratch_)
      if (i < j) two_opt(i, j);
  }
  // Or-opt: segments of 1…3 visits moved elsewhere in the tour, either way round, after
  // u = nodes[i + len + q], which they join at nodes[i] (r = 0) or nodes[i + len − 1] (r = 1).
  const auto or_opt = [&](int len, int i, int q, int r) {
    offer(now, b, now.robot[b] + or_opt_delta(tab, nodes, i, len, q, r != 0), -1, 0.0,
          {0, 0, MoveKind::or_opt, robot, 0, 0, 0, static_cast<std::uint8_t>(r), i, q, len});
  };
  std::vector<int> keys;
  const auto segment = [&](int len, int i) {
    const int ways = len > 1 ? 2 : 1;
    if (!listed) {
      for (int q = 0; q < m - len - 1; ++q)
        for (int r = 0; r < ways; ++r)
          if (joins(nodes[cyclic_index(i + len + q, m)], nodes[r != 0 ? i + len - 1 : i]))
            or_opt(len, i, q, r);
      return;
    }
    keys.clear();
    for (int r = 0; r < ways; ++r) {
      const int shift[] = {-(i + len)};
      neighbour_positions(b, nodes[r != 0 ? i + len - 1 : i] / kConfigs, shift);
      for (const int q : scratch_)
        if (q < m - len - 1) keys.push_back(q * 2 + r);
    }
    std::sort(keys.begin(), keys.end());
    for (const int key : keys) or_opt(len, i, key / 2, key % 2);
  };
  for (int len = 1; len <= kOrOptMaxLength && len < m - 1; ++len) {
    if (only < 0) {
      for (int i = 0; i + len <= m; ++i) segment(len, i);
      continue;
    }
    // Anchored: the segments that begin or end at visit `only`.
    if (only + len <= m) segment(len, only);
    if (len > 1 && only - len + 1 >= 0) segment(len, only - len + 1);
  }
}

void LocalSearch::screen_relocations(const Schedule& s, int a, int b, const Times now, int only) {
  // A visit of robot a to robot b, in each valid configuration there, inserted after nb[j] where
  // it joins nb[j] or nb[j + 1]; with two robots each keeps a task.
  const RobotTour& from = s.tours[a];
  if (robots_ == 2 && from.visits.size() + from.unreachable_tasks.size() < 2) return;
  const RobotTables& ta = problem_.robot(a);
  const RobotTables& tb = problem_.robot(b);
  const std::span<const int> na(nodes_[a]), nb(nodes_[b]);
  const int ma = static_cast<int>(na.size()), mb = static_cast<int>(nb.size());
  std::vector<int> places;
  const int i_end = only >= 0 ? std::min(only + 1, ma) : ma;
  for (int i = std::max(only, 0); i < i_end; ++i) {
    const int task = from.visits[i].task;
    if (!tb.reachable(task)) continue;
    const double dwell = problem_.dwell(task);
    const double da = removal_delta(ta, na, i) - dwell;
    places.clear();
    if (mb <= 1) {
      places.push_back(0);
    } else if (listed()) {
      const int at_or_before[] = {0, -1};
      neighbour_positions(b, task, at_or_before);
      places = scratch_;
    } else {
      for (int j = 0; j < mb; ++j) places.push_back(j);
    }
    for (int l = 0; l < kConfigs; ++l) {
      if (!tb.valid[tb.node(task, l)]) continue;
      const int node = tb.node(task, l);
      for (const int j : places) {
        if (mb > 1 && !joins(node, nb[j]) && !joins(node, nb[(j + 1) % mb])) continue;
        const double db = insertion_delta(tb, nb, j, node) + dwell;
        offer(now, a, now.robot[a] + da, b, now.robot[b] + db,
              {0, 0, MoveKind::relocate, static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b),
               static_cast<std::uint8_t>(l), 0, 0, i, j, 0});
      }
    }
  }
}

void LocalSearch::screen_swaps(const Schedule& s, int a, int b, const Times now, int only) {
  // A visit of robot a with one of robot b (whose neighbour in b's tour it joins), each in its
  // best configuration at the new place.
  const RobotTables& t0tab = problem_.robot(a);
  const RobotTables& t1tab = problem_.robot(b);
  const std::span<const int> n0(nodes_[a]), n1(nodes_[b]);
  const int m1 = static_cast<int>(n1.size());
  std::vector<int> places;
  const int m0 = static_cast<int>(n0.size());
  const int i_end = only >= 0 ? std::min(only + 1, m0) : m0;
  for (int i = std::max(only, 0); i < i_end; ++i) {
    const int p = s.tours[a].visits[i].task;
    if (!t1tab.reachable(p)) continue;
    places.clear();
    if (m1 > 1 && listed()) {
      const int beside[] = {1, -1};
      neighbour_positions(b, p, beside);
      places = scratch_;
    } else {
      for (int j = 0; j < m1; ++j) places.push_back(j);
    }
    for (const int j : places) {
      const int q = s.tours[b].visits[j].task;
      if (!t0tab.reachable(q)) continue;
      if (m1 > 1 && !joins(n0[i], n1[cyclic_index(j - 1, m1)]) &&
          !joins(n0[i], n1[cyclic_index(j + 1, m1)]))
        continue;
      double best0 = kInf, best1 = kInf;
      int l0 = 0, l1 = 0;
      for (int l = 0; l < kConfigs; ++l) {
        if (!t0tab.valid[t0tab.node(q, l)]) continue;
        const double d = replacement_delta(t0tab, n0, i, t0tab.node(q, l));
        if (d < best0) best0 = d, l0 = l;
      }
      const double dw = problem_.dwell(q) - problem_.dwell(p);
      const double ta = now.robot[a] + best0 + dw;
      // Robot a alone above T (+ slack): offer() would refuse it whatever robot b gains.
      if (ta > now.max + kLocalSearchEpsilon) {
        ++screened_;
        continue;
      }
      for (int l = 0; l < kConfigs; ++l) {
        if (!t1tab.valid[t1tab.node(p, l)]) continue;
        const double d = replacement_delta(t1tab, n1, j, t1tab.node(p, l));
        if (d < best1) best1 = d, l1 = l;
      }
      offer(now, a, ta, b, now.robot[b] + best1 - dw,
            {0, 0, MoveKind::swap, static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b),
             static_cast<std::uint8_t>(l0), static_cast<std::uint8_t>(l1), 0, i, j, 0});
    }
  }
}

bool LocalSearch::precedes(int x, int y) const noexcept {
  const Candidate& a = candidates_[x];
  const Candidate& b = candidates_[y];
  if (a.max_time != b.max_time) return a.max_time < b.max_time;
  if (a.sum_time != b.sum_time) return a.sum_time < b.sum_time;
  return x < y;
}

void LocalSearch::sort_candidates() {
  // A heap: take_first pops in the stable order of (T, Σ t_β), so only what is tried is ordered.
  order_.resize(candidates_.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::make_heap(order_.begin(), order_.end(), [this](int x, int y) { return precedes(y, x); });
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
      auto& to = out.tours[c.to].visits;
      const Visit moved{from[c.i].task, c.config_a, 0.0};
      from.erase(from.begin() + c.i);
      to.insert(to.empty() ? to.end() : to.begin() + c.j + 1, moved);
      break;
    }
    case MoveKind::swap: {
      auto& a = out.tours[c.robot].visits[c.i];
      auto& b = out.tours[c.to].visits[c.j];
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

// Unreachable tasks are first handed to another robot that reaches them (with two robots keeping
// one task on each), each tour gets its best configurations, then moves are taken until none
// improves or `max_checks` full evaluations are spent: never worse than the decoded input with
// optimal configurations.
Evaluation LocalSearch::improve(Chromosome& c, int max_checks, LocalSearchStats* stats, bool deep) {
  LocalSearchStats st;
  screened_ = 0;
  tours_reoptimised_ = false;
  Schedule s = decode(problem_, c);
  hand_over_unreachable(problem_, s);
  choose_all_configs(s);  // the decoder: no effort on configuration genes
  Evaluation e = evaluate(s);
  ++st.checked;
  const auto improves = [](const Evaluation& ne, const Evaluation& cur) {
    return penalties(ne) <= penalties(cur) &&
           better_times(ne.cycle_time, ne.robot_time_sum(), cur.cycle_time, cur.robot_time_sum());
  };
  const auto repairs = [](const Evaluation& ne, const Evaluation& cur) {
    return ne.objective < cur.objective;
  };
  if (!near_.empty()) descend_in_batches(s, e, max_checks, st);
  deep_ = deep && !near_.empty();
  while (st.checked < max_checks) {
    screen(s, e);
    has_rejected_ = false;
    if (take_first(s, e, max_checks, st, improves, true)) {
      reoptimise_configs(s, e, max_checks, st);
      continue;
    }
    if (reoptimise_tours(s, e, max_checks, st)) continue;
    if (rescue_rejected(s, e, max_checks, st)) continue;
    if (e.collisions + e.obstacle_collisions == 0) break;
    screen_repairs(s, e);
    if (!take_first(s, e, max_checks, st, repairs)) break;
  }
  deep_ = false;
  st.screened = screened_;
  c = encode(problem_, s);
  if (stats) *stats += st;
  return e;
}

template <class Accept>
bool LocalSearch::take_first(Schedule& s, Evaluation& e, int max_checks, LocalSearchStats& st,
                             const Accept& accept, bool no_more_penalties) {
  const auto later = [this](int x, int y) { return precedes(y, x); };
  // Large cells (neighbour lists, not deep): at most kLargeCellTries candidates a round, best
  // first.
  for (int tried = 0; !order_.empty(); ++tried) {
    if (st.checked >= max_checks || (listed() && tried >= kLargeCellTries)) break;
    std::pop_heap(order_.begin(), order_.end(), later);
    const Candidate cand = candidates_[order_.back()];
    order_.pop_back();
    Schedule next = apply(s, cand);
    const Evaluation ne = no_more_penalties ? evaluate_against(next, e) : evaluate(next);
    ++st.checked;
    if (accept(ne, e)) {
      s = std::move(next);
      e = ne;
      ++st.accepted;
      return true;
    }
    ++st.rejected;
    if (near_.empty() && !has_rejected_ && ne.penalties() > e.penalties() &&
        better_times(ne.cycle_time, ne.robot_time_sum(), e.cycle_time, e.robot_time_sum())) {
      rejected_ = std::move(next);
      rejected_eval_ = ne;
      has_rejected_ = true;
    }
  }
  return false;
}

bool LocalSearch::rescue_rejected(Schedule& s, Evaluation& e, int max_checks,
                                  LocalSearchStats& st) {
  if (!has_rejected_) return false;
  has_rejected_ = false;
  Schedule r = std::move(rejected_);
  Evaluation re = rejected_eval_;
  const int limit = std::min(max_checks, static_cast<int>(st.checked) + kRescueChecks);
  const auto repairs = [](const Evaluation& ne, const Evaluation& cur) {
    return ne.objective < cur.objective;
  };
  while (re.penalties() > e.penalties() && st.checked < limit) {
    load(r);
    screen_repairs(r, re);
    if (!take_first(r, re, limit, st, repairs)) break;
  }
  has_rejected_ = false;  // what the repairs refused is not rescued in turn
  if (re.penalties() > e.penalties() ||
      !better_times(re.cycle_time, re.robot_time_sum(), e.cycle_time, e.robot_time_sum())) {
    load(s);  // the repairs screened r
    return false;
  }
  s = std::move(r);
  e = re;
  ++st.accepted;
  return true;
}

void LocalSearch::reoptimise_configs(Schedule& s, Evaluation& e, int max_checks,
                                     LocalSearchStats& st) {
  Schedule next = s;
  choose_all_configs(next);
  double next_sum = 0.0;
  for (const RobotTour& tour : next.tours) next_sum += tour.cycle_time;
  if (!better_times(next.cycle_time(), next_sum, e.cycle_time, e.robot_time_sum()) ||
      st.checked >= max_checks)
    return;
  const Evaluation ne = evaluate_against(next, e);
  ++st.checked;
  if (penalties(ne) <= penalties(e)) {
    s = std::move(next);
    e = ne;
    ++st.accepted;
  } else {
    ++st.rejected;
  }
}

void LocalSearch::screen_repairs(const Schedule& s, const Evaluation& e) {
  // Other start visits and directions (same cycle time, other timeline) and other configurations
  // of one visit, cheapest in time first.
  candidates_.clear();
  const Times now = times_of(e);
  for (int b = 0; b < robots_; ++b) {
    const RobotTables& tab = problem_.robot(b);
    const std::span<const int> nodes(nodes_[b]);
    const int m = static_cast<int>(nodes.size());
    for (int i = 0; i < m; ++i)
      for (int r = 0; r < (m > 2 ? 2 : 1); ++r) {
        if (i == 0 && r == 0) continue;
        candidates_.push_back({e.cycle_time, e.robot_time_sum(), MoveKind::rotate,
                               static_cast<std::uint8_t>(b), 0, 0, 0, static_cast<std::uint8_t>(r),
                               i, 0, 0});
      }
    for (int i = 0; i < m; ++i) {
      const int task = nodes[i] / kConfigs;
      for (int l = 0; l < kConfigs; ++l) {
        const int node = tab.node(task, l);
        if (!tab.valid[node] || node == nodes[i]) continue;
        const auto [mx, sm] =
            max_and_sum(now, b, now.robot[b] + replacement_delta(tab, nodes, i, node), -1, 0.0);
        ++screened_;
        candidates_.push_back({mx, sm, MoveKind::reconfig, static_cast<std::uint8_t>(b), 0,
                               static_cast<std::uint8_t>(l), 0, 0, i, 0, 0});
      }
    }
  }
  if (near_.empty()) screen_slack_repairs(s, now);
  sort_candidates();
}

}  // namespace cellsched::ga
