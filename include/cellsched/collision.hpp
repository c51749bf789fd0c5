// Continuous collision checking between the robots' timelines (MODEL.md §3): the sweep certified
// by conservative advancement, and the dense-sampling oracle of the tests and benchmarks.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "cellsched/schedule.hpp"
#include "cellsched/timeline.hpp"

namespace cellsched {

/// The fast check reports contact for gaps below this (m above the clearance; MODEL.md §3: ≤ 1 mm).
inline constexpr double kContactTolerance = 0.999e-3;

/// A collision: indices of the interval of each robot in their timelines.
using IntervalPair = std::pair<int, int>;

/// Distances of link segment i of arm `a` and j of arm `b` (entry 5·i + j), by the check's kernel.
std::array<double, std::size_t{kLinks} * kLinks> link_pair_distances(
    const std::array<Vec3, kLinkPoints>& a, const std::array<Vec3, kLinkPoints>& b);

struct CollisionModel;

/// Instruction-set levels of the kernels: x86-64 (SSE2), x86-64-v3 (AVX2, FMA), -v4 (AVX-512).
enum class SimdLevel { baseline = 0, avx2 = 1, avx512 = 2 };
/// The widest level this CPU supports; the checker's default.
SimdLevel best_simd_level() noexcept;

/// Counts collisions n_coll (MODEL.md §3); built once per Problem (kept by reference), then const.
class CollisionChecker {
 public:
  explicit CollisionChecker(const Problem& problem);
  /// Uses the kernels of `level`; std::invalid_argument when the CPU lacks it.
  CollisionChecker(const Problem& problem, SimdLevel level);
  ~CollisionChecker();
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  /// Number of collisions over all robot pairs of the schedule in [0, T].
  int count(const Schedule& s) const;
  /// Colliding interval pairs of robot `a` on `ta` and `b` on `tb`, appended to `pairs` if given.
  int count(int a, std::span<const TimelineInterval> ta, int b,
            std::span<const TimelineInterval> tb, std::vector<IntervalPair>* pairs = nullptr) const;
  /// min(count(…), limit), stopping once `limit` interval pairs are found in contact (limit ≥ 1).
  int count_up_to(int a, std::span<const TimelineInterval> ta, int b,
                  std::span<const TimelineInterval> tb, int limit) const;
  /// min(count(s), limit) over all robot pairs of the schedule, stopping at `limit`.
  int count_up_to(const Schedule& s, int limit) const;
  /// Whether any interval pair of the two is in contact: count(…) > 0, stopping at the first.
  bool touches(int a, std::span<const TimelineInterval> ta, int b,
               std::span<const TimelineInterval> tb) const;

  /// The check's speed bound (m/s) of each link (column … tool) during a move between task nodes.
  std::array<double, kLinks> link_speed_bounds(int robot, int from_node, int to_node) const;

  /// World link points P0…P5 of `robot` at time t of `iv`, by the check's own forward kinematics.
  std::array<Vec3, kLinkPoints> link_points_at(int robot, const TimelineInterval& iv,
                                               double t) const;

  const Problem& problem() const noexcept { return problem_; }
  SimdLevel simd_level() const noexcept { return level_; }

 private:
  /// The sweep of count and touches: stops once `stop_at` pairs are in contact.
  int sweep(int a, std::span<const TimelineInterval> ta, int b,
            std::span<const TimelineInterval> tb, std::vector<IntervalPair>* pairs,
            int stop_at) const;

  const Problem& problem_;
  std::unique_ptr<CollisionModel> model_;
  SimdLevel level_;
};

/// One overlapping interval pair as the dense oracle saw it.
struct DenseOverlap {
  IntervalPair pair;  ///< interval indices
  double min_gap;     ///< smallest sampled distance minus clearance (m), until below the extra
};

/// What the dense oracle found between two robots.
struct DenseCollisionResult {
  Timeline timeline_a;                 ///< intervals of the first robot
  Timeline timeline_b;                 ///< intervals of the second robot
  std::vector<IntervalPair> pairs;     ///< colliding interval pairs, in (i, j) order
  std::vector<DenseOverlap> overlaps;  ///< every overlapping pair (collides at e' iff min_gap < e')
};

/// Slow oracle: capsules of robots `a`, `b` by kinematics every `dt` s against clearance + extra.
DenseCollisionResult collisions_dense(const Problem& problem, const Schedule& s, int a, int b,
                                      double dt, double extra_clearance);
/// Number of collisions over all robot pairs found by the dense oracle.
int count_collisions_dense(const Problem& problem, const Schedule& s, double dt,
                           double extra_clearance);

}  // namespace cellsched
