#include "cli_util.hpp"

#include "cellsched/io/files.hpp"

#include <cmath>
#include <iostream>

#include <CLI/CLI.hpp>

namespace cellsched::cli {

Json vec3_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json pose_json(const Pose& p) {
  Json rotation = Json::array();
  for (int r = 0; r < 3; ++r)
    rotation.push_back({p.linear()(r, 0), p.linear()(r, 1), p.linear()(r, 2)});
  return {{"xyz", vec3_json(p.translation())},
          {"rotation", rotation},
          {"rpy_deg", vec3_json(rpy_from_rotation(p.linear()) * kRadToDeg)}};
}

Json joints_deg_json(const Joints& q) {
  Json out = Json::array();
  for (double x : q) out.push_back(x * kRadToDeg);
  return out;
}

Json config_label_json(const RobotModel& m, int k) {
  if (!m.has_puma_labels) return nullptr;
  return std::string(puma_label(k));
}

std::string config_label(const RobotModel& m, int k) {
  return m.has_puma_labels ? std::string(puma_label(k)) : std::string();
}

namespace {

void require_finite(const std::vector<double>& v, std::string_view option) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw InputError(std::string(option) + ": value " + std::to_string(i + 1) +
                       " is not a finite number");
}

void require_count(const std::vector<double>& v, std::size_t n, std::string_view option) {
  if (v.size() != n)
    throw InputError(std::string(option) + ": expected " + std::to_string(n) + " numbers, got " +
                     std::to_string(v.size()));
}

}  // namespace

Joints joints_from_deg(const std::vector<double>& deg, std::string_view option) {
  require_count(deg, kJoints, option);
  require_finite(deg, option);
  Joints q;
  for (int j = 0; j < kJoints; ++j) q[j] = deg[j] * kDegToRad;
  return q;
}

Vec3 vec3_from(const std::vector<double>& v, std::string_view option) {
  require_count(v, 3, option);
  require_finite(v, option);
  return {v[0], v[1], v[2]};
}

RobotModel builtin_model_or_throw(const std::string& name, std::string_view option) {
  if (auto m = builtin_model(name)) return *m;
  std::string known;
  for (const std::string& n : builtin_model_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError(std::string(option) + ": unknown model \"" + name + "\" (known: " + known + ")");
}

void ToolOptions::add_to(CLI::App& sub) {
  sub.add_option("--tool-xyz", xyz,
                 "Tool centre point in the flange frame (m), replacing the "
                 "default 0.10 m along the flange z axis")
      ->expected(3);
  sub.add_option("--tool-rpy-deg", rpy_deg, "Tool orientation in the flange frame (deg)")
      ->expected(3);
}

void ToolOptions::apply(RobotModel& m) const {
  if (xyz.empty() && rpy_deg.empty()) return;
  const Vec3 t = xyz.empty() ? Vec3(m.tool.translation()) : vec3_from(xyz, "--tool-xyz");
  const Vec3 r =
      rpy_deg.empty() ? Vec3(Vec3::Zero()) : Vec3(vec3_from(rpy_deg, "--tool-rpy-deg") * kDegToRad);
  m.tool = make_pose(t, r);
}

Cell read_cell(const std::string& path) { return io::load_cell(path); }

io::Config read_config(const std::string& path) { return io::load_config(path); }

void print_json(const Json& j) {
  std::cout << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n' << std::flush;
}

void emit_json(const nlohmann::json& j, const std::string& out) {
  if (out.empty()) {
    print_json(j);
  } else {
    io::write_json_atomically(out, j);
  }
}

}  // namespace cellsched::cli
