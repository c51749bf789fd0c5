// Reproducible random cells (MODEL.md §2 tasks, §8 config): rejection sampling of task poses on a
// decimal grid until both robots reach each one.
#include "cellsched/generate.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "cellsched/error.hpp"

namespace cellsched {

namespace {

/// Grid of sampled positions: 0.1 mm (positions are integers in these units).
constexpr double kPositionsPerMetre = 1e4;
/// Grid of sampled angles: 0.01° (angles are integers in these units).
constexpr int kAngleUnitsPerDegree = 100;
/// A task counts as reachable only with some valid configuration this far inside every joint
/// limit, so that rounding in a reloaded config cannot make it unreachable.
constexpr double kLimitMargin = 1e-6;  // rad
/// Sampling gives up after this many rejected poses per task (a layout bug, not bad input).
constexpr int kMaxAttemptsPerTask = 100000;

/// A robot of a layout: name, built-in model, base position and yaw.
struct Placement {
  const char* name;
  const char* model;
  std::array<double, 3> xyz;
  double yaw_deg;
};

/// A two-robot layout: two placed robots and the task box, in grid units of 0.1 mm.
struct Layout {
  const char* name;
  std::array<Placement, 2> robots;
  std::array<long long, 3> box_lo;
  std::array<long long, 3> box_hi;
};

// Boxes chosen so that most samples are reachable by both robots (see tests/test_generate.cpp).
// Tools point down within kGenerateMaxTiltDeg, yaw random; collision and search options default.
constexpr std::array<Layout, 3> kLayouts = {{
    // Two PUMA 560s 1.2 m apart facing each other, tasks in their shared workspace.
    {"facing",
     {{{"left", "puma560", {0.0, 0.0, 0.0}, 0.0}, {"right", "puma560", {1.2, 0.0, 0.0}, 180.0}}},
     {3500, -5000, 2000},
     {8500, 5000, 7000}},
    // Two PUMA 560s 1.0 m apart along y, both facing +x, tasks in front of them.
    {"side-by-side",
     {{{"left", "puma560", {0.0, 0.5, 0.0}, 0.0}, {"right", "puma560", {0.0, -0.5, 0.0}, 0.0}}},
     {3000, -3000, 2000},
     {6500, 3000, 7000}},
    // An ABB IRB 2400 and a KUKA KR 6 R700 facing each other over a shared workspace.
    {"mixed",
     {{{"irb2400", "abb_irb2400", {0.0, 0.0, 0.0}, 0.0},
       {"kr6", "kuka_kr6_r700", {1.4, 0.0, 0.0}, 180.0}}},
     {7000, -3000, 1000},
     {10500, 3000, 6000}},
}};

/// Layouts of M PUMA 560s (generate_m_robot_plan).
constexpr std::array<const char*, 2> kMRobotLayouts = {"line", "ring"};

/// Task box (grid units); a task in it needs every robot of must_reach and min_reach robots in all.
struct Region {
  std::array<long long, 3> lo, hi;
  std::uint8_t must_reach = 0;
  int min_reach = 0;
};

/// Placed robots and task regions; a task's region is drawn uniformly where there are several.
struct Plan {
  std::vector<Robot> robots;
  std::vector<Region> regions;
};

/// Spacing of the line layout's bases (m).
constexpr double kLineSpacing = 1.0;
/// Neighbour distance the ring layout's radius aims at (m); the radius is at least kRingMinRadius.
constexpr double kRingSpacing = 0.84;
constexpr double kRingMinRadius = 0.6;
/// Tasks keep this far from every base's axis horizontally (column radius 0.1 m and a margin).
constexpr double kColumnKeepout = 0.15;

/// Uniform integer in [0, n) from the raw generator, by rejection (no modulo bias, no reliance on
/// the standard library's distributions, whose output is implementation-defined).
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t limit = kMax - kMax % n;  // a multiple of n
  for (;;) {
    const std::uint64_t x = rng();
    if (x < limit) return x % n;
  }
}

/// Uniform integer in [lo, hi].
long long uniform_int(std::mt19937_64& rng, long long lo, long long hi) {
  return lo + static_cast<long long>(uniform_below(rng, static_cast<std::uint64_t>(hi - lo) + 1));
}

/// Angle in degrees from grid units, computed as the JSON reader will compute it from the text.
double grid_deg(long long units) { return static_cast<double>(units) / kAngleUnitsPerDegree; }

/// Some valid configuration keeps every joint at least kLimitMargin inside its limits.
bool reachable_with_margin(const Robot& r, const Task& t) {
  const IkSolutions s = ik(r.model, task_in_base(r, t));
  for (int k = 0; k < kConfigs; ++k) {
    if (!s.valid[k]) continue;
    bool inside = true;
    for (int j = 0; j < kJoints; ++j)
      inside = inside && s.joints[k][j] >= r.model.joint_min[j] + kLimitMargin &&
               s.joints[k][j] <= r.model.joint_max[j] - kLimitMargin;
    if (inside) return true;
  }
  return false;
}

/// Tool orientation: roll = 180° + a, pitch = b with the tool axis within the tilt cone
/// (its angle from straight down is acos(cos a · cos b)), yaw uniform in [−180°, 180°).
Vec3 sample_rpy_deg(std::mt19937_64& rng) {
  const long long max_tilt = static_cast<long long>(kGenerateMaxTiltDeg) * kAngleUnitsPerDegree;
  const double cos_max_tilt = std::cos(kGenerateMaxTiltDeg * kDegToRad);
  long long a = 0, b = 0;
  do {
    a = uniform_int(rng, -max_tilt, max_tilt);
    b = uniform_int(rng, -max_tilt, max_tilt);
  } while (std::cos(grid_deg(a) * kDegToRad) * std::cos(grid_deg(b) * kDegToRad) < cos_max_tilt);
  const long long half_turn = 180LL * kAngleUnitsPerDegree;
  const long long yaw = uniform_int(rng, -half_turn, half_turn - 1);
  return {grid_deg(half_turn + a), grid_deg(b), grid_deg(yaw)};
}

/// A built-in model at a base position, turned by `yaw` (rad) about z.
Robot place(const std::string& name, const char* model, const Vec3& xyz, double yaw) {
  Robot r;
  r.name = name;
  r.model = *builtin_model(model);
  r.base = make_pose(xyz, Vec3(0, 0, yaw));
  return r;
}

/// A yaw (rad) whose rotation reads back as itself, so the config reloads the base bit for bit.
double stable_yaw(double yaw) {
  for (int i = 0; i < 8; ++i) {
    const double back = rpy_from_rotation(make_pose(Vec3::Zero(), Vec3(0, 0, yaw)).linear()).z();
    if (back == yaw) break;
    yaw = back;
  }
  return yaw;
}

/// Metres on the 0.1 mm grid (never −0, which the config would spell "-0.0").
double grid_m(double m) { return std::round(m * kPositionsPerMetre) / kPositionsPerMetre + 0.0; }

/// Grid units of a position (m).
long long units(double m) { return std::llround(m * kPositionsPerMetre); }

/// A box around (x, y) with half-widths hx, hy, from 0.2 m to 0.6 m high.
Region box_around(double x, double y, double hx, double hy, std::uint8_t must, int min_reach) {
  return {
      {units(x - hx), units(y - hy), 2000}, {units(x + hx), units(y + hy), 6000}, must, min_reach};
}

/// A two-robot layout as a plan: its robots and one box both must reach.
Plan fixed_plan(const Layout& l) {
  Plan plan;
  for (const Placement& p : l.robots)
    plan.robots.push_back(
        place(p.name, p.model, {p.xyz[0], p.xyz[1], p.xyz[2]}, p.yaw_deg * kDegToRad));
  plan.regions.push_back({l.box_lo, l.box_hi, 0b11, 0});
  return plan;
}

/// `line`: M arms along x facing +y; between each two neighbours a box both must reach.
Plan line_plan(int m) {
  Plan plan;
  for (int i = 0; i < m; ++i) {
    const double x = grid_m((i - (m - 1) / 2.0) * kLineSpacing);
    plan.robots.push_back(place("arm" + std::to_string(i + 1), "puma560", {x, 0, 0},
                                stable_yaw(std::numbers::pi / 2)));
  }
  for (int i = 0; i + 1 < m; ++i) {
    const double x = (i - (m - 2) / 2.0) * kLineSpacing;
    plan.regions.push_back(box_around(x, 0.45, 0.2, 0.2, static_cast<std::uint8_t>(3u << i), 0));
  }
  return plan;
}

/// `ring`: M arms around the origin facing in; a box in front of each, and the middle (two reach).
Plan ring_plan(int m) {
  const double pi = std::numbers::pi;
  const double radius = std::max(kRingMinRadius, kRingSpacing / 2 / std::sin(pi / m));
  Plan plan;
  for (int i = 0; i < m; ++i) {
    long long yaw = std::llround(360.0 * kAngleUnitsPerDegree * i / m);  // 0.01° units
    if (yaw > 180LL * kAngleUnitsPerDegree) yaw -= 360LL * kAngleUnitsPerDegree;
    const double phi = pi + 2 * pi * i / m;  // robot 0 at −x, facing +x
    const Vec3 xyz(grid_m(radius * std::cos(phi)), grid_m(radius * std::sin(phi)), 0);
    plan.robots.push_back(place("arm" + std::to_string(i + 1), "puma560", xyz,
                                stable_yaw(grid_deg(yaw) * kDegToRad)));
    const double front = radius - 0.45;
    plan.regions.push_back(box_around(front * std::cos(phi), front * std::sin(phi), 0.15, 0.15,
                                      static_cast<std::uint8_t>(1u << i), 1));
  }
  const Region middle = box_around(0, 0, 0.75 * radius, 0.75 * radius, 0, 2);
  for (int i = 0; i < m; ++i) plan.regions.push_back(middle);
  return plan;
}

/// The plan of a layout; InputError for an unknown layout or a robot count it does not take.
Plan make_plan(const GenerateSpec& spec) {
  if (spec.robots < kMinRobots || spec.robots > kMaxRobots)
    throw InputError("generate: --robots must be in [" + std::to_string(kMinRobots) + ", " +
                     std::to_string(kMaxRobots) + "], got " + std::to_string(spec.robots));
  if (spec.layout == "line") return line_plan(spec.robots);
  if (spec.layout == "ring") return ring_plan(spec.robots);
  for (const Layout& l : kLayouts) {
    if (spec.layout != l.name) continue;
    if (spec.robots != 2)
      throw InputError("generate: layout \"" + spec.layout + "\" has two robots, got --robots " +
                       std::to_string(spec.robots) + " (line and ring take " +
                       std::to_string(kMinRobots) + " to " + std::to_string(kMaxRobots) + ")");
    return fixed_plan(l);
  }
  std::string known;
  for (const std::string& l : generate_layouts()) known += (known.empty() ? "" : ", ") + l;
  throw InputError("generate: unknown layout \"" + spec.layout + "\" (known: " + known + ")");
}

/// Bit mask of the robots that reach t with margin and whose base columns it keeps clear of.
std::uint8_t reach_mask(const std::vector<Robot>& robots, const Task& t) {
  for (const Robot& r : robots) {
    const Vec3 d = t.xyz - r.base.translation();
    if (std::hypot(d.x(), d.y()) < kColumnKeepout) return 0;
  }
  std::uint8_t mask = 0;
  for (std::size_t b = 0; b < robots.size(); ++b)
    if (reachable_with_margin(robots[b], t)) mask |= static_cast<std::uint8_t>(1u << b);
  return mask;
}

/// Whether the robots of `mask` reach a task sampled in `region` as the region asks.
bool region_accepts(const Region& region, std::uint8_t mask) {
  return mask != 0 && (mask & region.must_reach) == region.must_reach &&
         std::popcount(mask) >= region.min_reach;
}

/// Draws each task's region (if several), then poses until one is accepted; returns the reachers.
std::vector<std::uint8_t> sample_tasks(Cell& cell, const Plan& plan, int n_points,
                                       std::uint64_t seed, const std::string& layout_name) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> reach;
  cell.tasks.reserve(static_cast<std::size_t>(n_points));
  for (int i = 0; i < n_points; ++i) {
    const Region& region = plan.regions.size() == 1
                               ? plan.regions[0]
                               : plan.regions[uniform_below(rng, plan.regions.size())];
    Task t;
    t.id = i + 1;
    std::uint8_t mask = 0;
    bool accepted = false;
    for (int attempt = 0; attempt < kMaxAttemptsPerTask && !accepted; ++attempt) {
      for (int axis = 0; axis < 3; ++axis)
        t.xyz[axis] = static_cast<double>(uniform_int(rng, region.lo[axis], region.hi[axis])) /
                      kPositionsPerMetre;
      t.rpy = sample_rpy_deg(rng) * kDegToRad;
      mask = reach_mask(cell.robots, t);
      accepted = region_accepts(region, mask);
    }
    if (!accepted)
      throw std::runtime_error("generate: layout \"" + layout_name +
                               "\" found no task its robots reach in " +
                               std::to_string(kMaxAttemptsPerTask) + " samples");
    cell.tasks.push_back(t);
    reach.push_back(mask);
  }
  return reach;
}

