// Robots against static obstacles (MODEL.md §3a). Per (interval, obstacle) and per link (1…4; the
// base column is refused on load where it touches one): conservative advancement around the
// midpoint t of a window [a, b]. With gap g at t and the link's speed bound V, the link cannot
// touch in [t − g/V, t + g/V]; the uncovered sides become windows. A gap below the tolerance is a
// contact, so each step certifies at least tolerance / V and the search ends. A move's answer
// depends only on its two nodes, so it is computed once and kept in a byte per node pair.
#include "cellsched/collision_obstacles.hpp"

#include <algorithm>
#include <cmath>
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

}  // namespace

ObstacleChecker::ObstacleChecker(const Problem& problem, const CollisionChecker& checker)
    : problem_(problem), checker_(checker) {
  const Cell& cell = problem.cell();
  clearance_ = cell.collision.clearance;
  n_nodes_ = problem.n_tasks() * kConfigs + 1;
  const Environment& env = cell.environment;
  for (int o = 0; o < env.count(); ++o) {
    bound_centre_.push_back(Vec3::Zero());
    bound_axis_.push_back({Vec3::Zero(), Vec3::Zero(), 0.0});
    bound_radius_.push_back(std::numeric_limits<double>::infinity());
    if (o == static_cast<int>(env.obstacles.size())) continue;  // the floor: no bound
    const Obstacle& ob = env.obstacles[o];
    bound_centre_.back() = ob.pose.translation();
    if (ob.kind == ShapeKind::capsule || ob.kind == ShapeKind::cylinder)
      bound_axis_.back() = {ob.pose * Vec3(0, 0, -0.5 * ob.length),
                            ob.pose * Vec3(0, 0, 0.5 * ob.length), ob.radius};
    switch (ob.kind) {
      case ShapeKind::box: bound_radius_.back() = 0.5 * ob.size.norm(); break;
      case ShapeKind::sphere: bound_radius_.back() = ob.radius; break;
      case ShapeKind::capsule: bound_radius_.back() = 0.5 * ob.length + ob.radius; break;
      case ShapeKind::cylinder:
        bound_radius_.back() = std::hypot(0.5 * ob.length, ob.radius);
        break;
      case ShapeKind::mesh:
        bound_centre_.back() =
            ob.pose * Vec3(0.5 * (ob.mesh->min_corner() + ob.mesh->max_corner()));
        bound_radius_.back() = 0.5 * (ob.mesh->max_corner() - ob.mesh->min_corner()).norm();
        break;
    }
  }
  const std::size_t entries = static_cast<std::size_t>(n_nodes_) * n_nodes_;
  if (entries * cell.robots.size() > kMaxMemoBytes) return;
  for (std::size_t b = 0; b < cell.robots.size(); ++b) {
    memo_.push_back(std::make_unique<std::atomic<std::uint8_t>[]>(entries));
    for (std::size_t i = 0; i < entries; ++i) memo_.back()[i].store(0, std::memory_order_relaxed);
  }
}

ObstacleChecker::~ObstacleChecker() = default;

bool ObstacleChecker::link_touches(int robot, const TimelineInterval& iv, int o, int l,
                                   double speed, double* t_contact) const {
  const Environment& env = problem_.cell().environment;
  const RobotModel& model = problem_.cell().robots[robot].model;
  Window stack[kMaxWindows];
  int top = 0;
  stack[top++] = {iv.start, iv.end};
  while (top > 0) {
    const Window w = stack[--top];
    const double t = 0.5 * (w.a + w.b);
    const std::array<Vec3, kLinkPoints> p = checker_.link_points_at(robot, iv, t);
    const Capsule c{p[l], p[l + 1], model.link_radius[l]};
    // A lower bound certifies a shorter span, which is safe; contact is decided on the exact gap.
    double gap = lower_gap(o, c);
    if (gap < kContactTolerance) gap = env.link_gap(o, l, c) - clearance_;
    if (gap < kContactTolerance || top + 2 > kMaxWindows) {  // the latter never happens: depth
      if (t_contact) *t_contact = t;                         // first, each window at most half
      return true;
    }
    if (!(speed > 0) || gap == std::numeric_limits<double>::infinity()) continue;
    const double r = (gap - kGapSlack) / speed;
    if (t - r > w.a) stack[top++] = {w.a, t - r};
    if (t + r < w.b) stack[top++] = {t + r, w.b};
  }
  return false;
}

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
  for (int l = 1; l < kLinks; ++l)
    if (link_touches(robot, iv, o, l, speed[l], t_contact)) return true;
  return false;
}

