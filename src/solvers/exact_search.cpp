// The enumeration of MODEL.md §7: task splits opened in increasing relaxed bound, each split's tour
// pairs in increasing T (exact_tours.hpp), merged best-first; M > 2 robots: the same over
// partitions (exact_multi.hpp). The relaxed search stops at the first schedule (T*); the exact one
// counts collisions until no unchecked schedule can beat the best one.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include <tbb/task_arena.h>

#include "cellsched/parallel.hpp"
#include "exact_detail.hpp"
#include "exact_multi.hpp"
#include "exact_robots.hpp"
#include "exact_tours.hpp"

namespace cellsched::exact::detail {

namespace {

/// Pairs whose collisions are counted in one parallel batch.
constexpr std::size_t kPairBatch = 256;
/// Collision counts capped below this (count_batch); from it on every collision is counted.
constexpr int kMaxCollisionCap = 64;

Schedule make_schedule(const Problem& problem, const std::uint8_t* tour0, int m0,
                       const std::uint8_t* tour1, int m1) {
  Schedule s;
  s.tours.resize(2);
  for (int i = 0; i < m0; ++i)
    s.tours[0].visits.push_back({tour0[i] / kConfigs, tour0[i] % kConfigs, 0.0});
  for (int i = 0; i < m1; ++i)
    s.tours[1].visits.push_back({tour1[i] / kConfigs, tour1[i] % kConfigs, 0.0});
  compute_times(problem, s);
  return s;
}

int count_unreachable(const Schedule& s) {
  int u = 0;
  for (const RobotTour& t : s.tours) u += static_cast<int>(t.unreachable_tasks.size());
  return u;
}

/// Whether a schedule has been checked yet; the first one checked attains T*.
bool have_relaxed(const Result& result) noexcept { return result.schedules_checked > 0; }

/// The free-running schedule of a schedule with waits (MODEL.md §3b): the same visits, no waits.
Schedule free_running(const Problem& problem, Schedule s) {
  for (RobotTour& t : s.tours)
    for (Visit& v : t.visits) v.wait = 0.0;
  s.waits_given = false;
  s.priority.clear();
  compute_times(problem, s);
  return s;
}

/// Counts a checked schedule: the first attains T*, one of lower E becomes the best. `wait` mode:
/// `s` holds its waits, and `free` is it without them (its T is the step's relaxed T).
void check(double penalty, const Schedule& s, int collisions, Incumbent& best, Result& result,
           const Schedule* free = nullptr) {
  if (!have_relaxed(result)) {
    result.relaxed_schedule = free ? *free : s;
    result.relaxed_optimum = result.relaxed_schedule.cycle_time();
  }
  ++result.schedules_checked;
  const double e = objective(penalty, s, collisions);
  if (e < best.objective * (1 - kObjectiveTolerance)) {
    best.objective = e;
    best.schedule = s;
    best.collisions = collisions;
  }
}

struct Split {
  double bound;
  std::uint32_t set0;
};

/// The splits with a finite bound max(f_0(S), f_1(S̄)), in increasing bound, and T_drop.
struct SplitOrder {
  std::vector<Split> splits;
  double t_drop = kInf;  ///< bound on T of schedules that give a robot a task it cannot reach
};

SplitOrder order_splits(const HeldKarp& hk0, const HeldKarp& hk1, std::uint32_t full) {
  SplitOrder order;
  // T_drop is finite only when some task is reachable by one robot only.
  const bool all_shared = (hk0.reachable_mask() & hk1.reachable_mask()) == full;
  for (std::uint32_t s0 = 1; s0 < full; ++s0) {
    const std::uint32_t s1 = full ^ s0;
    const double bound = std::max(hk0.tour_time(s0), hk1.tour_time(s1));
    if (bound < kInf) order.splits.push_back({lower(bound), s0});
    if (!all_shared) {
      const double drop = std::max(hk0.tour_time(s0 & hk0.reachable_mask()),
                                   hk1.tour_time(s1 & hk1.reachable_mask()));
      order.t_drop = std::min(order.t_drop, lower(drop));
    }
  }
  std::sort(order.splits.begin(), order.splits.end(), [](const Split& a, const Split& b) {
    return a.bound != b.bound ? a.bound < b.bound : a.set0 < b.set0;
  });
  return order;
}

/// One step: the next tour (T = t) of robot b in one split, paired with every tour the other
/// robot has given there.
struct Step {
  std::size_t index = 0;         ///< the split's stream
  std::size_t bytes_before = 0;  ///< its memory before the step
  double t = 0.0;
  int b = 0;
  int m_new = 0, m_old = 0;  ///< tour sizes of robot b and of the other
  const std::vector<std::uint8_t>* others = nullptr;
  std::size_t n_old = 0, n_pairs = 0;
  double key = kInf;  ///< the split's key after the step
};

/// Best-first merge of the splits' pair streams; a split opens when the least key reaches it.
class PairSearch {
 public:
  PairSearch(const Problem& problem, const HeldKarp& hk0, const HeldKarp& hk1,
             std::vector<Split> splits)
      : problem_(problem),
        hk0_(hk0),
        hk1_(hk1),
        full_(bit(problem.n_tasks()) - 1),
        splits_(std::move(splits)) {}