/// Seed offset of the robot-specific tasks' stream (apart from the poses', which it leaves alone).
constexpr std::uint64_t kEligibilityStream = 0x9e3779b97f4a7c15ULL;

/// Makes round(share·N) random tasks robot-specific, each to a random robot among its reachers.
void make_robot_specific(Cell& cell, const std::vector<std::uint8_t>& reach, double share,
                         std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ kEligibilityStream);
  const std::size_t n = cell.tasks.size();
  const auto k = static_cast<std::size_t>(std::llround(share * static_cast<double>(n)));
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  for (std::size_t i = 0; i < k; ++i) {
    std::swap(order[i], order[i + uniform_below(rng, n - i)]);
    const std::size_t p = order[i];
    auto pick = static_cast<int>(uniform_below(rng, std::popcount(reach[p])));
    for (int b = 0; b < kMaxRobots; ++b) {
      if (!((reach[p] >> b) & 1u) || pick-- > 0) continue;
      cell.tasks[p].allowed = static_cast<std::uint8_t>(1u << b);
      break;
    }
  }
}

/// The shortest decimal that reads back as x.
std::string shortest(double x) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

/// The cell's name: layout, robot count (line and ring), N, seed and share of specific tasks.
std::string cell_name(int n_points, std::uint64_t seed, const GenerateSpec& spec, bool m_layout) {
  std::string name = "generated-" + spec.layout;
  if (m_layout) name += "-M" + std::to_string(spec.robots);
  name += "-N" + std::to_string(n_points) + "-seed" + std::to_string(seed);
  if (spec.eligibility > 0) name += "-eligibility" + shortest(spec.eligibility);
  if (spec.obstacles > 0) name += "-obstacles" + std::to_string(spec.obstacles);
  return name;
}

