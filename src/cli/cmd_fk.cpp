// `cellsched fk`: forward kinematics of a built-in model in its base frame.
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace cellsched::cli {

namespace {

struct FkOptions {
  std::string model;
  std::vector<double> joints_deg;
  ToolOptions tool;
};

void run_fk(const FkOptions& o) {
  RobotModel m = builtin_model_or_throw(o.model);
  o.tool.apply(m);
  const Joints q = joints_from_deg(o.joints_deg, "--joints-deg");

  bool within_limits = true;
  for (int j = 0; j < kJoints; ++j)
    within_limits = within_limits && q[j] >= m.joint_min[j] && q[j] <= m.joint_max[j];

  Json points = Json::array();
  for (const Vec3& p : link_points(m, q)) points.push_back(vec3_json(p));

  print_json({{"model", m.name},
              {"joints_deg", joints_deg_json(q)},
              {"within_limits", within_limits},
              {"flange", pose_json(fk_flange(m, q))},
              {"tcp", pose_json(fk_tcp(m, q))},
              {"points", points}});
}

}  // namespace

void register_fk(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<FkOptions>();
  CLI::App* sub = app.add_subcommand(
      "fk", "Forward kinematics: flange and TCP pose and the link points P0…P5 in the base frame");
  sub->add_option("--model", opts->model, "Built-in model (puma560, abb_irb2400, kuka_kr6_r700)")
      ->required();
  sub->add_option("--joints-deg", opts->joints_deg, "Six joint values (deg)")
      ->expected(kJoints)
      ->required();
  opts->tool.add_to(*sub);
  sub->callback([opts, &outcome] {
    run_fk(*opts);
    outcome = Outcome::done;
  });
}

}  // namespace cellsched::cli