  /// Opens the splits due; returns the least T of any pair not yet given (+inf: none left).
  double open_splits() {
    while (true) {
      const double closed_key = next_split_ < splits_.size() ? splits_[next_split_].bound : kInf;
      const double open_key = open_.empty() ? kInf : open_.front().key;
      if (!(closed_key <= open_key && closed_key < kInf)) return std::min(closed_key, open_key);
      open_next();
    }
  }
  /// Takes the next tour of the split with the least key (one must be open).
  Step take();
  /// The schedule of one pair of the step.
  Schedule pair_schedule(const Step& step, std::size_t pair) const {
    const std::uint8_t* mine = &rotations_[(pair / step.n_old) * step.m_new];
    const std::uint8_t* theirs = &(*step.others)[(pair % step.n_old) * step.m_old];
    return step.b == 0 ? make_schedule(problem_, mine, step.m_new, theirs, step.m_old)
                       : make_schedule(problem_, theirs, step.m_old, mine, step.m_new);
  }
  /// Keeps the step's tours and sets its key; the memory follows.
  void finish(Step& step);
  /// Puts the split back in the queue, or drops it when it has nothing left.
  void requeue(const Step& step);
  std::size_t memory() const noexcept { return memory_; }
  /// Writes the counters and the peak memory into the result.
  void report(Result& result) const {
    result.partitions_opened = partitions_opened_;
    result.tours_enumerated = tours_enumerated_;
    result.search_memory_bytes = std::max(peak_memory_, memory_);
  }

 private:
  struct Open {
    double key;
    std::size_t index;
  };

  void open_next();
  void push(double key, std::size_t index) {
    open_.push_back({key, index});
    std::push_heap(open_.begin(), open_.end(), LeastKeyFirst{});
  }

  const Problem& problem_;
  const HeldKarp& hk0_;
  const HeldKarp& hk1_;
  std::uint32_t full_;
  std::vector<Split> splits_;
  std::size_t next_split_ = 0;
  std::vector<std::unique_ptr<SplitStream>> streams_;
  std::vector<Open> open_;
  std::vector<std::uint8_t> rotations_;
  std::size_t memory_ = 0;
  std::size_t peak_memory_ = 0;
  std::uint64_t partitions_opened_ = 0;
  std::uint64_t tours_enumerated_ = 0;
};

void PairSearch::open_next() {
  const Split& sp = splits_[next_split_];
  streams_.push_back(std::make_unique<SplitStream>(problem_, hk0_, hk1_, sp.set0, full_ ^ sp.set0));
  const double key = streams_.back()->key();
  memory_ += streams_.back()->memory_bytes();
  if (key < kInf) {
    push(key, streams_.size() - 1);
  } else {
    streams_.back().reset();
  }
  ++next_split_;
  ++partitions_opened_;
}

Step PairSearch::take() {
  std::pop_heap(open_.begin(), open_.end(), LeastKeyFirst{});
  Step step;
  step.index = open_.back().index;
  open_.pop_back();
  SplitStream& split = *streams_[step.index];
  step.bytes_before = split.memory_bytes();
  step.b = split.advance(rotations_, step.t);
  ++tours_enumerated_;
  step.m_new = split.size(step.b);
  step.m_old = split.size(1 - step.b);
  step.others = &split.seen(1 - step.b);
  const std::size_t n_new = rotations_.size() / step.m_new;
  step.n_old = step.others->size() / step.m_old;
  step.n_pairs = n_new * step.n_old;
  return step;
}

void PairSearch::finish(Step& step) {
  SplitStream& split = *streams_[step.index];
  split.keep(step.b, rotations_);
  step.key = split.key();
  memory_ += split.memory_bytes() - step.bytes_before;  // capacities only grow
  peak_memory_ = std::max(peak_memory_, memory_);
}

void PairSearch::requeue(const Step& step) {
  if (step.key < kInf) {
    push(step.key, step.index);
  } else {
    memory_ -= streams_[step.index]->memory_bytes();
    streams_[step.index].reset();
  }
}

/// The exact search over a Search (PairSearch, MultiSearch): steps until a collision-free
/// schedule, a proof of optimality or a limit.
template <class Search>
class ExactSearch {
 public:
  using Step = decltype(std::declval<Search&>().take());

