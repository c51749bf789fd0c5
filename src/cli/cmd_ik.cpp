// `cellsched ik`: all eight closed-form IK solutions of a TCP pose in the base frame.
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace cellsched::cli {

namespace {

struct IkOptions {
  std::string model;
  std::vector<double> xyz;
  std::vector<double> rpy_deg;
  ToolOptions tool;
};

void run_ik(const IkOptions& o) {
  RobotModel m = builtin_model_or_throw(o.model);
  o.tool.apply(m);
  const Vec3 xyz = vec3_from(o.xyz, "--xyz");
  const Vec3 rpy = vec3_from(o.rpy_deg, "--rpy-deg") * kDegToRad;
  const IkSolutions s = ik(m, make_pose(xyz, rpy));

  Json solutions = Json::array();
  for (int k = 0; k < kConfigs; ++k) {
    solutions.push_back({{"config", k},
                         {"label", config_label_json(m, k)},
                         {"valid", s.valid[k]},
                         {"reachable", s.reachable[k]},
                         {"joints_deg", s.valid[k] ? joints_deg_json(s.joints[k]) : nullptr}});
  }
  print_json({{"model", m.name}, {"solutions", solutions}});
}

}  // namespace

void register_ik(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<IkOptions>();
  CLI::App* sub = app.add_subcommand(
      "ik",
      "Inverse kinematics: the eight solutions for a TCP pose in the base frame, in the "
      "contract's configuration order (invalid ones marked)");
  sub->add_option("--model", opts->model, "Built-in model (puma560, abb_irb2400, kuka_kr6_r700)")
      ->required();
  sub->add_option("--xyz", opts->xyz, "TCP position (m)")->expected(3)->required();
  sub->add_option("--rpy-deg", opts->rpy_deg,
                  "TCP orientation, roll pitch yaw (deg), R = Rz(yaw)·Ry(pitch)·Rx(roll)")
      ->expected(3)
      ->required();
  opts->tool.add_to(*sub);
  sub->callback([opts, &outcome] {
    run_ik(*opts);
    outcome = Outcome::done;
  });
}

}  // namespace cellsched::cli
