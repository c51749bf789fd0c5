// Reproducible random cells (MODEL.md §2 tasks, §8 config): rejection sampling of task poses on a
// decimal grid until both robots reach each one.
#include "cellsched/generate.hpp"

#include <array>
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

/// A layout: two placed robots and the task box, in grid units of 0.1 mm.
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

const Layout& find_layout(const std::string& name) {
  for (const Layout& l : kLayouts)
    if (name == l.name) return l;
  std::string known;
  for (const Layout& l : kLayouts) known += std::string(known.empty() ? "" : ", ") + l.name;
  throw InputError("generate: unknown layout \"" + name + "\" (known: " + known + ")");
}

}  // namespace

std::vector<std::string> generate_layouts() {
  std::vector<std::string> out;
  out.reserve(kLayouts.size());
  for (const Layout& l : kLayouts) out.emplace_back(l.name);
  return out;
}

Cell generate_cell(int n_points, std::uint64_t seed, const std::string& layout_name) {
  if (n_points < kGenerateMinPoints || n_points > kGenerateMaxPoints)
    throw InputError("generate: the number of points must be in [" +
                     std::to_string(kGenerateMinPoints) + ", " +
                     std::to_string(kGenerateMaxPoints) + "], got " + std::to_string(n_points));
  const Layout& layout = find_layout(layout_name);

  Cell cell;
  cell.name =
      "generated-" + layout_name + "-N" + std::to_string(n_points) + "-seed" + std::to_string(seed);
  for (const Placement& p : layout.robots) {
    Robot r;
    r.name = p.name;
    r.model = *builtin_model(p.model);
    r.base = make_pose({p.xyz[0], p.xyz[1], p.xyz[2]}, Vec3(0, 0, p.yaw_deg) * kDegToRad);
    cell.robots.push_back(std::move(r));
  }

  std::mt19937_64 rng(seed);
  cell.tasks.reserve(static_cast<std::size_t>(n_points));
  for (int i = 0; i < n_points; ++i) {
    Task t;
    t.id = i + 1;
    bool accepted = false;
    for (int attempt = 0; attempt < kMaxAttemptsPerTask && !accepted; ++attempt) {
      for (int axis = 0; axis < 3; ++axis)
        t.xyz[axis] =
            static_cast<double>(uniform_int(rng, layout.box_lo[axis], layout.box_hi[axis])) /
            kPositionsPerMetre;
      t.rpy = sample_rpy_deg(rng) * kDegToRad;
      accepted = true;
      for (const Robot& r : cell.robots) accepted = accepted && reachable_with_margin(r, t);
    }
    if (!accepted)
      throw std::runtime_error("generate: layout \"" + layout_name +
                               "\" found no task reachable by both robots in " +
                               std::to_string(kMaxAttemptsPerTask) + " samples");
    cell.tasks.push_back(t);
  }
  return cell;
}

}  // namespace cellsched