  ExactSearch(const SearchInput& in, const CollisionCount& collisions, const Coordinate& coordinate,
              const CappedCount& capped, SearchEnd start, Search& search, Result& result)
      : in_(in),
        collisions_(collisions),
        coordinate_(coordinate),
        capped_(capped),
        penalty_(in.problem.cell().collision.penalty),
        result_(result),
        end_(std::move(start)),
        search_(search),
        arena_(in.threads) {}

  SearchEnd run();

 private:
  struct StepEnd {
    bool found = false;        ///< a collision-free schedule: the optimum
    bool out_of_time = false;  ///< the budget ran out between batches
  };

  /// The wall-time or the work budget ran out (the work one only between batches, so a thread
  /// count never changes where it stops).
  bool over_budget() const {
    return (in_.budget_s > 0 && seconds_since(in_.t0) > in_.budget_s) ||
           (in_.max_schedules > 0 && result_.schedules_checked >= in_.max_schedules);
  }
  std::optional<StopReason> stop_before_step(double lower_bound) const;
  StepEnd check_pairs(const Step& step);
  /// Builds the schedules of pairs [first, first + count) and counts their collisions, in parallel.
  void count_batch(const Step& step, std::size_t first, std::size_t count);
  /// Checks the batch in order; true at its first collision-free schedule (`wait` mode: the
  /// first whose E with waits is the step's T, which no unchecked schedule can beat).
  bool take_batch(const Step& step);

