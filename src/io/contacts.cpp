#include "contacts.hpp"

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>

#include "cellsched/collision.hpp"
#include "cellsched/collision_obstacles.hpp"
#include "cellsched/timeline.hpp"

namespace cellsched::io {

namespace {

using nlohmann::json;

/// Sampling step for the instant of a robot–robot contact (s): within the ±1 ms of MODEL.md §8.
constexpr double kContactStep = 5e-4;

/// An instant of contact of two intervals' overlap: the first sample closer than the tolerance,
/// else the closest sample (a contact shorter than the step).
double robot_contact_time(const CollisionChecker& checker, int a, const TimelineInterval& ia, int b,
                          const TimelineInterval& ib, double clearance) {
  const double lo = std::max(ia.start, ib.start), hi = std::min(ia.end, ib.end);
  const auto& ra = checker.problem().cell().robots[a].model.link_radius;
  const auto& rb = checker.problem().cell().robots[b].model.link_radius;
  double best = lo, least = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>((hi - lo) / kContactStep) + 1;
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(hi, lo + k * kContactStep);
    const auto d =
        link_pair_distances(checker.link_points_at(a, ia, t), checker.link_points_at(b, ib, t));
    for (int i = 0; i < kLinks; ++i)
      for (int j = 0; j < kLinks; ++j) {
        const double gap = d[static_cast<std::size_t>(i * kLinks + j)] - ra[i] - rb[j] - clearance;
        if (gap < least) least = gap, best = t;
      }
    if (least < kContactTolerance) break;
  }
  return best;
}

}  // namespace

json contacts_json(const Problem& problem, const Schedule& schedule,
                   const BatchEvaluator* evaluator) {
  const Cell& cell = problem.cell();
  json out = json::array();
  if (!cell.collision.enabled) return out;
  std::unique_ptr<CollisionChecker> own_checker;
  std::unique_ptr<ObstacleChecker> own_obstacles;
  const bool reuse = evaluator && evaluator->collision_checker() &&
                     (cell.environment.empty() || evaluator->obstacle_checker());
  if (!reuse) {
    own_checker = std::make_unique<CollisionChecker>(problem);
    if (!cell.environment.empty())
      own_obstacles = std::make_unique<ObstacleChecker>(problem, *own_checker);
  }
  const CollisionChecker& checker = reuse ? *evaluator->collision_checker() : *own_checker;
  const ObstacleChecker* obstacles = reuse ? evaluator->obstacle_checker() : own_obstacles.get();
  const std::vector<Timeline> tl = build_timelines(problem, schedule);
  const int m = problem.n_robots();
  for (int a = 0; a < m; ++a)
    for (int b = a + 1; b < m; ++b) {
      std::vector<IntervalPair> pairs;
      checker.count(a, tl[a], b, tl[b], &pairs);
      for (const IntervalPair& p : pairs)
        out.push_back({{"robots", {cell.robots[a].name, cell.robots[b].name}},
                       {"obstacle", nullptr},
                       {"intervals", {p.first, p.second}},
                       {"t_s", robot_contact_time(checker, a, tl[a][p.first], b, tl[b][p.second],
                                                  cell.collision.clearance)}});
    }
  for (int b = 0; b < m && obstacles; ++b)
    for (std::size_t i = 0; i < tl[b].size(); ++i) {
      // The memoised count first: most intervals touch nothing.
      if (obstacles->interval_count(b, tl[b][i].from, tl[b][i].to) == 0) continue;
      for (int o = 0; o < cell.environment.count(); ++o) {
        double t = tl[b][i].start;
        if (!obstacles->touches(b, tl[b][i], o, &t)) continue;
        out.push_back({{"robots", {cell.robots[b].name}},
                       {"obstacle", cell.environment.name(o)},
                       {"intervals", {i}},
                       {"t_s", t}});
      }
    }
  return out;
}

}  // namespace cellsched::io