/// Whether every task stays reachable (an allowed robot, a configuration no obstacle blocks) and
/// no base column touches an obstacle (MODEL.md §3a: what the config reader refuses).
bool environment_fits(const Cell& cell) {
  const Environment& env = cell.environment;
  constexpr double kMargin = 0.01;  // keep the columns and poses 1 cm clear
  for (const Robot& r : cell.robots) {
    const auto p = link_points(r.model, r.home);
    const Capsule column{r.base * p[0], r.base * p[1], r.model.link_radius[0]};
    for (int o = 0; o < env.count(); ++o)
      if (env.link_gap(o, 0, column) < kMargin) return false;
  }
  for (const Task& t : cell.tasks) {
    bool reached = false;
    for (std::size_t b = 0; b < cell.robots.size() && !reached; ++b) {
      if (!t.allows(static_cast<int>(b))) continue;
      const Robot& r = cell.robots[b];
      const IkSolutions s = ik(r.model, task_in_base(r, t));
      for (int k = 0; k < kConfigs && !reached; ++k) {
        if (!s.valid[k]) continue;
        std::array<Vec3, kLinkPoints> pts = link_points(r.model, s.joints[k]);
        for (Vec3& x : pts) x = r.base * x;
        reached = env.blocking(pts, r.model.link_radius, kMargin) < 0;
      }
    }
    if (!reached) return false;
  }
  return true;
}

