// Robots against static obstacles (MODEL.md §3a). Per (interval, obstacle) and per link (1…4; the
// base column is refused on load where it touches one): conservative advancement around the
// midpoint t of a window [a, b]. With gap g at t and the link's speed bound V, the link cannot
// touch in [t − g/V, t + g/V]; the uncovered sides become windows. A gap below the tolerance is a
// contact, so each step certifies at least tolerance / V and the search ends. A move's answer
// depends only on its two nodes, so it is computed once and kept in a byte per node pair.
#include "cellsched/collision_obstacles.hpp"

#include <algorithm>
#include <limits>

namespace cellsched {

namespace {

static_assert(kObstacleTolerance == kContactTolerance);
static_assert(kMaxObstacles < 255);
/// Memo tables larger than this (all robots) are not kept: such cells compute every interval.
constexpr std::size_t kMaxMemoBytes = std::size_t{256} << 20;
/// Bound on the rounding error of a computed gap (m), taken off before certifying a window.
constexpr double kGapSlack = 1e-8;
/// Windows the advancement keeps at once: each is at most half its parent, see MODEL.md §3.
constexpr int kMaxWindows = 256;

struct Window {
  double a, b;
};

/// Gap of link l at time t of interval iv (link points by the check's kinematics).
double link_gap_at(const CollisionChecker& checker, const Environment& env, const RobotModel& model,
                   int robot, const TimelineInterval& iv, int o, int l, double t) {
  const std::array<Vec3, kLinkPoints> p = checker.link_points_at(robot, iv, t);
  return env.link_gap(o, l, {p[l], p[l + 1], model.link_radius[l]});
}

}  // namespace

ObstacleChecker::ObstacleChecker(const Problem& problem, const CollisionChecker& checker)
    : problem_(problem), checker_(checker) {
  const Cell& cell = problem.cell();
  clearance_ = cell.collision.clearance;
  n_nodes_ = problem.n_tasks() * kConfigs + 1;
  const std::size_t entries = static_cast<std::size_t>(n_nodes_) * n_nodes_;
  if (entries * cell.robots.size() > kMaxMemoBytes) return;
  for (std::size_t b = 0; b < cell.robots.size(); ++b) {
    memo_.push_back(std::make_unique<std::atomic<std::uint8_t>[]>(entries));
    for (std::size_t i = 0; i < entries; ++i) memo_.back()[i].store(0, std::memory_order_relaxed);
  }
}

ObstacleChecker::~ObstacleChecker() = default;

bool ObstacleChecker::touches(int robot, const TimelineInterval& iv, int o,
                              double* t_contact) const {
  const Environment& env = problem_.cell().environment;
  const RobotModel& model = problem_.cell().robots[robot].model;
  if (iv.is_static()) {
    const std::array<Vec3, kLinkPoints> p = checker_.link_points_at(robot, iv, iv.start);
    const bool hit = env.arm_gap(o, p, model.link_radius) - clearance_ < kContactTolerance;
    if (hit && t_contact) *t_contact = iv.start;
    return hit;
  }
  const std::array<double, kLinks> speed = checker_.link_speed_bounds(robot, iv.from, iv.to);
  for (int l = 1; l < kLinks; ++l) {
    Window stack[kMaxWindows];
    int top = 0;
    stack[top++] = {iv.start, iv.end};
    while (top > 0) {
      const Window w = stack[--top];
      const double t = 0.5 * (w.a + w.b);
      const double gap = link_gap_at(checker_, env, model, robot, iv, o, l, t) - clearance_;
      if (gap < kContactTolerance) {
        if (t_contact) *t_contact = t;
        return true;
      }
      if (!(speed[l] > 0) || gap == std::numeric_limits<double>::infinity()) continue;
      const double r = (gap - kGapSlack) / speed[l];
      if (top + 2 > kMaxWindows) {  // never: depth-first, each window at most half its parent
        if (t_contact) *t_contact = t;
        return true;
      }
      if (t - r > w.a) stack[top++] = {w.a, t - r};
      if (t + r < w.b) stack[top++] = {t + r, w.b};
    }
  }
  return false;
}

int ObstacleChecker::interval_count(int robot, int from, int to) const {
  std::atomic<std::uint8_t>* entry =
      memo_.empty() ? nullptr : &memo_[robot][static_cast<std::size_t>(from) * n_nodes_ + to];
  if (entry) {
    const std::uint8_t known = entry->load(std::memory_order_relaxed);
    if (known) return known - 1;
  }
  // Every interval between the same nodes is the same motion shifted in time (MODEL.md §2).
  const double tau = from == to ? 1.0 : problem_.robot(robot).tau(from, to);
  const TimelineInterval iv{0.0, tau, from, to};
  int n = 0;
  for (int o = 0; o < problem_.cell().environment.count(); ++o) n += touches(robot, iv, o);
  if (entry) entry->store(static_cast<std::uint8_t>(n + 1), std::memory_order_relaxed);
  return n;
}

int ObstacleChecker::count(int robot, std::span<const TimelineInterval> timeline) const {
  int n = 0;
  for (const TimelineInterval& iv : timeline) n += interval_count(robot, iv.from, iv.to);
  return n;
}

}  // namespace cellsched
