// Continuous collision checking between the robots' timelines (MODEL.md §3): each robot's cycle
// [0, T] is a sequence of intervals (dwells, moves, the final rest); a collision is a pair of
// intervals, one per robot, that overlap for a positive time during which the robots' capsules
// come closer than the clearance. The fast check sweeps both timelines and certifies each
// overlapping interval pair by conservative advancement with per-move, per-link speed bounds
// (precomputed, with static poses, mid-move poses and the static contact table); a
// dense-sampling oracle serves the tests and benchmarks.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "cellsched/schedule.hpp"

namespace cellsched {

/// The fast check reports contact for gaps below this (metres above the clearance); MODEL.md §3
/// allows up to 1 mm.
inline constexpr double kContactTolerance = 0.999e-3;

/// One interval of a robot's timeline. `from == to`: the robot stands still at that node (a dwell
/// or the final rest); otherwise it moves from node `from` to node `to` (joints linear in time).
/// Nodes use the RobotTables numbering (task·8 + config, home = N·8).
struct TimelineInterval {
  double start = 0.0;  ///< seconds from the cycle start
  double end = 0.0;    ///< seconds; end > start (zero-length intervals are left out)
  int from = 0;        ///< node at `start`
  int to = 0;          ///< node at `end`

  bool is_static() const noexcept { return from == to; }
  bool operator==(const TimelineInterval&) const = default;
};

/// A robot's timeline: its positive-length intervals in time order, covering [0, T].
using Timeline = std::vector<TimelineInterval>;

/// A collision: indices of the interval of each robot in their timelines.
using IntervalPair = std::pair<int, int>;

/// Cycle time t_β of a tour given as visit nodes (Eq. 4, dwells included); the arithmetic is the
/// same as compute_times(), so the results agree to the last bit.
double tour_cycle_time(const Problem& problem, int robot, std::span<const int> nodes);

/// Appends the timeline of a robot that visits `nodes` in order (closing the tour) and rests at
/// the first node until `cycle_time` (T); with no node it rests at its home pose over [0, T].
/// Returns t_β.
double append_timeline(const Problem& problem, int robot, std::span<const int> nodes,
                       double cycle_time, Timeline& out);

/// Timelines of every robot of a schedule (visit nodes taken from the tours, times recomputed).
std::vector<Timeline> build_timelines(const Problem& problem, const Schedule& s);

/// Distances between the link segments of two arms (polylines of link points): entry 5·i + j is
/// the distance of segment i of `a` and segment j of `b`. The vectorised kernel of the check.
std::array<double, std::size_t{kLinks} * kLinks> link_pair_distances(const std::array<Vec3, kLinkPoints>& a,
                                                        const std::array<Vec3, kLinkPoints>& b);

struct CollisionModel;

/// Instruction-set levels of the vectorised collision kernels (x86-64 baseline SSE2,
/// x86-64-v3 with AVX2 and FMA, x86-64-v4 with AVX-512).
enum class SimdLevel { kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };
/// The widest level this CPU supports; the checker's default.
SimdLevel best_simd_level() noexcept;

/// Counts collisions n_coll between the robots of a decoded schedule (MODEL.md §3). Built once
/// from a Problem (link points per node, per-move speed bounds and mid-move link points, the
/// static contact table); const and thread-safe afterwards. Keeps a reference to the Problem.
class CollisionChecker {
 public:
  explicit CollisionChecker(const Problem& problem);
  /// Uses the kernels of `level` (tests and benchmarks); throws std::invalid_argument when the CPU
  /// lacks it.
  CollisionChecker(const Problem& problem, SimdLevel level);
  ~CollisionChecker();
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  /// Number of collisions over all robot pairs of the schedule in [0, T].
  int count(const Schedule& s) const;
  /// Number of colliding interval pairs between robot `a` on timeline `ta` and robot `b` on `tb`.
  /// When `pairs` is given, the colliding pairs are appended to it.
  int count(int a, std::span<const TimelineInterval> ta, int b,
            std::span<const TimelineInterval> tb, std::vector<IntervalPair>* pairs = nullptr) const;

  /// Bound on the speed (m/s) of any point of each link of `robot` during the move between two
  /// valid task nodes (links 0…4: column, shoulder, upper arm, forearm, tool), as the check uses it.
  std::array<double, kLinks> link_speed_bounds(int robot, int from_node, int to_node) const;

  /// World link points P0…P5 of `robot` at time t of interval `iv`, as the check computes them
  /// (its own forward kinematics; tests compare it with kinematics' link_points).
  std::array<Vec3, kLinkPoints> link_points_at(int robot, const TimelineInterval& iv,
                                               double t) const;

  const Problem& problem() const noexcept { return problem_; }
  SimdLevel simd_level() const noexcept { return level_; }

 private:
  const Problem& problem_;
  std::unique_ptr<CollisionModel> model_;
  SimdLevel level_;
};

/// One overlapping interval pair as the dense oracle saw it.
struct DenseOverlap {
  IntervalPair pair;  ///< interval indices
  double min_gap;     ///< smallest sampled distance minus clearance (m); sampling stops early
                      ///< once it falls below the requested extra clearance
};

/// What the dense oracle found between two robots.
struct DenseCollisionResult {
  Timeline timeline_a;                 ///< intervals of the first robot
  Timeline timeline_b;                 ///< intervals of the second robot
  std::vector<IntervalPair> pairs;     ///< colliding interval pairs, in (i, j) order
  std::vector<DenseOverlap> overlaps;  ///< every overlapping pair; with extra clearance e' ≥ the
                                       ///< requested one, pair p collides iff min_gap < e'
};

/// Slow, obviously-right oracle: samples every overlapping interval pair of robots `a` and `b`
/// every `dt` seconds (both ends included; once when both robots stand still), places the arms by
/// forward kinematics, and tests all capsule pairs against clearance + `extra_clearance`.
DenseCollisionResult collisions_dense(const Problem& problem, const Schedule& s, int a, int b,
                                      double dt, double extra_clearance);
/// Number of collisions over all robot pairs found by the dense oracle.
int count_collisions_dense(const Problem& problem, const Schedule& s, double dt,
                           double extra_clearance);

}  // namespace cellsched
