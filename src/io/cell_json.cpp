// Cell → config JSON (MODEL.md §8), the inverse of io::parse_cell.
#include "cellsched/io/cell_json.hpp"

#include <cmath>
#include <numbers>
#include <optional>

namespace cellsched::io {

namespace {

using nlohmann::json;

/// The factor io::parse_cell multiplies degrees by; exact_degrees inverts this very product.
/// Most decimal places tried for a short degree value (180° · 10^13 still fits a double's
/// mantissa).
constexpr int kMaxDecimalPlaces = 12;
/// Neighbouring doubles of rad·180/π tried when no short decimal maps back exactly.
constexpr int kMaxUlpSteps = 8;

json vec3_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json degrees_json(const Vec3& rad) {
  return json::array({exact_degrees(rad.x()), exact_degrees(rad.y()), exact_degrees(rad.z())});
}

template <std::size_t N>
json degrees_json(const std::array<double, N>& rad) {
  json out = json::array();
  for (double x : rad) out.push_back(exact_degrees(x));
  return out;
}

/// {"xyz": [3], "rpy_deg": [3]}.
json pose_json(const Pose& p) {
  return {{"xyz", vec3_json(p.translation())},
          {"rpy_deg", degrees_json(rpy_from_rotation(p.linear()))}};
}

bool same_pose(const Pose& a, const Pose& b) { return a.matrix() == b.matrix(); }

bool same_opw(const OpwParameters& a, const OpwParameters& b) {
  return a.a1 == b.a1 && a.a2 == b.a2 && a.b == b.b && a.c1 == b.c1 && a.c2 == b.c2 &&
         a.c3 == b.c3 && a.c4 == b.c4 && a.offsets == b.offsets &&
         a.sign_corrections == b.sign_corrections;
}

json opw_json(const OpwParameters& p) {
  json signs = json::array();
  for (double s : p.sign_corrections) signs.push_back(s);
  return {{"a1", p.a1},
          {"a2", p.a2},
          {"b", p.b},
          {"c1", p.c1},
          {"c2", p.c2},
          {"c3", p.c3},
          {"c4", p.c4},
          {"offsets_deg", degrees_json(p.offsets)},
          {"sign_corrections", signs}};
}

json robot_json(const Robot& r) {
  const RobotModel& m = r.model;
  json out = {{"name", r.name}};

  // The model the reader starts from: the built-in one of that name when the kinematics agree,
  // otherwise an `opw` robot, which must state its limits and speeds.
  std::optional<RobotModel> reference = builtin_model(m.name);
  if (reference && !same_opw(reference->opw, m.opw)) reference.reset();
  if (reference) {
    out["model"] = m.name;
  } else {
    out["opw"] = opw_json(m.opw);
  }

  if (!reference || reference->joint_min != m.joint_min || reference->joint_max != m.joint_max) {
    json limits = json::array();
    for (int j = 0; j < kJoints; ++j)
      limits.push_back({exact_degrees(m.joint_min[j]), exact_degrees(m.joint_max[j])});
    out["joint_limits_deg"] = limits;
  }
  if (!reference || reference->joint_speed != m.joint_speed)
    out["joint_speed_deg_s"] = degrees_json(m.joint_speed);

  const Pose reference_tool = reference ? reference->tool : default_tool();
  if (!same_pose(reference_tool, m.tool)) out["tool"] = pose_json(m.tool);

  const auto reference_radius = reference ? reference->link_radius : RobotModel{}.link_radius;
  if (reference_radius != m.link_radius) {
    json radii = json::array();
    for (double x : m.link_radius) radii.push_back(x);
    out["link_radius_m"] = radii;
  }

  out["base"] = pose_json(r.base);
  if (r.home != Joints{}) out["home_deg"] = degrees_json(r.home);
  return out;
}

json task_json(const Task& t, const Cell& cell) {
  json out = {{"id", t.id},
              {"xyz", vec3_json(t.xyz)},
              {"rpy_deg", degrees_json(t.rpy)},
              {"dwell_s", t.dwell}};
  // tasks[].robots only where some robot of the cell may not do the task.
  const int m = static_cast<int>(cell.robots.size());
  bool all = true;
  for (int b = 0; b < m; ++b) all = all && t.allows(b);
  if (!all) {
    json names = json::array();
    for (int b = 0; b < m; ++b)
      if (t.allows(b)) names.push_back(cell.robots[static_cast<std::size_t>(b)].name);
    out["robots"] = names;
  }
  return out;
}

/// One obstacle entry as the config gives it (MODEL.md §3a).
json obstacle_json(const Obstacle& o) {
  json out = {{"name", o.name}, {"pose", pose_json(o.pose)}};
  switch (o.kind) {
    case ShapeKind::box: out["box"] = {{"size", vec3_json(o.size)}}; break;
    case ShapeKind::sphere: out["sphere"] = {{"radius", o.radius}}; break;
    case ShapeKind::capsule: out["capsule"] = {{"radius", o.radius}, {"length", o.length}}; break;
    case ShapeKind::cylinder: out["cylinder"] = {{"radius", o.radius}, {"length", o.length}}; break;
    case ShapeKind::mesh: out["mesh"] = {{"file", o.mesh_file}, {"scale", o.mesh_scale}}; break;
  }
  if (o.tool_may_touch) out["tool_may_touch"] = true;
  return out;
}

}  // namespace

double exact_degrees(double rad) noexcept {
  const double deg = rad / kDegToRad;
  if (!std::isfinite(deg)) return deg;
  double scale = 1.0;
  for (int places = 0; places <= kMaxDecimalPlaces; ++places, scale *= 10.0) {
    const double candidate = std::round(deg * scale) / scale;
    if (candidate * kDegToRad == rad) return candidate + 0.0;  // + 0.0: no "-0" in files
  }
  // No short decimal: the neighbouring double that maps back exactly, else the one that maps
  // closest (deg·(π/180) skips some doubles, so an exact one need not exist).
  double best = deg, best_error = std::abs(deg * kDegToRad - rad);
  double up = deg, down = deg;
  for (int step = 0; step < kMaxUlpSteps && best_error > 0; ++step) {
    up = std::nextafter(up, INFINITY);
    down = std::nextafter(down, -INFINITY);
    for (double candidate : {up, down}) {
      const double error = std::abs(candidate * kDegToRad - rad);
      if (error < best_error) {
        best = candidate;
        best_error = error;
      }
    }
  }
  return best;
}

nlohmann::json cell_to_json(const Cell& cell) {
  json robots = json::array();
  for (const Robot& r : cell.robots) robots.push_back(robot_json(r));
  json tasks = json::array();
  for (const Task& t : cell.tasks) tasks.push_back(task_json(t, cell));
  json out = {{"name", cell.name},
              {"robots", robots},
              {"tasks", tasks},
              {"collision",
               {{"enabled", cell.collision.enabled},
                {"penalty", cell.collision.penalty},
                {"clearance_m", cell.collision.clearance}}}};
  // Only cells with obstacles or a floor have the keys, so other cells keep their hash (§9).
  if (!cell.environment.obstacles.empty()) {
    json obstacles = json::array();
    for (const Obstacle& o : cell.environment.obstacles) obstacles.push_back(obstacle_json(o));
    out["obstacles"] = obstacles;
  }
  if (cell.environment.has_floor) out["floor"] = {{"z", cell.environment.floor_z}};
  return out;
}

nlohmann::json config_to_json(const Cell& cell, const ga::SearchSettings& search) {
  json j = cell_to_json(cell);
  j["search"] = ga::settings_json(search, ga::SettingsView::config);
  return j;
}

}  // namespace cellsched::io
