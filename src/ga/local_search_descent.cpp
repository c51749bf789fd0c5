// The large-cell descent of the memetic local search (MODEL.md §6a): don't-look bits, so that
// after a move only the anchors whose tour neighbours changed are screened again, and a full
// screening only confirms the local optimum; batches of unchecked moves evaluated in full, bisected
// when they add penalties; the neighbour places the screens start from.
#include <algorithm>
#include <limits>

#include "cellsched/ga/local_search.hpp"

namespace cellsched::ga {

namespace {

/// Anchors the descent freezes without a kept move in between before it ends.
constexpr int kFruitlessFreezes = 2;
/// Moves taken on screened times before a full evaluation.
constexpr int kUncheckedBatch = 16;

}  // namespace

const std::vector<int>& LocalSearch::neighbour_places(int b, int task) {
  const std::size_t key = static_cast<std::size_t>(b) * problem_.n_tasks() + task;
  std::vector<int>& places = places_[key];
  if (places_loaded_[key] == loads_) return places;
  places_loaded_[key] = loads_;
  places.clear();
  for (const int q : near_list_[task])
    if (robot_of_[q] == b) places.push_back(position_[q]);
  std::sort(places.begin(), places.end());
  return places;
}

void LocalSearch::neighbour_positions(int b, int task, std::span<const int> offsets) {
  scratch_.clear();
  const int m = static_cast<int>(nodes_[b].size());
  const std::vector<int>& places = neighbour_places(b, task);
  if (m == 0 || places.empty()) return;
  for (const int d : offsets) {
    // k + d (mod m) over the sorted places: two ascending runs, rotated into one.
    const auto begin = static_cast<std::ptrdiff_t>(scratch_.size());
    for (const int k : places) scratch_.push_back(cyclic_index(k + d, m));
    const auto run = scratch_.begin() + begin;
    const auto drop = std::is_sorted_until(run, scratch_.end());
    std::rotate(run, drop, scratch_.end());
    if (begin > 0) std::inplace_merge(scratch_.begin(), run, scratch_.end());
  }
  if (offsets.size() > 1)
    scratch_.erase(std::unique(scratch_.begin(), scratch_.end()), scratch_.end());
}

void LocalSearch::screen_anchor(const Schedule& s, int task, const Times& now) {
  const int a = robot_of_[task];
  if (a < 0) return;
  const int i = position_[task];
  screen_within(s, a, now, i);
  for (int b = 0; b < robots_; ++b)
    if (b != a) screen_relocations(s, a, b, now, i);
  // Both ways round: the full screening's swaps of pair (a, b) with a < b anchored at robot a's
  // visit, and those of (b, a) that join `task` to its new neighbours.
  for (int b = 0; b < robots_; ++b)
    if (b != a) screen_swaps(s, a, b, now, i);
}

void LocalSearch::activate(int task) {
  if (queued_[task] != 0) return;
  queued_[task] = 1;
  queue_.push_back(task);
}

void LocalSearch::activate_changed(const Schedule& s) {
  for (int b = 0; b < robots_; ++b) {
    const RobotTables& tab = problem_.robot(b);
    const auto& v = s.tours[b].visits;
    const int m = static_cast<int>(v.size());
    const auto node = [&](int k) {
      const Visit& w = v[cyclic_index(k, m)];
      return tab.node(w.task, w.config);
    };
    for (int k = 0; k < m; ++k) {
      const int pred = node(k - 1), succ = node(k + 1);
      const std::array<int, 3> sig{node(k), std::min(pred, succ), std::max(pred, succ)};
      if (sig != sig_[v[k].task]) {
        sig_[v[k].task] = sig;
        frozen_[v[k].task] = 0;
        activate(v[k].task);
      }
    }
  }
}

int LocalSearch::descend_unchecked(Schedule& next, int limit, std::vector<Schedule>* trail) {
  int taken = 0;
  Times now = times_of(next);
  load(next);
  while (taken < limit) {
    if (queue_head_ == queue_.size()) {
      // Every bit is set: a full screening confirms the local optimum or wakes the anchors of
      // what it finds (each finds its move again, so the descent goes on).
      queue_.clear();
      queue_head_ = 0;
      screen(next, now);
      bool woken = false;
      for (const Candidate& c : candidates_) {
        const int anchor = next.tours[c.robot].visits[c.i].task;
        if (frozen_[anchor] != 0) continue;
        activate(anchor);
        woken = true;
      }
      if (!woken) break;
      continue;
    }
    const int task = queue_[queue_head_++];
    queued_[task] = 0;
    if (frozen_[task] != 0) continue;
    candidates_.clear();
    screen_anchor(next, task, now);
    if (candidates_.empty()) continue;
    int best = 0;
    for (int k = 1; k < static_cast<int>(candidates_.size()); ++k)
      if (precedes(k, best)) best = k;
    next = apply(next, candidates_[best]);
    load(next);
    now = times_of(next);
    activate_changed(next);
    if (trail) {
      trail->push_back(next);
      trail_anchors_.push_back(task);
    }
    ++taken;
  }
  return taken;
}

void LocalSearch::reset_bits(const Schedule& s) {
  queue_.clear();
  queue_head_ = 0;
  std::fill(queued_.begin(), queued_.end(), 0);
  std::fill(sig_.begin(), sig_.end(), std::array<int, 3>{-2, -2, -2});
  std::fill(frozen_.begin(), frozen_.end(), 0);
  activate_changed(s);
}

int LocalSearch::descend_screened(Schedule& s) {
  if (near_.empty()) return 0;
  reset_bits(s);
  return descend_unchecked(s, std::numeric_limits<int>::max());
}

int LocalSearch::count_improving(const Schedule& s) {
  screen(s, times_of(s));
  return static_cast<int>(candidates_.size());
}

// Large cells: screened moves are taken on their times alone, kUncheckedBatch in a row, with
// don't-look bits (descend_unchecked), and only the batch's end is evaluated in full (with the
// best configurations). A batch that adds penalties or gains nothing is bisected: the longest
// prefix found acceptable is kept, and the anchor of the first move found to spoil it is frozen
// (not looked at again until a later move changes its tour neighbours). Ends when no unfrozen
// anchor has an improving move, or after kFruitlessFreezes frozen anchors without a kept move in
// between; improve's move-by-move loop follows.
void LocalSearch::descend_in_batches(Schedule& s, Evaluation& e, int max_checks,
                                     LocalSearchStats& st) {
  reset_bits(s);
  std::vector<Schedule> trail;
  std::vector<Evaluation> judged;
  const auto acceptable = [&](const Evaluation& ne) {
    return ne.penalties() <= e.penalties() &&
           better_times(ne.cycle_time, ne.robot_time_sum(), e.cycle_time, e.robot_time_sum());
  };
  int fruitless = 0;  // frozen anchors since the last kept move
  while (st.checked < max_checks && fruitless < kFruitlessFreezes) {
    Schedule next = s;
    trail.clear();
    trail_anchors_.clear();
    const int taken = descend_unchecked(next, kUncheckedBatch, &trail);
    if (taken == 0) return;
    choose_all_configs(next);
    activate_changed(next);
    const Evaluation ne = evaluate_against(next, e);
    ++st.checked;
    if (acceptable(ne)) {
      s = std::move(next);
      e = ne;
      st.accepted += taken;
      fruitless = 0;
      continue;
    }
    ++st.rejected;
    // Bisection over the prefixes: lo moves are acceptable (0: none), hi are not.
    int lo = 0, hi = taken;
    Schedule kept;
    Evaluation kept_eval;
    while (hi - lo > 1 && st.checked < max_checks) {
      const int mid = (lo + hi) / 2;
      Schedule prefix = trail[static_cast<std::size_t>(mid - 1)];
      choose_all_configs(prefix);
      const Evaluation pe = evaluate_against(prefix, e);
      ++st.checked;
      if (acceptable(pe)) {
        lo = mid;
        kept = std::move(prefix);
        kept_eval = pe;
      } else {
        ++st.rejected;
        hi = mid;
      }
    }
    if (hi - lo > 1) return;  // out of checks
    if (lo > 0) {
      s = std::move(kept);
      e = kept_eval;
      st.accepted += lo;
      fruitless = 0;
    }
    ++fruitless;
    activate_changed(s);  // the undone moves' tasks are looked at again
    frozen_[trail_anchors_[static_cast<std::size_t>(hi - 1)]] = 1;
  }
}

}  // namespace cellsched::ga