/// `generate --obstacles K`: a table under the tasks (lowered until it fits), then K − 1 posts
/// drawn on it (each redrawn up to 50 times until it fits, else left out); own random stream.
void add_obstacles(Cell& cell, int k, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x6f627374616c6573ULL);
  Vec3 lo = Vec3::Constant(1e9), hi = -lo;
  for (const Task& t : cell.tasks) lo = lo.cwiseMin(t.xyz), hi = hi.cwiseMax(t.xyz);
  Obstacle table;
  table.name = "table";
  table.kind = ShapeKind::box;
  const double top0 = grid_m(lo.z() - 0.2);
  for (int step = 0; step < 40; ++step) {
    const double shrink = 1.0 - 0.02 * step;  // also narrower, away from the columns
    const Vec3 half(0.5 * (hi.x() - lo.x()) * shrink + 0.05,
                    0.5 * (hi.y() - lo.y()) * shrink + 0.05, 0.025);
    const double top = grid_m(top0 - 0.005 * step);
    table.size = Vec3(grid_m(2 * half.x()), grid_m(2 * half.y()), 0.05);
    table.pose = make_pose(
        Vec3(grid_m(0.5 * (lo.x() + hi.x())), grid_m(0.5 * (lo.y() + hi.y())), grid_m(top - 0.025)),
        Vec3::Zero());
    cell.environment.obstacles = {table};
    if (environment_fits(cell)) break;
    cell.environment.obstacles.clear();
  }
  if (cell.environment.obstacles.empty()) return;
  const double top = table.pose.translation().z() + 0.025;
  for (int post = 1; post < k; ++post) {
    for (int attempt = 0; attempt < 50; ++attempt) {
      Obstacle o;
      o.name = "post" + std::to_string(post);
      o.kind = ShapeKind::cylinder;
      o.radius = grid_m(0.02 + 0.03 * static_cast<double>(uniform_below(rng, 100)) / 100);
      o.length = grid_m(0.1 + 0.3 * static_cast<double>(uniform_below(rng, 100)) / 100);
      const double x =
          table.pose.translation().x() +
          table.size.x() * (static_cast<double>(uniform_below(rng, 1000)) / 1000 - 0.5);
      const double y =
          table.pose.translation().y() +
          table.size.y() * (static_cast<double>(uniform_below(rng, 1000)) / 1000 - 0.5);
      o.pose = make_pose(Vec3(grid_m(x), grid_m(y), grid_m(top + 0.5 * o.length)), Vec3::Zero());
      cell.environment.obstacles.push_back(o);
      if (environment_fits(cell)) break;
      cell.environment.obstacles.pop_back();
    }
  }
}

}  // namespace

