// The objective E = exp(ct·(n_coll + n_obst + n_unreach))·T of whole populations at once (MODEL.md
// §4).
#pragma once

#include <array>
#include <memory>
#include <span>

#include "cellsched/schedule.hpp"

namespace cellsched {

/// What one evaluation yields.
struct Evaluation {
  double objective = 0.0;                             ///< E
  double cycle_time = 0.0;                            ///< T
  std::array<double, kMaxRobots> robot_cycle_time{};  ///< t_β (0 past the cell's robots)
  int collisions = 0;                                 ///< n_coll
  int obstacle_collisions = 0;                        ///< n_obst (MODEL.md §3a)
  int unreachable = 0;                                ///< n_unreach

  /// n_coll + n_obst + n_unreach, the count in E's exponent.
  int penalties() const noexcept { return collisions + obstacle_collisions + unreachable; }
  /// Σ_β t_β over the cell's robots (entries past them are 0), in robot order.
  double robot_time_sum() const noexcept {
    double sum = 0.0;
    for (double t : robot_cycle_time) sum += t;
    return sum;
  }
};

/// Largest objective ever reported: E saturates here rather than overflow (MODEL.md §4).
inline constexpr double kMaxObjective = 1e300;

/// E = exp(ct·penalties)·T (Eq. 7), saturated at kMaxObjective; exactly T without penalties.
double penalised_objective(double penalty, int penalties, double cycle_time) noexcept;

class CollisionChecker;
class ObstacleChecker;

/// Const, thread-safe evaluator over a shared Problem.
class BatchEvaluator {
 public:
  /// Checks collisions when the cell's collision.enabled says so.
  explicit BatchEvaluator(const Problem& problem);
  /// `check_collisions` false: cycle time and unreachable penalty only.
  BatchEvaluator(const Problem& problem, bool check_collisions);
  ~BatchEvaluator();
  BatchEvaluator(const BatchEvaluator&) = delete;
  BatchEvaluator& operator=(const BatchEvaluator&) = delete;

  /// results[i] = evaluation of chromosomes[i]; the spans have equal length.
  void evaluate(std::span<const Chromosome> chromosomes, std::span<Evaluation> results) const;
  Evaluation evaluate(const Chromosome& c) const;
  /// Evaluates a schedule, times recomputed from its visits (bit for bit evaluate(c) on decode(c)).
  Evaluation evaluate(const Schedule& s) const;
  /// As evaluate(s), but robot–robot collisions are counted only up to `collision_limit` (≥ 1):
  /// exact where fewer, else exactly that many (the sweep stops there), so E is then a lower
  /// bound. For searches that refuse a schedule with that many collisions whatever their number.
  /// `wait` mode (waits not given): every collision counted, as evaluate(s).
  Evaluation evaluate(const Schedule& s, int collision_limit) const;
  /// As evaluate(s), and in `wait` mode (waits not given) writes the chosen waits into s, which
  /// then has them as given; times recomputed either way.
  Evaluation coordinate(Schedule& s) const;

  const Problem& problem() const noexcept { return problem_; }
  /// `coordination.mode` is `wait` and collisions are checked: waits are inserted (MODEL.md §3b).
  bool waits() const noexcept { return wait_; }
  bool checks_collisions() const noexcept { return check_collisions_; }
  /// Its robot–robot check (null when not checking collisions) and its memoised obstacle check
  /// (null without obstacles), for callers that need more than counts (io::contacts_json).
  const CollisionChecker* collision_checker() const noexcept { return collision_.get(); }
  const ObstacleChecker* obstacle_checker() const noexcept { return obstacles_.get(); }
  /// penalised_objective with the cell's ct, for penalties = n_coll + n_obst + n_unreach.
  double objective(double cycle_time, int penalties) const noexcept;

 private:
  Evaluation evaluate_two(const Chromosome& c) const;   ///< the paper's chromosome, two robots
  Evaluation evaluate_many(const Chromosome& c) const;  ///< robot genes, M > 2 robots
  /// E of a schedule with its times (and waits) set; collision_limit > 0: count_up_to it.
  Evaluation evaluate_timed(const Schedule& timed, int collision_limit) const;

 public:
  struct Workspace;  ///< per-thread buffers

 private:
  /// The collision tail of both chromosome paths: robots 0…m−1's timelines from ws.nodes, every
  /// pair counted once, then the obstacles (`wait` mode: count_with_waits in the order the
  /// priority genes give).
  void count_collisions(Workspace& ws, int m, std::span<const std::uint8_t> priority,
                        Evaluation& e) const;
  /// `wait` mode: timelines with waits from the workspace's visit nodes, T and n_coll on them.
  void count_with_waits(Workspace& ws, Evaluation& e) const;

  const Problem& problem_;
  bool check_collisions_;
  bool has_dwell_ = false;                       ///< some task has a dwell time
  bool wait_ = false;                            ///< `wait` mode with collisions checked
  std::unique_ptr<CollisionChecker> collision_;  ///< only when checking collisions
  std::unique_ptr<ObstacleChecker> obstacles_;   ///< only when checking a cell with obstacles
};

}  // namespace cellsched