  const SearchInput& in_;
  const CollisionCount& collisions_;
  const Coordinate& coordinate_;  ///< `wait` mode: chooses the waits; else empty
  const CappedCount& capped_;     ///< counts up to a limit (optional; not in `wait` mode)
  double penalty_;
  Result& result_;
  SearchEnd end_;
  Search& search_;
  tbb::task_arena arena_;
  std::vector<Schedule> batch_;
  std::vector<int> batch_collisions_;
};

template <class Search>
SearchEnd ExactSearch<Search>::run() {
  while (true) {
    end_.lower_bound = search_.open_splits();
    if (const std::optional<StopReason> stop = stop_before_step(end_.lower_bound)) {
      result_.stop = *stop;
      break;
    }
    Step step = search_.take();
    const StepEnd checked = check_pairs(step);
    search_.finish(step);
    if (checked.out_of_time) {
      result_.stop = StopReason::budget;
      break;
    }
    if (checked.found) {
      // Every unchecked schedule has T ≥ t, and this one is collision-free with T = t.
      end_.lower_bound = std::min(step.t, end_.best.schedule.cycle_time());
      result_.stop = StopReason::optimal;
      break;
    }
    search_.requeue(step);
  }
  search_.report(result_);
  return std::move(end_);
}

template <class Search>
std::optional<StopReason> ExactSearch<Search>::stop_before_step(double lower_bound) const {
  if (lower_bound == kInf) return StopReason::exhausted;
  if (!have_relaxed(result_)) return std::nullopt;  // T* is always found first
  if (end_.best.objective <= lower_bound * (1 + kObjectiveTolerance)) return StopReason::optimal;
  if (over_budget()) return StopReason::budget;
  if (search_.memory() > in_.memory_limit) return StopReason::memory;
  return std::nullopt;
}

template <class Search>
typename ExactSearch<Search>::StepEnd ExactSearch<Search>::check_pairs(const Step& step) {
  StepEnd out;
  for (std::size_t first = 0; first < step.n_pairs && !out.found; first += kPairBatch) {
    // A step can pair one tour with many; the budget is checked between batches. Stopping here
    // keeps the bound: every schedule with T below this step's t was checked before it.
    if (have_relaxed(result_) && over_budget()) {
      out.out_of_time = true;
      break;
    }
    count_batch(step, first, std::min(kPairBatch, step.n_pairs - first));
    out.found = take_batch(step);
  }
  return out;
}

template <class Search>
void ExactSearch<Search>::count_batch(const Step& step, std::size_t first, std::size_t count) {
  batch_.resize(count);
  batch_collisions_.assign(count, 0);
  // The best E as of this batch (take_batch changes it only after the batch): with k collisions
  // a schedule whose E would reach it cannot be taken, so counting stops at the least such k.
  const double best = end_.best.objective;
  arena_.execute([&] {
    parallel_for_index(std::size_t{0}, count, [&](std::size_t k) {
      Schedule& s = batch_[k];
      s = search_.pair_schedule(step, first + k);
      if (coordinate_) {
        batch_collisions_[k] = coordinate_(s);
        return;
      }
      int cap = 1;
      while (capped_ && cap < kMaxCollisionCap && objective(penalty_, s, cap) < best) ++cap;
      batch_collisions_[k] = capped_ && cap < kMaxCollisionCap ? capped_(s, cap) : collisions_(s);
    });
  });
}

template <class Search>
bool ExactSearch<Search>::take_batch(const Step& step) {
  for (std::size_t k = 0; k < batch_.size(); ++k) {
    if (!coordinate_) {
      check(penalty_, batch_[k], batch_collisions_[k], end_.best, result_);
      if (batch_collisions_[k] == 0) return true;
      continue;
    }
    if (!have_relaxed(result_)) {
      const Schedule free = free_running(in_.problem, batch_[k]);
      check(penalty_, batch_[k], batch_collisions_[k], end_.best, result_, &free);
    } else {
      check(penalty_, batch_[k], batch_collisions_[k], end_.best, result_);
    }
    // Waits only add time: every unchecked schedule has E ≥ its relaxed T ≥ step.t.
    if (objective(penalty_, batch_[k], batch_collisions_[k]) <= step.t * (1 + kObjectiveTolerance))
      return true;
  }
  return false;
}

/// The relaxed search over a Search: its first schedule attains T*.
template <class Search>
SearchEnd relaxed_over(Search& search, double penalty, SearchEnd end, Result& result) {
  while (true) {
    end.lower_bound = search.open_splits();
    if (end.lower_bound == kInf) {
      result.stop = StopReason::exhausted;
      break;
    }
    auto step = search.take();
    const bool found = step.n_pairs > 0;  // the first schedule, collisions ignored, attains T*
    if (found) check(penalty, search.pair_schedule(step, 0), 0, end.best, result);
    search.finish(step);
    if (found) {
      end.lower_bound = std::min(step.t, end.best.schedule.cycle_time());
      result.stop = StopReason::optimal;
      break;
    }
    search.requeue(step);
  }
  search.report(result);
  return end;
}

/// Least positive cycle time of any schedule: a positive T needs a dwell or a tour of two or more
/// visits, whose moves take at least 2·τ between two of its tasks (τ is a metric on joint vectors).
double positive_cycle_floor(const Problem& problem) {
  double floor = kInf;
  for (int p = 0; p < problem.n_tasks(); ++p)
    if (problem.dwell(p) > 0) floor = std::min(floor, problem.dwell(p));
  const int nodes = problem.n_tasks() * kConfigs;
  for (int b = 0; b < problem.n_robots(); ++b) {
    const RobotTables& t = problem.robot(b);
    for (int u = 0; u < nodes; ++u)
      for (int v = 0; v < nodes; ++v)
        if (u / kConfigs != v / kConfigs && t.valid[u] && t.valid[v])
          floor = std::min(floor, 2 * t.tau(u, v));
  }
  return floor;
}

/// e^ct·max(T_drop, least positive T): E of every schedule that gives a task to a robot that
/// cannot reach it, those of T = 0 having E_max (MODEL.md §4).
double drop_bound(const Problem& problem, double t_drop) {
  if (!(t_drop < kInf)) return kInf;
  return std::exp(problem.cell().collision.penalty) *
         lower(std::max(t_drop, positive_cycle_floor(problem)));
}

/// e^ct times the least cycle time of a tour that uses a move the tables leave out: E of every
/// schedule with one, as it touches an obstacle (MODEL.md §7, obstacles); +inf: none left out.
double excluded_bound(const SearchInput& in) {
  double floor = kInf;
  for (const HeldKarp& h : in.hk) floor = std::min(floor, h.excluded_floor());
  if (!(floor < kInf)) return kInf;
  return std::exp(in.problem.cell().collision.penalty) * lower(floor);
}

/// M > 2 robots: the subset DP over robots, and e^ct·T_drop where some robot misses a task.
struct RobotBounds {
  RobotDp dp;
  double penalised_bound = kInf;
};

RobotBounds robot_bounds(const SearchInput& in) {
  const int n = in.problem.n_tasks();
  RobotBounds out{robot_dp(in.hk, n, false, in.threads)};
  std::uint32_t shared = bit(n) - 1;
  for (const HeldKarp& h : in.hk) shared &= h.reachable_mask();
  if (shared != bit(n) - 1) {
    // T_drop: schedules that give a task to a robot that cannot reach it drop it from the tour.
    out.penalised_bound = drop_bound(in.problem, robot_dp(in.hk, n, true, in.threads).optimum);
  }
  return out;
}

}  // namespace

double objective(double penalty, const Schedule& s, int collisions) {
  return penalised_objective(penalty, collisions + count_unreachable(s), s.cycle_time());
}

SearchEnd search_relaxed(const SearchInput& in, Result& result) {
  const double penalty = in.problem.cell().collision.penalty;
  SearchEnd end;
  if (in.problem.n_robots() > 2) {
    const RobotBounds bounds = robot_bounds(in);
    end.penalised_bound = std::min(bounds.penalised_bound, excluded_bound(in));
    MultiSearch search(in.problem, in.hk, bounds.dp);
    return relaxed_over(search, penalty, std::move(end), result);
  }
  SplitOrder order = order_splits(in.hk0, in.hk1, bit(in.problem.n_tasks()) - 1);
  end.penalised_bound = std::min(drop_bound(in.problem, order.t_drop), excluded_bound(in));
  PairSearch search(in.problem, in.hk0, in.hk1, std::move(order.splits));
  return relaxed_over(search, penalty, std::move(end), result);
}

SearchEnd search_exact(const SearchInput& in, const CollisionCount& collisions,
                       const Coordinate& coordinate, Incumbent best, Result& result,
                       const CappedCount& capped) {
  SearchEnd start;
  start.best = std::move(best);
  if (in.problem.n_robots() > 2) {
    const RobotBounds bounds = robot_bounds(in);
    start.penalised_bound = std::min(bounds.penalised_bound, excluded_bound(in));
    MultiSearch search(in.problem, in.hk, bounds.dp);
    return ExactSearch<MultiSearch>(in, collisions, coordinate, capped, std::move(start), search,
                                    result)
        .run();
  }
  SplitOrder order = order_splits(in.hk0, in.hk1, bit(in.problem.n_tasks()) - 1);
  start.penalised_bound = std::min(drop_bound(in.problem, order.t_drop), excluded_bound(in));
  PairSearch search(in.problem, in.hk0, in.hk1, std::move(order.splits));
  return ExactSearch<PairSearch>(in, collisions, coordinate, capped, std::move(start), search,
                                 result)
      .run();
}

}  // namespace cellsched::exact::detail