double ObstacleChecker::lower_gap(int o, const Capsule& c) const noexcept {
  const Capsule& axis = bound_axis_[o];
  const double d = axis.radius > 0
                       ? segment_distance(axis.a, axis.b, c.a, c.b) - axis.radius
                       : point_segment_distance(bound_centre_[o], c.a, c.b) - bound_radius_[o];
  return d - c.radius - clearance_;
}

bool ObstacleChecker::grid_clears(
    int o, int l, const std::array<std::array<Vec3, kLinkPoints>, kGridSamples>& grid,
    double radius, double sweep) const noexcept {
  const Environment& env = problem_.cell().environment;
  // Sample k at the centre of the k-th of kGridSamples equal cells: its gap g holds the link
  // clear of the obstacle over the cell (half-width h) when g − V·h ≥ tolerance.
  sweep += kGapSlack;
  for (const std::array<Vec3, kLinkPoints>& p : grid) {
    const Capsule c{p[l], p[l + 1], radius};
    const double lower = lower_gap(o, c);
    if (lower - sweep >= kContactTolerance) continue;
    if (env.link_gap(o, l, c) - clearance_ - sweep < kContactTolerance) return false;
  }
  return true;
}

int ObstacleChecker::move_count(int robot, const TimelineInterval& iv) const {
  const Environment& env = problem_.cell().environment;
  const RobotModel& model = problem_.cell().robots[robot].model;
  const std::array<double, kLinks> speed = checker_.link_speed_bounds(robot, iv.from, iv.to);
  const double half = 0.5 * (iv.end - iv.start);
  // The first step of every pair's advancement, shared: one sample at the mid-time.
  const std::array<Vec3, kLinkPoints> p = checker_.link_points_at(robot, iv, iv.start + half);
  // Pairs it leaves open try a grid of kGridSamples instants next, also shared (taken once per
  // move, when the first pair needs it), before their own advancement.
  std::array<std::array<Vec3, kLinkPoints>, kGridSamples> grid;
  bool have_grid = false;
  int n = 0;
  for (int o = 0; o < env.count(); ++o) {
    for (int l = 1; l < kLinks; ++l) {
      const Capsule c{p[l], p[l + 1], model.link_radius[l]};
      const double sweep = speed[l] * half + kGapSlack;
      // A sphere or axis about the obstacle bounds its gap from below: no exact distance for far
      // pairs.
      const double lower = lower_gap(o, c);
      if (lower - sweep >= kContactTolerance) continue;
      // The exact gap only where the bound cannot exclude contact at this very instant; otherwise
      // the advancement (on lower bounds first, too) settles the pair.
      const double gap = lower < kContactTolerance ? env.link_gap(o, l, c) - clearance_ : lower;
      if (gap - sweep >= kContactTolerance) continue;
      if (gap >= kContactTolerance) {
        if (!have_grid) {
          for (int k = 0; k < kGridSamples; ++k)
            grid[k] =
                checker_.link_points_at(robot, iv, iv.start + (2 * k + 1) * half / kGridSamples);
          have_grid = true;
        }
        if (grid_clears(o, l, grid, model.link_radius[l], speed[l] * half / kGridSamples)) continue;
      }
      if (gap < kContactTolerance || link_touches(robot, iv, o, l, speed[l], nullptr)) {
        ++n;
        break;
      }
    }
  }
  return n;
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
  if (from == to) {
    for (int o = 0; o < problem_.cell().environment.count(); ++o) n += touches(robot, iv, o);
  } else {
    n = move_count(robot, iv);
  }
  if (entry) entry->store(static_cast<std::uint8_t>(n + 1), std::memory_order_relaxed);
  return n;
}

int ObstacleChecker::count(int robot, std::span<const TimelineInterval> timeline) const {
  int n = 0;
  for (const TimelineInterval& iv : timeline) n += interval_count(robot, iv.from, iv.to);
  return n;
}

}  // namespace cellsched