std::vector<std::string> generate_layouts() {
  std::vector<std::string> out;
  out.reserve(kLayouts.size() + kMRobotLayouts.size());
  for (const Layout& l : kLayouts) out.emplace_back(l.name);
  for (const char* l : kMRobotLayouts) out.emplace_back(l);
  return out;
}

Cell generate_cell(int n_points, std::uint64_t seed, const GenerateSpec& spec) {
  if (n_points < kGenerateMinPoints || n_points > kGenerateMaxPoints)
    throw InputError("generate: the number of points must be in [" +
                     std::to_string(kGenerateMinPoints) + ", " +
                     std::to_string(kGenerateMaxPoints) + "], got " + std::to_string(n_points));
  if (!(spec.eligibility >= 0.0 && spec.eligibility <= 1.0))
    throw InputError("generate: --eligibility must be a share in [0, 1], got " +
                     shortest(spec.eligibility));
  if (spec.obstacles < 0 || spec.obstacles > kGenerateMaxObstacles)
    throw InputError("generate: --obstacles must be in [0, " +
                     std::to_string(kGenerateMaxObstacles) + "], got " +
                     std::to_string(spec.obstacles));
  Plan plan = make_plan(spec);
  Cell cell;
  cell.name = cell_name(n_points, seed, spec, spec.layout == "line" || spec.layout == "ring");
  cell.robots = std::move(plan.robots);
  const std::vector<std::uint8_t> reach = sample_tasks(cell, plan, n_points, seed, spec.layout);
  if (spec.eligibility > 0) make_robot_specific(cell, reach, spec.eligibility, seed);
  if (spec.obstacles > 0) add_obstacles(cell, spec.obstacles, seed);
  return cell;
}

Cell generate_cell(int n_points, std::uint64_t seed, const std::string& layout) {
  return generate_cell(n_points, seed, GenerateSpec{layout, kMinRobots, 0.0, 0});
}

}  // namespace cellsched
