// Private to src/solvers/exact*.cpp: what the Held–Karp tables (exact_tables.cpp), the
// enumeration (exact_search.cpp) and the entry points (exact.cpp) share.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <vector>

#include "cellsched/clock.hpp"
#include "cellsched/solvers/exact.hpp"

namespace cellsched::exact::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr float kInfF = std::numeric_limits<float>::infinity();
/// Relative tolerance when comparing objectives that went through different summation orders.
inline constexpr double kObjectiveTolerance = 1e-12;

using cellsched::Clock;
using cellsched::seconds_since;

constexpr std::uint32_t bit(int i) noexcept { return std::uint32_t{1} << i; }

/// A single-precision value turned into a lower bound on the exact one.
constexpr double lower(double v) noexcept { return v * (1.0 - kBoundSlack); }

/// Min-heap order on {key, index}: least key on top, ties by index, so enumerations are repeatable.
struct LeastKeyFirst {
  template <class Entry>
  bool operator()(const Entry& a, const Entry& b) const noexcept {
    return a.key != b.key ? a.key > b.key : a.index > b.index;
  }
};

/// E of a schedule with `collisions` collisions: its unreachable tasks count as collisions too.
double objective(double penalty, const Schedule& s, int collisions);

/// The least-E schedule known so far.
struct Incumbent {
  Schedule schedule;
  double objective = kInf;  ///< E; +inf: none yet
  int collisions = 0;
};

/// How a search ended, besides the counters it wrote into the Result.
struct SearchEnd {
  Incumbent best;
  double lower_bound = 0.0;  ///< every unchecked reachable schedule has T at least this (s)
  /// min(e^ct·T_drop, e^ct·the excluded-move floor): E of every schedule with an unreachable task
  /// or a move the tables leave out
  double penalised_bound = kInf;
};

/// What a search works with: the problem, the robots' tables, the run's clock and limits.
struct SearchInput {
  const Problem& problem;
  const std::vector<HeldKarp>& hk;  ///< one per robot
  const HeldKarp& hk0;              ///< hk[0] and hk[1], for the two-robot search
  const HeldKarp& hk1;
  Clock::time_point t0;      ///< start of the run (the budget counts from here)
  double budget_s;           ///< 0 = none
  std::uint64_t max_schedules;  ///< schedules checked before StopReason::budget; 0 = none
  std::size_t memory_limit;  ///< bytes of search state allowed besides the tables
  int threads;
};

/// The relaxed search: the splits (M > 2: partitions) in increasing bound until the first
/// schedule (T*).
SearchEnd search_relaxed(const SearchInput& in, Result& result);
/// `wait` mode (MODEL.md §3b, §7): chooses a schedule's priority order and waits, writes them into
/// it, and returns its collisions (robots and obstacles) on the timelines with waits.
using Coordinate = std::function<int(Schedule&)>;

/// min(collisions(s), limit) for limit ≥ 1, found faster (stopping at the `limit`-th contact).
/// Optional.
using CappedCount = std::function<int(const Schedule&, int limit)>;

/// The exact search: schedules in increasing T, collisions counted (`wait` mode: `coordinate`
/// given, each schedule with its waits), from the incumbent `best` on. With `capped` (not in
/// `wait` mode), a schedule's collisions are counted only up to the least k that would put its E
/// at or above the best E so far: with k or more it cannot become the best, so results and
/// counters are those of counting every collision.
SearchEnd search_exact(const SearchInput& in, const CollisionCount& collisions,
                       const Coordinate& coordinate, Incumbent best, Result& result,
                       const CappedCount& capped = {});

}  // namespace cellsched::exact::detail
